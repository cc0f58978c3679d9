<!-- Humanoid written for this project: 12 bodies (13 with the world), a free-floating torso and 21 torque-driven
     hinges.

     The torso (the root, on the free joint) is the lower trunk: pelvis and lumbar, its frame at the pelvis centre,
     0.95 m above the floor when standing with every joint at 0 (the reward's target height is 0.9 m, knees
     slightly bent). x is forward, y left, z up. Joints, in qpos and actuator order:
       abdomen_z, abdomen_y, abdomen_x                       (chest on torso: yaw, pitch, roll)
       right_shoulder_x, right_shoulder_y, right_elbow       (shoulder abduction, flexion; elbow)
       left_shoulder_x, left_shoulder_y, left_elbow
       right_hip_x, right_hip_z, right_hip_y, right_knee, right_ankle_y, right_ankle_x
       left_hip_x, left_hip_z, left_hip_y, left_knee, left_ankle_y, left_ankle_x
     Signs: positive pitch about +y swings a hanging limb backward, so hip/shoulder flexion and elbow flexion are
     negative and knee flexion is positive; positive roll about +x moves a hanging limb toward +y.

     Every geom touches the floor; no geom touches another (contype 1 / conaffinity 0 against a floor with
     conaffinity 1), which keeps contact counts low. Feet are boxes (up to 4 contacts each). Mass 54 kg from
     density 1000. Motors take ctrl in [-1, 1]; gear is the peak torque in N m. -->
