# G1 (schema: isaacgym_envs/tasks/g1.py G1TaskConfig): Unitree's G1 humanoid (29 joints) walks to velocity commands on
# flat ground, or on task.terrain's. The robot's constants are mjlab 1.6.0's
# (mjlab/asset_zoo/robots/unitree_g1/g1_constants.py; assets/unitree_g1/PROVENANCE.md): servo gains, action scales,
# the knees-bent pose; command ranges, 5 ms physics steps and decimation 4 are mjlab's velocity task's
# (mjlab/tasks/velocity/velocity_env_cfg.py); reward weights are mjlab's G1 velocity task's where it has the term.
# The rest is Go1's / AnymalTerrain's legged stack (docs/legged.md).
name: G1
env:
  numEnvs: 4096
  numObservations: 239          # 12 + 3 x 29 joints + 140 height points (checked)
  numActions: 29
  episodeLength: 1000           # control steps; follows learn.episodeLength_s unless given another value
  controlFrequencyInv: 1        # follows control.decimation / sim.substeps
  clipObservations: 5.0
  clipActions: 1.0              # kept for G1 (mjlab does not clip): unclipped, its exploration noise threw it over
                                # (benchmarks/results/runs/G1_512_CPU_2core_unclipped_5min.json); Go1 trains unclipped
  baseInitState:
    pos: [0.0, 0.0, 0.76]       # m: g1_constants.py KNEES_BENT_KEYFRAME; on rough ground the height above each world's tile
    rot: [0.0, 0.0, 0.0, 1.0]   # x, y, z, w
    vLinear: [0.0, 0.0, 0.0]
    vAngular: [0.0, 0.0, 0.0]
  randomCommandVelocityRanges:  # mjlab's velocity task (UniformVelocityCommandCfg.ranges)
    linear_x: [-1.0, 1.0]       # m/s
    linear_y: [-1.0, 1.0]       # m/s
    yaw: [-0.5, 0.5]            # rad/s (heading_command false)
  commands:
    resampling_time: 5.0        # s (mjlab: 3-8 s)
    standing_fraction: 0.1      # mjlab's rel_standing_envs
    forward_fraction: 0.2       # mjlab's rel_forward_envs: vx = max(|vx|, 0.3) m/s, no vy, no yaw rate
    zero_below: 0.0
    heading_command: false
    fixed: null                 # [vx, vy, yaw_rate]: every world's command (playback)
  control:                      # g1_constants.py, by actuator: joint-name regex -> value, first match wins
    stiffness:                  # N m/rad: armature x (2 pi 10 Hz)^2
      ".*wrist_(pitch|yaw).*": 16.7783                          # 4010
      "(waist_(pitch|roll)|.*ankle_(pitch|roll)).*": 28.5012   # 2 x 5020 through a linkage
      "(.*hip_(pitch|yaw)|waist_yaw).*": 40.1792               # 7520-14
      ".*(hip_roll|knee).*": 99.0984                           # 7520-22
      ".*": 14.2506                                            # 5020: shoulders, elbows, wrist roll
    damping:                    # N m s/rad: 2 x 2.0 x armature x 2 pi 10 Hz
      ".*wrist_(pitch|yaw).*": 1.06814
      "(waist_(pitch|roll)|.*ankle_(pitch|roll)).*": 1.81445
      "(.*hip_(pitch|yaw)|waist_yaw).*": 2.55789
      ".*(hip_roll|knee).*": 6.3088
      ".*": 0.907223
    actionScale:                # G1_ACTION_SCALE: 0.25 x effort limit / kp
      ".*wrist_(pitch|yaw).*": 0.0745009
      "(waist_(pitch|roll)|.*ankle_(pitch|roll)).*": 0.438577
      "(.*hip_(pitch|yaw)|waist_yaw).*": 0.547546
      ".*(hip_roll|knee).*": 0.350661
      ".*": 0.438577
    decimation: 4               # mjlab's velocity task: 4 physics steps per control step
  defaultJointAngles:           # rad: g1_constants.py KNEES_BENT_KEYFRAME (the others 0)
    left_hip_pitch_joint: -0.312
    left_hip_roll_joint: 0.0
    left_hip_yaw_joint: 0.0
    left_knee_joint: 0.669
    left_ankle_pitch_joint: -0.363
    left_ankle_roll_joint: 0.0
    right_hip_pitch_joint: -0.312
    right_hip_roll_joint: 0.0
    right_hip_yaw_joint: 0.0
    right_knee_joint: 0.669
    right_ankle_pitch_joint: -0.363
    right_ankle_roll_joint: 0.0
    waist_yaw_joint: 0.0
    waist_roll_joint: 0.0
    waist_pitch_joint: 0.0
    left_shoulder_pitch_joint: 0.2
    left_shoulder_roll_joint: 0.2
    left_shoulder_yaw_joint: 0.0
    left_elbow_joint: 0.6
    left_wrist_roll_joint: 0.0
    left_wrist_pitch_joint: 0.0
    left_wrist_yaw_joint: 0.0
    right_shoulder_pitch_joint: 0.2
    right_shoulder_roll_joint: -0.2
    right_shoulder_yaw_joint: 0.0
    right_elbow_joint: 0.6
    right_wrist_roll_joint: 0.0
    right_wrist_pitch_joint: 0.0
    right_wrist_yaw_joint: 0.0
  learn:
    allowKneeContacts: false    # a knee on the ground ends the episode (as the pelvis, torso, or a 70-degree tilt)
    # rewards (each x the control period); AnymalTerrain's terms, mjlab's G1 weights where it has the term
    terminalReward: 0.0
    linearVelocityXYRewardScale: 2.0    # mjlab track_linear_velocity
    linearVelocityZRewardScale: -2.0
    angularVelocityXYRewardScale: -0.05  # mjlab body_ang_vel
    angularVelocityZRewardScale: 2.0    # mjlab track_angular_velocity
    orientationRewardScale: 0.0
    torqueRewardScale: -0.00001
    jointAccRewardScale: -0.0005
    baseHeightRewardScale: 0.0
    feetAirTimeRewardScale: 0.0         # mjlab's G1: 0; (air time - 0.5 s) charges every shorter step
    kneeCollisionRewardScale: 0.0
    feetStumbleRewardScale: 0.0
    actionRateRewardScale: -0.1         # mjlab action_rate_l2
    hipRewardScale: 0.0
    # the humanoid's terms (tasks/g1.py)
    feetSlideRewardScale: -0.1          # mjlab foot_slip
    feetClearanceRewardScale: -2.0      # mjlab foot_clearance
    feetClearanceTarget: 0.1            # m (mjlab's target_height)
    uprightRewardScale: 1.0             # mjlab upright
    jointLimitRewardScale: -1.0         # mjlab dof_pos_limits
    armPoseRewardScale: -0.1
    selfCollisionRewardScale: -1.0      # mjlab self_collisions
    poseRewardScale: 1.0                # mjlab pose: exp(-mean ((q - default) / std)^2), std by command speed
    poseStdStanding: {".*": 0.05}       # rad (mjlab's G1 stds, config/g1/env_cfgs.py): |command| < walking speed
    poseStdWalking: {".*hip_pitch.*": 0.3, ".*hip_roll.*": 0.15, ".*hip_yaw.*": 0.15, ".*knee.*": 0.35,
                     ".*ankle_pitch.*": 0.25, ".*ankle_roll.*": 0.1, ".*waist_yaw.*": 0.2, ".*waist_roll.*": 0.08,
                     ".*waist_pitch.*": 0.1, ".*shoulder_pitch.*": 0.15, ".*shoulder_roll.*": 0.15,
                     ".*shoulder_yaw.*": 0.1, ".*elbow.*": 0.15, ".*wrist.*": 0.3}
    poseStdRunning: {".*hip_pitch.*": 0.5, ".*hip_roll.*": 0.2, ".*hip_yaw.*": 0.2, ".*knee.*": 0.6,
                     ".*ankle_pitch.*": 0.35, ".*ankle_roll.*": 0.15, ".*waist_yaw.*": 0.3, ".*waist_roll.*": 0.08,
                     ".*waist_pitch.*": 0.2, ".*shoulder_pitch.*": 0.5, ".*shoulder_roll.*": 0.2,
                     ".*shoulder_yaw.*": 0.15, ".*elbow.*": 0.35, ".*wrist.*": 0.3}
    poseWalkingSpeed: 0.05              # m/s + rad/s: |command_xy| + |yaw rate| from which the walking stds apply
    poseRunningSpeed: 1.5               # and the running stds
    angularMomentumRewardScale: -0.02   # mjlab angular_momentum: |whole-body angular momentum|^2
    # observation scales
    linearVelocityScale: 2.0
    angularVelocityScale: 0.25
    dofPositionScale: 1.0
    dofVelocityScale: 0.05
    heightMeasurementScale: 5.0
    # uniform observation noise: U(-1, 1) x value x noiseLevel x the term's scale
    addNoise: true
    noiseLevel: 1.0
    dofPositionNoise: 0.01
    dofVelocityNoise: 1.5
    linearVelocityNoise: 0.1
    angularVelocityNoise: 0.2
    gravityNoise: 0.05
    heightMeasurementNoise: 0.06
    # with randomize on, these set randomization.physics.friction and randomization.push
    randomizeFriction: true
    frictionRange: [0.5, 1.25]
    pushRobots: true
    pushInterval_s: 15.0        # s
    episodeLength_s: 20.0       # s (1000 control steps)
sim:
  dt: 0.02                      # s per sim.step(): 50 Hz control
  substeps: 4                   # 5 ms physics steps (mjlab: timestep 0.005, decimation 4)
  use_graph: true
  capture_step: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: 64                  # per world; fixed for rough ground (schema: AnymalTerrainSimConfig)
  njmax: 400                   # constraint rows per world (a spawn-tile rollout finds too few)
  max_unstable_fraction: 0.01
  max_qvel: 1000.0           # rad/s or m/s: a faster dof has blown up (reset as a NaN world is)
randomize: false                # true: friction and pushes (from learn), action latency and noise below
randomization:
  push:
    force_range: [0.0, 200.0]   # override: N: about 0.6 m/s over 0.1 s for the 35 kg robot
    duration: 5
  action_noise_std: 0.01
  action_latency: 1             # control steps
terrain:                        # the ground (schema: isaacgym_envs/config/terrain.py; docs/terrain.md)
  type: flat                    # flat: the floor plane; rough: tiles of bumps; mixed: IsaacGymEnvs' map
  border: 1.0
  curriculum: true
  max_height: 0.05              # override: rough: m, bump height at difficulty 1
