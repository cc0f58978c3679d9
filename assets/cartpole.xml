<!-- Cart-pole written for this project: a cart on a 1-D rail (slider) carrying a free pole (hinge).
     The cart is pushed by one motor; collisions are off (nothing here touches anything). -->
<mujoco model="cartpole">
  <compiler angle="radian"/>
  <option integrator="Euler" solver="Newton" iterations="4" ls_iterations="4">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <light pos="0 -4 4" dir="0 1 -1"/>
    <!-- For clips through MuJoCo Warp's batched renderer (no OpenGL): the whole rail from the side. -->
    <camera name="front" pos="0 -6 2.3" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <geom name="rail" type="capsule" fromto="-4 0 2 4 0 2" size="0.02" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
    <body name="cart" pos="0 0 2">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-4 4" damping="0"/>
      <geom name="cart" type="box" size="0.25 0.15 0.1" mass="1" rgba="0.2 0.4 0.8 1" contype="0" conaffinity="0"/>
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" damping="0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 1" size="0.03" mass="0.1" rgba="0.8 0.5 0.2 1"
              contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <!-- ctrl in [-1, 1] times gear: up to 400 N on the cart, as IsaacGymEnvs' maxEffort. -->
    <motor name="push" joint="slider" gear="400" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
