<!-- Quadruped "ant" with the geometry, joints, gears and joint/contact parameters of IsaacGymEnvs' nv_ant.xml
     (joint armature 0.01, damping 0.1, geom friction 1.5): a spherical torso on a free joint and four two-segment
     legs, 8 actuated hinges (hip about the torso's z axis, ankle lifting the shin). An earlier version used
     gymnasium Ant's armature 1 / damping 1 with IsaacGymEnvs' gear 15:
     30-60x the joint inertia of IsaacGymEnvs' legs (links of 0.008-0.026 kg m^2 about their joints).
     Only legs and torso touch the floor (no self-collision), which keeps the contact count low. Foot sites carry 6-axis force/torque sensors
     (IsaacGymEnvs Ant observes these). -->
<mujoco model="ant">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true"/>
  <option integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal"/>
  <default>
    <joint armature="0.01" damping="0.1" limited="true"/>
    <geom type="capsule" size="0.08" condim="3" density="5.0" friction="1.5 0.1 0.1" margin="0.01"
          contype="1" conaffinity="0" rgba="0.8 0.6 0.4 1"/>
    <motor ctrlrange="-1 1" ctrllimited="true" gear="15"/>
  </default>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.1" pos="0 0 0" conaffinity="1" contype="1" condim="3"
          friction="1 0.5 0.5" rgba="0.3 0.4 0.5 1"/>
    <body name="torso" pos="0 0 0.62">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0 -3 1.5" xyaxes="1 0 0 0 0.5 0.866"/>
      <geom name="torso_geom" type="sphere" size="0.25"/>
      <body name="front_left_leg">
        <geom name="aux_1_geom" fromto="0 0 0 0.2 0.2 0"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint name="hip_1" type="hinge" axis="0 0 1" range="-40 40"/>
          <geom name="left_leg_geom" fromto="0 0 0 0.2 0.2 0"/>
          <body name="front_left_foot" pos="0.2 0.2 0">
            <joint name="ankle_1" type="hinge" axis="-1 1 0" range="30 100"/>
            <geom name="left_ankle_geom" fromto="0 0 0 0.4 0.4 0"/>
            <site name="foot_1" pos="0.4 0.4 0" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="front_right_leg">
        <geom name="aux_2_geom" fromto="0 0 0 -0.2 0.2 0"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint name="hip_2" type="hinge" axis="0 0 1" range="-40 40"/>
          <geom name="right_leg_geom" fromto="0 0 0 -0.2 0.2 0"/>
          <body name="front_right_foot" pos="-0.2 0.2 0">
            <joint name="ankle_2" type="hinge" axis="1 1 0" range="-100 -30"/>
            <geom name="right_ankle_geom" fromto="0 0 0 -0.4 0.4 0"/>
            <site name="foot_2" pos="-0.4 0.4 0" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="back_left_leg">
        <geom name="aux_3_geom" fromto="0 0 0 -0.2 -0.2 0"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint name="hip_3" type="hinge" axis="0 0 1" range="-40 40"/>
          <geom name="back_leg_geom" fromto="0 0 0 -0.2 -0.2 0"/>
          <body name="back_left_foot" pos="-0.2 -0.2 0">
            <joint name="ankle_3" type="hinge" axis="-1 1 0" range="-100 -30"/>
            <geom name="third_ankle_geom" fromto="0 0 0 -0.4 -0.4 0"/>
            <site name="foot_3" pos="-0.4 -0.4 0" size="0.01"/>
          </body>
        </body>
      </body>
      <body name="back_right_leg">
        <geom name="aux_4_geom" fromto="0 0 0 0.2 -0.2 0"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint name="hip_4" type="hinge" axis="0 0 1" range="-40 40"/>
          <geom name="rightback_leg_geom" fromto="0 0 0 0.2 -0.2 0"/>
          <body name="back_right_foot" pos="0.2 -0.2 0">
            <joint name="ankle_4" type="hinge" axis="1 1 0" range="30 100"/>
            <geom name="fourth_ankle_geom" fromto="0 0 0 0.4 -0.4 0"/>
            <site name="foot_4" pos="0.4 -0.4 0" size="0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="hip_1" joint="hip_1"/>
    <motor name="ankle_1" joint="ankle_1"/>
    <motor name="hip_2" joint="hip_2"/>
    <motor name="ankle_2" joint="ankle_2"/>
    <motor name="hip_3" joint="hip_3"/>
    <motor name="ankle_3" joint="ankle_3"/>
    <motor name="hip_4" joint="hip_4"/>
    <motor name="ankle_4" joint="ankle_4"/>
  </actuator>
  <sensor>
    <force name="foot_1_force" site="foot_1"/>
    <torque name="foot_1_torque" site="foot_1"/>
    <force name="foot_2_force" site="foot_2"/>
    <torque name="foot_2_torque" site="foot_2"/>
    <force name="foot_3_force" site="foot_3"/>
    <torque name="foot_3_torque" site="foot_3"/>
    <force name="foot_4_force" site="foot_4"/>
    <torque name="foot_4_torque" site="foot_4"/>
  </sensor>
</mujoco>
