<!-- FrankaCabinet (isaacgym_envs/tasks/franka_cabinet.py): the Franka of panda_body.xml and a cabinet with a drawer,
     placed as IsaacGymEnvs places them: the robot's base at (1, 0, 0) turned to face -x, the cabinet at (0, 0, 0.4).

     The cabinet is IsaacGymEnvs' sektion_cabinet_2 reduced to boxes of its convex decomposition's extents: the top
     drawer (drawer_top) on a 0-0.4 m slide along +x (damping 10 N s/m, armature 0.005, as IsaacGymEnvs sets them),
     with its handle bar; the doors and the bottom drawer, which the task never uses, are one fixed front panel.
     The cabinet is a mocap body, so each world's cabinet can sit at its own place (task.env.startPositionNoise).
     Drawer masses follow from density 1000, as Isaac Gym derives a URDF link's mass without <inertial>.
     Frame sensors give the task its poses on both engines (MuJoCo C has no xpos). -->
<mujoco model="franka_cabinet">
  <include file="panda_defaults.xml"/>
  <option integrator="implicitfast" solver="Newton" iterations="10" ls_iterations="10" cone="pyramidal"/>

  <default>
    <default class="cabinet">
      <!-- The scene touches the robot (conaffinity 1) and loose objects, not itself. -->
      <geom type="box" contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.85 0.85 0.85 1"/>
      <default class="drawer">
        <geom rgba="0.4 0.4 0.4 1"/>
      </default>
      <default class="handle">
        <geom rgba="0.6 0.6 0.6 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light pos="0.5 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.8 0.85 0.9 1" contype="1" conaffinity="0"/>
    <frame pos="1 0 0" quat="0 0 0 1">
      <include file="panda_body.xml"/>
    </frame>

    <body name="cabinet" pos="0 0 0.4" mocap="true" childclass="cabinet">
      <geom name="cabinet_top" size="0.3181 0.385 0.0163" pos="0.0131 0 0.389"/>
      <geom name="cabinet_bottom" size="0.3067 0.3843 0.0165" pos="-0.0016 0 -0.3679"/>
      <geom name="cabinet_back" size="0.0166 0.3843 0.371" pos="-0.2918 0 0.009"/>
      <geom name="cabinet_left" size="0.2983 0.0133 0.372" pos="0.0144 0.3719 0.01"/>
      <geom name="cabinet_right" size="0.2983 0.0133 0.372" pos="0.0144 -0.3719 0.01"/>
      <geom name="cabinet_front" size="0.0136 0.38 0.301" pos="0.3111 0 -0.049"/>
      <body name="drawer_top" pos="0.0515 0 0.3172" childclass="drawer">
        <joint name="drawer_top_joint" type="slide" axis="1 0 0" range="0 0.4" damping="10" armature="0.005"/>
        <geom name="drawer_front" size="0.0136 0.3818 0.0645" pos="0.2596 0 0"/>
        <geom name="drawer_back" size="0.0073 0.353 0.0455" pos="-0.2526 0 0"/>
        <geom name="drawer_left" size="0.2537 0.0074 0.047" pos="0.0005 0.346 0"/>
        <geom name="drawer_right" size="0.2537 0.0074 0.047" pos="0.0005 -0.346 0"/>
        <geom name="drawer_bottom" size="0.2537 0.3446 0.0024" pos="0.0005 0 -0.0428"/>
        <geom name="handle_bar" class="handle" size="0.0113 0.0841 0.0119" pos="0.3 0 0.0095"/>
        <geom name="handle_left" class="handle" size="0.0078 0.009 0.008" pos="0.281 0.075 0.0095"/>
        <geom name="handle_right" class="handle" size="0.0078 0.009 0.008" pos="0.281 -0.075 0.0095"/>
        <!-- IsaacGymEnvs' drawer grasp frame: (0.3, 0.01, 0) in drawer_top (its init_data). -->
        <site name="drawer_grasp" pos="0.3 0.01 0" size="0.008" group="4"/>
      </body>
    </body>
  </worldbody>

  <include file="panda_position_actuators.xml"/>

  <sensor>
    <framepos name="franka_grasp_pos" objtype="site" objname="panda_grasp"/>
    <framezaxis name="franka_grasp_forward" objtype="site" objname="panda_grasp"/>
    <frameyaxis name="franka_grasp_up" objtype="site" objname="panda_grasp"/>
    <framepos name="drawer_grasp_pos" objtype="site" objname="drawer_grasp"/>
    <framexaxis name="drawer_grasp_outward" objtype="site" objname="drawer_grasp"/>
    <framezaxis name="drawer_grasp_up" objtype="site" objname="drawer_grasp"/>
    <framepos name="lfinger_pos" objtype="xbody" objname="panda_leftfinger"/>
    <framepos name="rfinger_pos" objtype="xbody" objname="panda_rightfinger"/>
  </sensor>

  <keyframe>
    <!-- IsaacGymEnvs FrankaCabinet's default joint positions; drawer closed. -->
    <key name="home" qpos="1.157 -1.066 -0.155 -2.239 -1.841 1.003 0.469 0.035 0.035 0"
      ctrl="1.157 -1.066 -0.155 -2.239 -1.841 1.003 0.469 0.035 0.035" mpos="0 0 0.4" mquat="1 0 0 0"/>
  </keyframe>
</mujoco>