<mujoco model="humanoid">
  <compiler angle="degree" inertiafromgeom="true" autolimits="true"/>
  <option integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal"/>
  <default>
    <joint type="hinge" limited="true" armature="0.05" damping="2"/>
    <geom type="capsule" condim="3" density="1000" friction="1 0.005 0.0001" contype="1" conaffinity="0"
          rgba="0.8 0.6 0.4 1"/>
    <motor ctrlrange="-1 1" ctrllimited="true"/>
    <default class="arm">
      <joint damping="1" armature="0.02"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.1" conaffinity="1" contype="1" rgba="0.3 0.4 0.5 1"/>
    <body name="torso" pos="0 0 0.955">
      <freejoint name="root"/>
      <geom name="pelvis" fromto="0 -0.07 0 0 0.07 0" size="0.09"/>
      <geom name="lumbar" fromto="0 -0.06 0.1 0 0.06 0.1" size="0.075"/>
      <body name="chest" pos="0 0 0.14">
        <joint name="abdomen_z" axis="0 0 1" range="-45 45"/>
        <joint name="abdomen_y" axis="0 1 0" range="-30 75"/>
        <joint name="abdomen_x" axis="1 0 0" range="-35 35"/>
        <geom name="belly" fromto="0 -0.07 0.06 0 0.07 0.06" size="0.08"/>
        <geom name="upper_chest" fromto="0 -0.08 0.22 0 0.08 0.22" size="0.1"/>
        <geom name="head" type="sphere" pos="0 0 0.43" size="0.09"/>
        <body name="right_upper_arm" pos="0 -0.2 0.26" childclass="arm">
          <joint name="right_shoulder_x" axis="1 0 0" range="-90 20"/>
          <joint name="right_shoulder_y" axis="0 1 0" range="-150 50"/>
          <geom name="right_upper_arm" fromto="0 0 0 0 0 -0.26" size="0.045"/>
          <body name="right_lower_arm" pos="0 0 -0.29">
            <joint name="right_elbow" axis="0 1 0" range="-150 0"/>
            <geom name="right_lower_arm" fromto="0 0 0 0 0 -0.22" size="0.04"/>
            <geom name="right_hand" type="sphere" pos="0 0 -0.26" size="0.045"/>
          </body>
        </body>
        <body name="left_upper_arm" pos="0 0.2 0.26" childclass="arm">
          <joint name="left_shoulder_x" axis="1 0 0" range="-20 90"/>
          <joint name="left_shoulder_y" axis="0 1 0" range="-150 50"/>
          <geom name="left_upper_arm" fromto="0 0 0 0 0 -0.26" size="0.045"/>
          <body name="left_lower_arm" pos="0 0 -0.29">
            <joint name="left_elbow" axis="0 1 0" range="-150 0"/>
            <geom name="left_lower_arm" fromto="0 0 0 0 0 -0.22" size="0.04"/>
            <geom name="left_hand" type="sphere" pos="0 0 -0.26" size="0.045"/>
          </body>
        </body>
      </body>
      <body name="right_thigh" pos="0 -0.09 -0.05">
        <joint name="right_hip_x" axis="1 0 0" range="-45 15"/>
        <joint name="right_hip_z" axis="0 0 1" range="-45 30"/>
        <joint name="right_hip_y" axis="0 1 0" range="-120 30"/>
        <geom name="right_thigh" fromto="0 0 0 0 0 -0.36" size="0.06"/>
        <body name="right_shin" pos="0 0 -0.4">
          <joint name="right_knee" axis="0 1 0" range="0 150"/>
          <geom name="right_shin" fromto="0 0 0 0 0 -0.34" size="0.05"/>
          <body name="right_foot" pos="0 0 -0.4">
            <joint name="right_ankle_y" axis="0 1 0" range="-50 50"/>
            <joint name="right_ankle_x" axis="1 0 0" range="-30 30"/>
            <geom name="right_foot" type="box" pos="0.045 0 -0.065" size="0.1 0.045 0.035"/>
          </body>
        </body>
      </body>
      <body name="left_thigh" pos="0 0.09 -0.05">
        <joint name="left_hip_x" axis="1 0 0" range="-15 45"/>
        <joint name="left_hip_z" axis="0 0 1" range="-30 45"/>
        <joint name="left_hip_y" axis="0 1 0" range="-120 30"/>
        <geom name="left_thigh" fromto="0 0 0 0 0 -0.36" size="0.06"/>
        <body name="left_shin" pos="0 0 -0.4">
          <joint name="left_knee" axis="0 1 0" range="0 150"/>
          <geom name="left_shin" fromto="0 0 0 0 0 -0.34" size="0.05"/>
          <body name="left_foot" pos="0 0 -0.4">
            <joint name="left_ankle_y" axis="0 1 0" range="-50 50"/>
            <joint name="left_ankle_x" axis="1 0 0" range="-30 30"/>
            <geom name="left_foot" type="box" pos="0.045 0 -0.065" size="0.1 0.045 0.035"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="abdomen_z" joint="abdomen_z" gear="60"/>
    <motor name="abdomen_y" joint="abdomen_y" gear="80"/>
    <motor name="abdomen_x" joint="abdomen_x" gear="60"/>
    <motor name="right_shoulder_x" joint="right_shoulder_x" gear="30"/>
    <motor name="right_shoulder_y" joint="right_shoulder_y" gear="30"/>
    <motor name="right_elbow" joint="right_elbow" gear="20"/>
    <motor name="left_shoulder_x" joint="left_shoulder_x" gear="30"/>
    <motor name="left_shoulder_y" joint="left_shoulder_y" gear="30"/>
    <motor name="left_elbow" joint="left_elbow" gear="20"/>
    <motor name="right_hip_x" joint="right_hip_x" gear="80"/>
    <motor name="right_hip_z" joint="right_hip_z" gear="60"/>
    <motor name="right_hip_y" joint="right_hip_y" gear="150"/>
    <motor name="right_knee" joint="right_knee" gear="120"/>
    <motor name="right_ankle_y" joint="right_ankle_y" gear="60"/>
    <motor name="right_ankle_x" joint="right_ankle_x" gear="30"/>
    <motor name="left_hip_x" joint="left_hip_x" gear="80"/>
    <motor name="left_hip_z" joint="left_hip_z" gear="60"/>
    <motor name="left_hip_y" joint="left_hip_y" gear="150"/>
    <motor name="left_knee" joint="left_knee" gear="120"/>
    <motor name="left_ankle_y" joint="left_ankle_y" gear="60"/>
    <motor name="left_ankle_x" joint="left_ankle_x" gear="30"/>
  </actuator>
</mujoco>
