<!-- Unitree Go1 on flat ground, for the Go1 task. mjlab 1.6.0's asset_zoo/robots/unitree_go1/xmls/go1.xml (itself
     MuJoCo Menagerie's unitree_go1; Apache-2.0 / BSD-3-Clause, see LICENSE and PROVENANCE.md) with its bodies, joints,
     ranges, masses, inertias and collision capsules as they are, and mjlab's go1_constants.py applied: joint armature
     (rotor inertia x gear ratio^2), position servos with its kp / kv and effort limits, its FULL_COLLISION contact
     settings on the feet. Meshes decimated (PROVENANCE.md). Joint order is MuJoCo's (and mjlab's): FR, FL, RR, RL,
     each hip, thigh, calf. Robot geoms touch only the ground (contype 1, conaffinity 0; the floor has conaffinity 1).
     Contact sensors on the trunk, the thighs and the feet, and each foot site's position and velocity, are read by the
     task (isaacgym_envs/tasks/go1.py). -->
<mujoco model="go1">
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>
  <!-- mjlab's Go1 velocity task: 5 ms step (the task sets it from sim.dt / sim.substeps), Newton with 10 iterations and
       20 line-search iterations, elliptic cones with impratio 10 -->
  <option timestep="0.005" integrator="implicitfast" solver="Newton" iterations="10" ls_iterations="20" cone="elliptic"
          impratio="10"/>

  <default>
    <default class="go1">
      <!-- hip and thigh joints: ROTOR_INERTIA 0.000111842 x gear 6^2; servos kp = armature x (2 pi 10 Hz)^2,
           kv = 2 x 2.0 x armature x 2 pi 10 Hz, +-23.7 N m (go1_constants.py HIP_ACTUATOR) -->
      <joint armature="0.00402631" damping="0" frictionloss="0"/>
      <position kp="15.8952" kv="1.01192" forcerange="-23.7 23.7" ctrlrange="-6.28 6.28"/>
      <default class="knee">
        <!-- calf joints: gear 9 (KNEE_GEAR_RATIO 6 x 1.5), +-35.55 N m (KNEE_ACTUATOR) -->
        <joint armature="0.0090592"/>
        <position kp="35.7643" kv="2.27683" forcerange="-35.55 35.55"/>
      </default>
      <default class="visual">
        <geom type="mesh" contype="0" conaffinity="0" group="2" material="dark"/>
      </default>
      <default class="collision">
        <!-- FULL_COLLISION: solref 0.01 1, frictionless (condim 1) except the feet -->
        <geom group="3" type="capsule" contype="1" conaffinity="0" condim="1" solref="0.01 1" rgba="0.2 0.2 0.2 1"/>
        <default class="thigh1">
          <geom size="0.015" fromto="-0.02 0 0 -0.02 0 -0.16"/>
        </default>
        <default class="thigh2">
          <geom size="0.015" fromto="0 0 0 -0.02 0 -0.1"/>
        </default>
        <default class="thigh3">
          <geom size="0.015" fromto="-0.02 0 -0.16 0 0 -0.2"/>
        </default>
        <default class="calf1">
          <geom size="0.01" fromto="0 0 0 0.02 0 -0.13"/>
        </default>
        <default class="calf2">
          <geom size="0.01" fromto="0.02 0 -0.13 0 0 -0.2"/>
        </default>
        <default class="foot">
          <!-- FULL_COLLISION's feet: condim 6, friction (1, 5e-3, 5e-4), priority 1 -->
          <geom type="sphere" size="0.023" pos="0 0 -0.213" condim="6" friction="1 0.005 0.0005" priority="1"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="dark" rgba="0.2 0.2 0.2 1"/>
    <mesh class="go1" file="trunk.stl"/>
    <mesh class="go1" file="hip.stl"/>
    <mesh class="go1" file="thigh_mirror.stl"/>
    <mesh class="go1" file="calf.stl"/>
    <mesh class="go1" file="thigh.stl"/>
  </asset>

<worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.1" contype="1" conaffinity="1" condim="3" friction="1 0.005 0.0001"
          rgba="0.3 0.4 0.5 1"/>
    <body name="trunk" pos="0 0 0.445" childclass="go1">
      <site name="head" pos="0.3 0 0" rgba="1 0 0 1" size="0.02" group="5"/>
      <inertial pos="0.0223 0.002 -0.0005" quat="-0.00342088 0.705204 0.000106698 0.708996" mass="5.204"
        diaginertia="0.0716565 0.0630105 0.0168101"/>
      <freejoint name="floating_base_joint"/>
      <camera name="track" mode="trackcom" pos="0 -1.5 0.6" xyaxes="1 0 0 0 0.5 0.866"/>
      <geom class="visual" mesh="trunk"/>
      <geom name="trunk_collision" class="collision" type="box" size="0.13 0.09 0.05" pos="0 0 0"/>
      <geom name="head_collision" class="collision" type="sphere" size="0.06" pos="0.24 0 0"/>
      <site name="imu" pos="-0.01592 -0.06659 -0.00617" group="5"/>
      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <inertial pos="-0.0049166 0.00762615 -8.865e-05" quat="0.507341 0.514169 0.495027 0.482891" mass="0.68"
          diaginertia="0.000734064 0.000468438 0.000398719"/>
        <joint name="FR_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom class="visual" mesh="hip" quat="1 0 0 0"/>
        <geom name="FR_hip_collision" class="collision" type="capsule" fromto="0 -0.02 0 0 -0.04 0" size="0.05"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <inertial pos="-0.00304722 0.019315 -0.0305004" quat="0.65243 -0.0272313 0.0775126 0.753383" mass="1.009"
            diaginertia="0.00478717 0.00460903 0.000709268"/>
          <joint name="FR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom class="visual" mesh="thigh_mirror"/>
          <geom name="FR_thigh_collision1" class="thigh1"/>
          <geom name="FR_thigh_collision2" class="thigh2"/>
          <geom name="FR_thigh_collision3" class="thigh3"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00429862 0.000976676 -0.146197" quat="0.691246 0.00357467 0.00511118 0.722592"
              mass="0.195862" diaginertia="0.00149767 0.00148468 3.58427e-05"/>
            <joint name="FR_calf_joint" class="knee" axis="0 1 0" range="-2.818 -0.888"/>
            <geom class="visual" mesh="calf"/>
            <geom name="FR_calf_collision1" class="calf1"/>
            <geom name="FR_calf_collision2" class="calf2"/>
            <geom name="FR_foot_collision" class="foot"/>
            <site name="FR" pos="0 0 -0.213" type="sphere" size="0.023" group="5"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.1881 0.04675 0">
        <inertial pos="-0.0049166 -0.00762615 -8.865e-05" quat="0.482891 0.495027 0.514169 0.507341" mass="0.68"
          diaginertia="0.000734064 0.000468438 0.000398719"/>
        <joint name="FL_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom class="visual" mesh="hip"/>
        <geom name="FL_hip_collision" class="collision" type="capsule" fromto="0 0.02 0 0 0.04 0" size="0.05"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <inertial pos="-0.00304722 -0.019315 -0.0305004" quat="0.753383 0.0775126 -0.0272313 0.65243" mass="1.009"
            diaginertia="0.00478717 0.00460903 0.000709268"/>
          <joint name="FL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom class="visual" mesh="thigh"/>
          <geom name="FL_thigh_collision1" class="thigh1"/>
          <geom name="FL_thigh_collision2" class="thigh2"/>
          <geom name="FL_thigh_collision3" class="thigh3"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00429862 0.000976676 -0.146197" quat="0.691246 0.00357467 0.00511118 0.722592"
              mass="0.195862" diaginertia="0.00149767 0.00148468 3.58427e-05"/>
            <joint name="FL_calf_joint" class="knee" axis="0 1 0" range="-2.818 -0.888"/>
            <geom class="visual" mesh="calf"/>
            <geom name="FL_calf_collision1" class="calf1"/>
            <geom name="FL_calf_collision2" class="calf2"/>
            <geom name="FL_foot_collision" class="foot"/>
            <site name="FL" pos="0 0 -0.213" type="sphere" size="0.023" group="5"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <inertial pos="0.0049166 0.00762615 -8.865e-05" quat="0.495027 0.482891 0.507341 0.514169" mass="0.68"
          diaginertia="0.000734064 0.000468438 0.000398719"/>
        <joint name="RR_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom class="visual" quat="0 0 0 -1" mesh="hip"/>
        <geom name="RR_hip_collision" class="collision" type="capsule" fromto="0 -0.02 0 0 -0.04 0" size="0.05"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <inertial pos="-0.00304722 0.019315 -0.0305004" quat="0.65243 -0.0272313 0.0775126 0.753383" mass="1.009"
            diaginertia="0.00478717 0.00460903 0.000709268"/>
          <joint name="RR_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom class="visual" mesh="thigh_mirror"/>
          <geom name="RR_thigh_collision1" class="thigh1"/>
          <geom name="RR_thigh_collision2" class="thigh2"/>
          <geom name="RR_thigh_collision3" class="thigh3"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00429862 0.000976676 -0.146197" quat="0.691246 0.00357467 0.00511118 0.722592"
              mass="0.195862" diaginertia="0.00149767 0.00148468 3.58427e-05"/>
            <joint name="RR_calf_joint" class="knee" axis="0 1 0" range="-2.818 -0.888"/>
            <geom class="visual" mesh="calf"/>
            <geom name="RR_calf_collision1" class="calf1"/>
            <geom name="RR_calf_collision2" class="calf2"/>
            <geom name="RR_foot_collision" class="foot"/>
            <site name="RR" pos="0 0 -0.213" type="sphere" size="0.023" group="5"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <inertial pos="0.0049166 -0.00762615 -8.865e-05" quat="0.514169 0.507341 0.482891 0.495027" mass="0.68"
          diaginertia="0.000734064 0.000468438 0.000398719"/>
        <joint name="RL_hip_joint" axis="1 0 0" range="-0.863 0.863"/>
        <geom class="visual" quat="0 0 1 0" mesh="hip"/>
        <geom name="RL_hip_collision" class="collision" type="capsule" fromto="0 0.02 0 0 0.04 0" size="0.05"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <inertial pos="-0.00304722 -0.019315 -0.0305004" quat="0.753383 0.0775126 -0.0272313 0.65243" mass="1.009"
            diaginertia="0.00478717 0.00460903 0.000709268"/>
          <joint name="RL_thigh_joint" axis="0 1 0" range="-0.686 4.501"/>
          <geom class="visual" mesh="thigh"/>
          <geom name="RL_thigh_collision1" class="thigh1"/>
          <geom name="RL_thigh_collision2" class="thigh2"/>
          <geom name="RL_thigh_collision3" class="thigh3"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00429862 0.000976676 -0.146197" quat="0.691246 0.00357467 0.00511118 0.722592"
              mass="0.195862" diaginertia="0.00149767 0.00148468 3.58427e-05"/>
            <joint name="RL_calf_joint" class="knee" axis="0 1 0" range="-2.818 -0.888"/>
            <geom class="visual" mesh="calf"/>
            <geom name="RL_calf_collision1" class="calf1"/>
            <geom name="RL_calf_collision2" class="calf2"/>
            <geom name="RL_foot_collision" class="foot"/>
            <site name="RL" pos="0 0 -0.213" type="sphere" size="0.023" group="5"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FR_hip_joint" joint="FR_hip_joint" class="go1"/>
    <position name="FR_thigh_joint" joint="FR_thigh_joint" class="go1"/>
    <position name="FR_calf_joint" joint="FR_calf_joint" class="knee"/>
    <position name="FL_hip_joint" joint="FL_hip_joint" class="go1"/>
    <position name="FL_thigh_joint" joint="FL_thigh_joint" class="go1"/>
    <position name="FL_calf_joint" joint="FL_calf_joint" class="knee"/>
    <position name="RR_hip_joint" joint="RR_hip_joint" class="go1"/>
    <position name="RR_thigh_joint" joint="RR_thigh_joint" class="go1"/>
    <position name="RR_calf_joint" joint="RR_calf_joint" class="knee"/>
    <position name="RL_hip_joint" joint="RL_hip_joint" class="go1"/>
    <position name="RL_thigh_joint" joint="RL_thigh_joint" class="go1"/>
    <position name="RL_calf_joint" joint="RL_calf_joint" class="knee"/>
  </actuator>

  <sensor>
    <contact name="trunk_contact" body1="trunk" data="found force" reduce="netforce"/>
    <contact name="FR_thigh_contact" body1="FR_thigh" data="found force" reduce="netforce"/>
    <contact name="FL_thigh_contact" body1="FL_thigh" data="found force" reduce="netforce"/>
    <contact name="RR_thigh_contact" body1="RR_thigh" data="found force" reduce="netforce"/>
    <contact name="RL_thigh_contact" body1="RL_thigh" data="found force" reduce="netforce"/>
    <contact name="FR_foot_contact" geom1="FR_foot_collision" data="found force" reduce="netforce"/>
    <contact name="FL_foot_contact" geom1="FL_foot_collision" data="found force" reduce="netforce"/>
    <contact name="RR_foot_contact" geom1="RR_foot_collision" data="found force" reduce="netforce"/>
    <contact name="RL_foot_contact" geom1="RL_foot_collision" data="found force" reduce="netforce"/>
    <framepos name="FR_foot_pos" objtype="site" objname="FR"/>
    <framepos name="FL_foot_pos" objtype="site" objname="FL"/>
    <framepos name="RR_foot_pos" objtype="site" objname="RR"/>
    <framepos name="RL_foot_pos" objtype="site" objname="RL"/>
    <framelinvel name="FR_foot_vel" objtype="site" objname="FR"/>
    <framelinvel name="FL_foot_vel" objtype="site" objname="FL"/>
    <framelinvel name="RR_foot_vel" objtype="site" objname="RR"/>
    <framelinvel name="RL_foot_vel" objtype="site" objname="RL"/>
  </sensor>
</mujoco>
