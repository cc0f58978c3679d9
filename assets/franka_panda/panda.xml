<!-- The Franka Emika Panda alone, base at the origin, on a floor, with FrankaCabinet's joint position servos (to view
     it: python -m mujoco.viewer --mjcf assets/franka_panda/panda.xml). PROVENANCE.md says where each part comes from. -->
<mujoco model="franka_panda">
  <include file="panda_defaults.xml"/>
  <option integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.8 0.85 0.9 1" contype="1" conaffinity="0"/>
    <include file="panda_body.xml"/>
  </worldbody>
  <include file="panda_position_actuators.xml"/>
  <keyframe>
    <!-- IsaacGymEnvs FrankaCabinet's default joint positions. -->
    <key name="home" qpos="1.157 -1.066 -0.155 -2.239 -1.841 1.003 0.469 0.035 0.035"
      ctrl="1.157 -1.066 -0.155 -2.239 -1.841 1.003 0.469 0.035 0.035"/>
  </keyframe>
</mujoco>
