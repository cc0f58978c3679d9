<!-- FrankaCubeStack (isaacgym_envs/tasks/franka_cube_stack.py): the torque-driven Franka on a stand at the edge of a
     table, and two cubes to stack, placed as IsaacGymEnvs places them: the table (1.2 x 1.2 x 0.05 m) centred at
     (0, 0, 1), the stand (0.2 x 0.2 x 0.1 m) under the robot's base at (-0.45, 0, 1.125), cube A 5 cm and cube B
     7 cm (density 1000, as Isaac Gym's create_box). The task draws the cubes' poses at each reset. -->
<mujoco model="franka_cube_stack">
  <include file="panda_defaults.xml"/>
  <option integrator="implicitfast" solver="Newton" iterations="10" ls_iterations="10" cone="pyramidal"/>

  <default>
    <default class="scene">
      <geom type="box" contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.75 0.7 0.65 1"/>
    </default>
    <default class="cube">
      <!-- Loose objects touch the scene, the robot and each other. -->
      <geom type="box" contype="1" conaffinity="1" condim="4" friction="1 0.005 0.0001" density="1000"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.8 0.85 0.9 1" contype="1" conaffinity="0"/>
    <geom name="table" class="scene" size="0.6 0.6 0.025" pos="0 0 1"/>
    <geom name="table_stand" class="scene" size="0.1 0.1 0.05" pos="-0.5 0 1.075"/>
    <frame pos="-0.45 0 1.125">
      <include file="panda_body.xml"/>
    </frame>
    <body name="cubeA" pos="0.1 0.1 1.05">
      <freejoint name="cubeA"/>
      <geom name="cubeA" class="cube" size="0.025 0.025 0.025" rgba="0.6 0.1 0 1"/>
    </body>
    <body name="cubeB" pos="0.1 -0.1 1.06">
      <freejoint name="cubeB"/>
      <geom name="cubeB" class="cube" size="0.035 0.035 0.035" rgba="0 0.4 0.1 1"/>
    </body>
  </worldbody>

  <include file="panda_torque_actuators.xml"/>

  <sensor>
    <framepos name="eef_pos" objtype="site" objname="panda_grip_site"/>
    <framequat name="eef_quat" objtype="site" objname="panda_grip_site"/>
    <framepos name="eef_lf_pos" objtype="site" objname="panda_leftfinger_tip"/>
    <framepos name="eef_rf_pos" objtype="site" objname="panda_rightfinger_tip"/>
  </sensor>

  <keyframe>
    <!-- IsaacGymEnvs FrankaCubeStack's default joint positions, the cubes resting apart. -->
    <key name="home" qpos="0 0.1963 0 -2.618 0 2.9416 0.7854 0.035 0.035 0.1 0.1 1.05 1 0 0 0 0.1 -0.1 1.06 1 0 0 0"
      ctrl="0 0 0 0 0 0 0 0.035 0.035"/>
  </keyframe>
</mujoco>
