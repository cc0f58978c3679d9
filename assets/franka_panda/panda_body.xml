<!-- Franka Emika Panda: the kinematic tree, included inside a <frame> that places the base (PROVENANCE.md).

     Frames, joint axes and limits are franka_ros' panda URDF (the one IsaacGymEnvs loads), so IsaacGymEnvs' joint
     positions mean the same pose; inertials are franka_ros' inertial.yaml values (as MuJoCo Menagerie's panda).
     gravcomp="1" on every moving body: IsaacGymEnvs loads its Franka with disable_gravity=True.
     Colliders are primitives: one capsule per link fitted by MuJoCo to franka_ros' collision mesh of the link, a box
     for the hand and two boxes per finger (base and pad). Visual meshes: panda_defaults.xml. Sites: FrankaCabinet's
     grasp frame, and franka_panda_gripper.urdf's grip site and fingertips (FrankaCubeStack). -->
<mujoco>
  <body name="panda_link0" childclass="panda">
    <inertial mass="0.629769" pos="-0.041018 -0.00014 0.049974"
      fullinertia="0.00315 0.00388 0.004285 8.2904e-7 0.00015 8.2299e-6"/>
    <geom class="panda_visual" mesh="link0"/>
    <body name="panda_link1" pos="0 0 0.333" gravcomp="1">
      <inertial mass="4.970684" pos="0.003875 0.002081 -0.04762"
        fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
      <joint name="panda_joint1"/>
      <geom class="panda_visual" mesh="link1"/>
      <geom class="panda_collision" type="capsule" size="0.0541 0.0923" pos="0 -0.0313 -0.0694"
        quat="0.9847 0.1745 0 0"/>
      <body name="panda_link2" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
        <inertial mass="0.646926" pos="-0.003141 -0.02872 0.003495"
          fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
        <joint name="panda_joint2" range="-1.7628 1.7628"/>
        <geom class="panda_visual" mesh="link2"/>
        <geom class="panda_collision" type="capsule" size="0.0542 0.0932" pos="0 -0.0703 0.0312"
          quat="0.5748 0.8183 0 0"/>
        <body name="panda_link3" pos="0 -0.316 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
          <inertial mass="3.228604" pos="0.027518 0.039252 -0.066502"
            fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
          <joint name="panda_joint3"/>
          <geom class="panda_visual" mesh="link3"/>
          <geom class="panda_collision" type="capsule" size="0.0518 0.0739" pos="0.0443 0.0249 -0.0381"
            quat="0.0615 0.3498 0.2343 0.905"/>
          <body name="panda_link4" pos="0.0825 0 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
            <inertial mass="3.587895" pos="-0.05317 0.104419 0.027454"
              fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
            <joint name="panda_joint4" range="-3.0718 -0.0698"/>
            <geom class="panda_visual" mesh="link4"/>
            <geom class="panda_collision" type="capsule" size="0.0521 0.0746" pos="-0.0386 0.0395 0.0247"
              quat="0.8136 0.465 0.3098 0.1609"/>
            <body name="panda_link5" pos="-0.0825 0.384 0" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
              <inertial mass="1.225946" pos="-0.011953 0.041065 -0.038437"
                fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
              <joint name="panda_joint5"/>
              <geom class="panda_visual" mesh="link5"/>
              <geom class="panda_collision" type="capsule" size="0.0515 0.126" pos="0 0.0384 -0.11"
                quat="0.9908 -0.1356 0.001 0.0007"/>
              <body name="panda_link6" quat="0.7071068 0.7071068 0 0" gravcomp="1">
                <inertial mass="1.666555" pos="0.060149 -0.014117 -0.010517"
                  fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                <joint name="panda_joint6" range="-0.0175 3.7525"/>
                <geom class="panda_visual" mesh="link6"/>
                <geom class="panda_collision" type="capsule" size="0.0478 0.0531" pos="0.051 0.0069 0.0062"
                  quat="-0.0461 0.7544 0.0445 0.6533"/>
                <body name="panda_link7" pos="0.088 0 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
                  <inertial mass="0.735522" pos="0.010517 -0.004252 0.061597"
                    fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                  <joint name="panda_joint7"/>
                  <geom class="panda_visual" mesh="link7"/>
                  <geom class="panda_collision" type="capsule" size="0.0311 0.0409" pos="0.0104 0.0104 0.0791"
                    quat="0.6355 0.278 -0.6705 0.2634"/>
                  <!-- IsaacGymEnvs FrankaCabinet's grasp frame, in panda_link7: the fingers' midpoint with the left
                       finger's orientation, moved 0.04 m along link7's y (its init_data). -->
                  <site name="panda_grasp" pos="0 0.04 0.1654" quat="0.9238795 0 0 -0.3826834" size="0.008"
                    group="4"/>
                  <body name="panda_hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834" gravcomp="1">
                    <inertial mass="0.73" pos="-0.01 0 0.03" diaginertia="0.001 0.0025 0.0017"/>
                    <geom class="panda_visual" mesh="hand" rgba="0.25 0.25 0.25 1"/>
                    <geom class="panda_collision" type="box" size="0.031 0.102 0.0415" pos="0 -0.002 0.0165"/>
                    <!-- Between the fingertips: IsaacGymEnvs' panda_grip_site (franka_panda_gripper.urdf), FrankaCubeStack's end effector. -->
                    <site name="panda_grip_site" pos="0 0 0.1025" size="0.008" group="4"/>
                    <body name="panda_leftfinger" pos="0 0 0.0584" gravcomp="1">
                      <inertial mass="0.015" pos="0 0 0" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                      <joint name="panda_finger_joint1" class="panda_finger"/>
                      <geom class="panda_visual" mesh="finger" rgba="0.25 0.25 0.25 1"/>
                      <geom class="panda_collision" type="box" size="0.0105 0.009 0.014" pos="0 0.0175 0.014"/>
                      <geom class="panda_collision" type="box" size="0.009 0.0085 0.013" pos="0 0.0085 0.041"/>
                      <site name="panda_leftfinger_tip" pos="0 0.0015 0.0441" size="0.004" group="4"/>
                    </body>
                    <body name="panda_rightfinger" pos="0 0 0.0584" gravcomp="1">
                      <inertial mass="0.015" pos="0 0 0" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                      <joint name="panda_finger_joint2" class="panda_finger" axis="0 -1 0"/>
                      <geom class="panda_visual" mesh="finger" quat="0 0 0 1" rgba="0.25 0.25 0.25 1"/>
                      <geom class="panda_collision" type="box" size="0.0105 0.009 0.014" pos="0 -0.0175 0.014"/>
                      <geom class="panda_collision" type="box" size="0.009 0.0085 0.013" pos="0 -0.0085 0.041"/>
                      <site name="panda_rightfinger_tip" pos="0 -0.0015 0.0441" size="0.004" group="4"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</mujoco>
