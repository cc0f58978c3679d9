<!-- The Franka Emika Panda alone on a floor, its arm torque-driven (panda_torque_actuators.xml), with frame sensors of
     its grip site: what an end-effector controller (isaacgym_envs/tasks/base/osc.py) needs, on both engines. -->
<mujoco model="franka_panda_torque">
  <include file="panda_defaults.xml"/>
  <option integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.85 0.9 1" contype="1" conaffinity="0"/>
    <include file="panda_body.xml"/>
  </worldbody>
  <include file="panda_torque_actuators.xml"/>
  <sensor>
    <framepos name="grip_pos" objtype="site" objname="panda_grip_site"/>
    <framequat name="grip_quat" objtype="site" objname="panda_grip_site"/>
  </sensor>
  <keyframe>
    <!-- IsaacGymEnvs FrankaCubeStack's default joint positions. -->
    <key name="home" qpos="0 0.1963 0 -2.618 0 2.9416 0.7854 0.035 0.035" ctrl="0 0 0 0 0 0 0 0.035 0.035"/>
  </keyframe>
</mujoco>
