<!-- A pole on a hinge, driven by a torque-limited motor: too weak to lift the pole straight up (max torque 2 N m
     against m g l = 1 kg x 9.81 m/s^2 x 0.25 m = 2.45 N m), so the policy has to swing it up. Angle 0: upright. -->
<mujoco model="pendulum">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <light pos="0 -2 3" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.8 0.8 1" contype="0" conaffinity="0"/>
    <body name="pole" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.02"/>
      <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.5" size="0.03" mass="1" contype="0" conaffinity="0"
            rgba="0.2 0.4 0.8 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="torque" joint="hinge" gear="2" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
