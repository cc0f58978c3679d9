<!-- Joint position servos as IsaacGymEnvs' FrankaCabinet drives its Franka (DOF_MODE_POS): kp 400, kd 80 on the arm,
     the URDF's effort limits (87 N m, 12 N m); fingers: effort 200 N, their PhysX gains (kp 1e6, kd 100) are not
     stable with an explicit MuJoCo spring at a 16.6 ms step, so kp 5000 (50 N at 1 cm) with the same kd.
     ctrlrange = the joint range: a target outside it is clamped, as IsaacGymEnvs clamps its targets. -->
<mujoco>
  <actuator>
    <position name="panda_joint1" joint="panda_joint1" kp="400" kv="80" forcerange="-87 87" ctrlrange="-2.8973 2.8973"/>
    <position name="panda_joint2" joint="panda_joint2" kp="400" kv="80" forcerange="-87 87" ctrlrange="-1.7628 1.7628"/>
    <position name="panda_joint3" joint="panda_joint3" kp="400" kv="80" forcerange="-87 87" ctrlrange="-2.8973 2.8973"/>
    <position name="panda_joint4" joint="panda_joint4" kp="400" kv="80" forcerange="-87 87" ctrlrange="-3.0718 -0.0698"/>
    <position name="panda_joint5" joint="panda_joint5" kp="400" kv="80" forcerange="-12 12" ctrlrange="-2.8973 2.8973"/>
    <position name="panda_joint6" joint="panda_joint6" kp="400" kv="80" forcerange="-12 12" ctrlrange="-0.0175 3.7525"/>
    <position name="panda_joint7" joint="panda_joint7" kp="400" kv="80" forcerange="-12 12" ctrlrange="-2.8973 2.8973"/>
    <position name="panda_finger_joint1" joint="panda_finger_joint1" kp="5000" kv="100" forcerange="-200 200"
      ctrlrange="0 0.04"/>
    <position name="panda_finger_joint2" joint="panda_finger_joint2" kp="5000" kv="100" forcerange="-200 200"
      ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
