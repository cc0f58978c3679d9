<!-- Cartpole seen through a camera (task CartpoleCamera): the physics of cartpole.xml (same bodies, joints, masses
     and motor), plus what a 64x64 image needs. The pole (0.24 m wide: a pixel or more even at 32x32) and cart get thicker visual-only geoms (mass 0, so the
     inertia is cartpole.xml's), two posts mark the cart's reset limits (x = +-3 m) and the fixed camera "front"
     frames the whole rail from the side. -->
<mujoco model="cartpole_camera">
  <compiler angle="radian"/>
  <option integrator="Euler" solver="Newton" iterations="4" ls_iterations="4">
    <flag contact="disable"/>
  </option>
  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" mass="0"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 -4 4" dir="0 1 -1"/>
    <!-- 6.6 m of rail across the image: fovy 58 deg at 6 m -->
    <camera name="front" pos="0 -6 2.3" xyaxes="1 0 0 0 0 1" fovy="58"/>
    <geom name="rail" type="capsule" fromto="-4 0 2 4 0 2" size="0.02" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
    <geom name="rail_view" class="visual" type="box" pos="0 0.2 1.85" size="3.3 0.02 0.03" rgba="0.5 0.5 0.5 1"/>
    <geom name="limit_left" class="visual" type="box" pos="-3 0.2 1.6" size="0.11 0.02 0.3" rgba="0.8 0.1 0.1 1"/>
    <geom name="limit_right" class="visual" type="box" pos="3 0.2 1.6" size="0.11 0.02 0.3" rgba="0.8 0.1 0.1 1"/>
    <body name="cart" pos="0 0 2">
      <joint name="slider" type="slide" axis="1 0 0" limited="true" range="-4 4" damping="0"/>
      <geom name="cart" type="box" size="0.25 0.15 0.1" mass="1" rgba="0.2 0.4 0.8 1" contype="0" conaffinity="0"/>
      <geom name="cart_view" class="visual" type="box" size="0.4 0.16 0.15" rgba="0.2 0.4 0.9 1"/>
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" damping="0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0 0 1" size="0.03" mass="0.1" rgba="0.8 0.5 0.2 1"
              contype="0" conaffinity="0"/>
        <geom name="pole_view" class="visual" type="capsule" fromto="0 -0.3 0 0 -0.3 1" size="0.12"
              rgba="0.95 0.6 0.2 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slider" gear="400" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
