<!-- ANYmal C (ANYbotics) on flat ground, for IsaacGymEnvs' Anymal task. Derived from MuJoCo Menagerie's
     anybotics_anymal_c/anymal_c.xml (BSD-3-Clause, see LICENSE and PROVENANCE.md): its bodies, joints, joint ranges,
     masses and inertias as they are; simple collision geometry (a box for the base, capsules for the thighs, knees
     and shanks, spheres for the feet) and primitive visuals instead of its meshes and textures.
     Legs in IsaacGym's joint order (LF, LH, RF, RH; each HAA, HFE, KFE), so qpos, actuators, observations and
     actions share one order. Actuators: IsaacGymEnvs Anymal's PD drive (stiffness 85 N m/rad, damping 2 N m s/rad)
     as MuJoCo position servos, torque limited to the URDF effort of 80 N m; the target is ctrl (rad).
     Robot geoms touch only the ground (contype 1, conaffinity 0; the floor has conaffinity 1): no self-collision,
     as IsaacGymEnvs creates the actor. Contact sensors on the base, the thighs (IsaacGymEnvs' "knees") and the feet
     give the net contact force of each (isaacgym_envs/tasks/base/contacts.py). -->
<mujoco model="anymal_c">
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast" solver="Newton" iterations="4" ls_iterations="8" cone="pyramidal"/>
  <default>
    <joint damping="0" armature="0" frictionloss="0"/>
    <geom contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" rgba="0.15 0.15 0.15 1"/>
    <position kp="85" kv="2" forcerange="-80 80" ctrlrange="-6.28 6.28"/>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" density="0" rgba="0.75 0.45 0.05 1"/>
    </default>
    <default class="thigh">
      <geom type="capsule" size="0.04" fromto="0.03 0 -0.02 0.03 0 -0.25" rgba="0.55 0.55 0.55 1"/>
    </default>
    <default class="knee">
      <geom type="capsule" size="0.05" fromto="0 0 -0.285 0.06 0 -0.285" rgba="0.1 0.1 0.1 1"/>
    </default>
    <default class="shank">
      <geom type="capsule" size="0.0175" rgba="0.55 0.55 0.55 1"/>
    </default>
    <default class="foot">
      <geom type="sphere" size="0.03" rgba="0.05 0.05 0.05 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.1" contype="1" conaffinity="1" condim="3" friction="1 0.005 0.0001"
          rgba="0.3 0.4 0.5 1"/>
    <body name="base" pos="0 0 0.62">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0 -2.5 1.2" xyaxes="1 0 0 0 0.5 0.866"/>
      <inertial mass="19.2035" pos="0.0025 0 0.0502071" quat="0.5 0.5 0.5 0.5"
                diaginertia="0.639559 0.624031 0.217374"/>
      <geom name="base" type="box" size="0.5245 0.16 0.09" rgba="0.75 0.45 0.05 1"/>
      <geom class="visual" type="cylinder" size="0.07 0.06" pos="-0.364 0 0.1335" rgba="0.1 0.1 0.1 1"/>

      <body name="LF_HIP" pos="0.2999 0.104 0" quat="0.258819 0.965926 0 0">
        <inertial mass="2.781" pos="0.0566606 -0.015294 -0.00829784" quat="-0.127978 0.709783 -0.135278 0.679359"
                  diaginertia="0.00585729 0.00491868 0.00329081"/>
        <joint name="LF_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom class="visual" type="cylinder" size="0.05 0.07" pos="0.0599 -0.0119598 -0.006905"
              quat="-0.353553 -0.612372 0.612372 -0.353553"/>
        <body name="LF_THIGH" pos="0.0599 -0.0725816 -0.041905" quat="0.183013 -0.683013 0.683013 0.183013">
          <inertial mass="3.071" pos="0.0308147 4.64995e-05 -0.245696" quat="0.993166 -0.00515309 -0.0806592 0.0841972"
                    diaginertia="0.03025 0.0298943 0.00418465"/>
          <joint name="LF_HFE" axis="1 0 0" range="-9.42478 9.42478"/>
          <geom class="visual" type="cylinder" size="0.065 0.04" pos="0.04 0 0" quat="0.5 0.5 -0.5 -0.5"/>
          <geom name="LF_THIGH" class="thigh"/>
          <geom name="LF_KNEE" class="knee"/>
          <body name="LF_SHANK" pos="0.1003 0 -0.285">
            <inertial mass="0.58842" pos="0.005462 -0.0612528 -0.0806598"
                      quat="0.992934 -0.115904 -0.00105487 -0.0254421" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="LF_KFE" axis="1 0 0" range="-9.42478 9.42478"/>
            <geom name="LF_SHANK" class="shank" fromto="0.01305 -0.08795 -0.03 0.01305 -0.08795 -0.29"/>
            <geom name="LF_FOOT" class="foot" pos="0.01305 -0.08795 -0.31547"/>
          </body>
        </body>
      </body>

      <body name="LH_HIP" pos="-0.2999 0.104 0" quat="0 0 0.965926 -0.258819">
        <inertial mass="2.781" pos="0.0567633 0.015294 -0.00829784" quat="0.13524 0.679072 0.127985 0.710065"
                  diaginertia="0.00585928 0.0049205 0.00329064"/>
        <joint name="LH_HAA" axis="-1 0 0" range="-0.72 0.49"/>
        <geom class="visual" type="cylinder" size="0.05 0.07" pos="0.0599 0.0119598 -0.006905"
              quat="-0.353553 0.612372 0.612372 0.353553"/>
        <body name="LH_THIGH" pos="0.0599 0.0725816 -0.041905" quat="0.183013 0.683013 0.683013 -0.183013">
          <inertial mass="3.071" pos="0.0308147 4.64995e-05 -0.245696" quat="0.992775 -0.00512735 -0.0806685 0.0886811"
                    diaginertia="0.0302511 0.0298933 0.0041845"/>
          <joint name="LH_HFE" axis="1 0 0" range="-9.42478 9.42478"/>
          <geom class="visual" type="cylinder" size="0.065 0.04" pos="0.04 0 0" quat="0.5 0.5 -0.5 -0.5"/>
          <geom name="LH_THIGH" class="thigh"/>
          <geom name="LH_KNEE" class="knee"/>
          <body name="LH_SHANK" pos="0.1003 0 -0.285">
            <inertial mass="0.58842" pos="0.005462 0.0612528 -0.0806598" quat="0.992934 0.115904 -0.00105487 0.0254421"
                      diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="LH_KFE" axis="1 0 0" range="-9.42478 9.42478"/>
            <geom name="LH_SHANK" class="shank" fromto="0.01305 0.08795 -0.03 0.01305 0.08795 -0.29"/>
            <geom name="LH_FOOT" class="foot" pos="0.01305 0.08795 -0.31547"/>
          </body>
        </body>
      </body>

      <body name="RF_HIP" pos="0.2999 -0.104 0" quat="0.258819 -0.965926 0 0">
        <inertial mass="2.781" pos="0.0567633 0.015294 -0.00829784" quat="0.13524 0.679072 0.127985 0.710065"
                  diaginertia="0.00585928 0.0049205 0.00329064"/>
        <joint name="RF_HAA" axis="1 0 0" range="-0.49 0.72"/>
        <geom class="visual" type="cylinder" size="0.05 0.07" pos="0.0599 0.0119598 -0.006905"
              quat="-0.353553 0.612372 0.612372 0.353553"/>
        <body name="RF_THIGH" pos="0.0599 0.0725816 -0.041905" quat="0.183013 0.683013 0.683013 -0.183013">
          <inertial mass="3.071" pos="0.0308147 4.64995e-05 -0.245696" quat="0.992775 -0.00512735 -0.0806685 0.0886811"
                    diaginertia="0.0302511 0.0298933 0.0041845"/>
          <joint name="RF_HFE" axis="-1 0 0" range="-9.42478 9.42478"/>
          <geom class="visual" type="cylinder" size="0.065 0.04" pos="0.04 0 0" quat="0.5 0.5 0.5 0.5"/>
          <geom name="RF_THIGH" class="thigh"/>
          <geom name="RF_KNEE" class="knee"/>
          <body name="RF_SHANK" pos="0.1003 0 -0.285">
            <inertial mass="0.58842" pos="0.005462 0.0612528 -0.0806598" quat="0.992934 0.115904 -0.00105487 0.0254421"
                      diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="RF_KFE" axis="-1 0 0" range="-9.42478 9.42478"/>
            <geom name="RF_SHANK" class="shank" fromto="0.01305 0.08795 -0.03 0.01305 0.08795 -0.29"/>
            <geom name="RF_FOOT" class="foot" pos="0.01305 0.08795 -0.31547"/>
          </body>
        </body>
      </body>

      <body name="RH_HIP" pos="-0.2999 -0.104 0" quat="0 0 -0.965926 -0.258819">
        <inertial mass="2.781" pos="0.0566606 -0.015294 -0.00829784" quat="-0.127978 0.709783 -0.135278 0.679359"
                  diaginertia="0.00585729 0.00491868 0.00329081"/>
        <joint name="RH_HAA" axis="-1 0 0" range="-0.49 0.72"/>
        <geom class="visual" type="cylinder" size="0.05 0.07" pos="0.0599 -0.0119598 -0.006905"
              quat="0.353553 0.612372 -0.612372 0.353553"/>
        <body name="RH_THIGH" pos="0.0599 -0.0725816 -0.041905" quat="-0.183013 0.683013 -0.683013 -0.183013">
          <inertial mass="3.071" pos="0.0308147 4.64995e-05 -0.245696" quat="0.993166 -0.00515309 -0.0806592 0.0841972"
                    diaginertia="0.03025 0.0298943 0.00418465"/>
          <joint name="RH_HFE" axis="-1 0 0" range="-9.42478 9.42478"/>
          <geom class="visual" type="cylinder" size="0.065 0.04" pos="0.04 0 0" quat="0.5 0.5 0.5 0.5"/>
          <geom name="RH_THIGH" class="thigh"/>
          <geom name="RH_KNEE" class="knee"/>
          <body name="RH_SHANK" pos="0.1003 0 -0.285">
            <inertial mass="0.58842" pos="0.005462 -0.0612528 -0.0806598"
                      quat="0.992934 -0.115904 -0.00105487 -0.0254421" diaginertia="0.0101637 0.00923838 0.00111927"/>
            <joint name="RH_KFE" axis="-1 0 0" range="-9.42478 9.42478"/>
            <geom name="RH_SHANK" class="shank" fromto="0.01305 -0.08795 -0.03 0.01305 -0.08795 -0.29"/>
            <geom name="RH_FOOT" class="foot" pos="0.01305 -0.08795 -0.31547"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="LF_HAA" joint="LF_HAA"/>
    <position name="LF_HFE" joint="LF_HFE"/>
    <position name="LF_KFE" joint="LF_KFE"/>
    <position name="LH_HAA" joint="LH_HAA"/>
    <position name="LH_HFE" joint="LH_HFE"/>
    <position name="LH_KFE" joint="LH_KFE"/>
    <position name="RF_HAA" joint="RF_HAA"/>
    <position name="RF_HFE" joint="RF_HFE"/>
    <position name="RF_KFE" joint="RF_KFE"/>
    <position name="RH_HAA" joint="RH_HAA"/>
    <position name="RH_HFE" joint="RH_HFE"/>
    <position name="RH_KFE" joint="RH_KFE"/>
  </actuator>

  <sensor>
    <contact name="base_contact" body1="base" data="found force" reduce="netforce"/>
    <contact name="LF_THIGH_contact" body1="LF_THIGH" data="found force" reduce="netforce"/>
    <contact name="LH_THIGH_contact" body1="LH_THIGH" data="found force" reduce="netforce"/>
    <contact name="RF_THIGH_contact" body1="RF_THIGH" data="found force" reduce="netforce"/>
    <contact name="RH_THIGH_contact" body1="RH_THIGH" data="found force" reduce="netforce"/>
    <contact name="LF_FOOT_contact" geom1="LF_FOOT" data="found force" reduce="netforce"/>
    <contact name="LH_FOOT_contact" geom1="LH_FOOT" data="found force" reduce="netforce"/>
    <contact name="RF_FOOT_contact" geom1="RF_FOOT" data="found force" reduce="netforce"/>
    <contact name="RH_FOOT_contact" geom1="RH_FOOT" data="found force" reduce="netforce"/>
  </sensor>
</mujoco>
