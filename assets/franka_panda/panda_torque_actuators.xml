<!-- Joint torques as IsaacGymEnvs' FrankaCubeStack drives its arm (DOF_MODE_EFFORT; osc and joint_tor): motors on the 7
     arm joints, ctrl in N m clamped to the URDF's effort limits (87, 12). Fingers: position servos with its gains
     (kp 5000, kd 100) and the URDF's 20 N effort limit, not the 200 N IsaacGymEnvs sets: MuJoCo's soft contacts let
     200 N push the light fingers through a 5 cm cube (PhysX's do not); at 20 N they hold it, 1 mm deep, and close at
     most 0.2 m/s (the URDF's velocity limit, which PhysX enforces and MuJoCo has no equivalent of). -->
<mujoco>
  <actuator>
    <motor name="panda_joint1" joint="panda_joint1" ctrlrange="-87 87"/>
    <motor name="panda_joint2" joint="panda_joint2" ctrlrange="-87 87"/>
    <motor name="panda_joint3" joint="panda_joint3" ctrlrange="-87 87"/>
    <motor name="panda_joint4" joint="panda_joint4" ctrlrange="-87 87"/>
    <motor name="panda_joint5" joint="panda_joint5" ctrlrange="-12 12"/>
    <motor name="panda_joint6" joint="panda_joint6" ctrlrange="-12 12"/>
    <motor name="panda_joint7" joint="panda_joint7" ctrlrange="-12 12"/>
    <position name="panda_finger_joint1" joint="panda_finger_joint1" kp="5000" kv="100" forcerange="-20 20"
      ctrlrange="0 0.04"/>
    <position name="panda_finger_joint2" joint="panda_finger_joint2" kp="5000" kv="100" forcerange="-20 20"
      ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
