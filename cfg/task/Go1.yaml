# Go1 (schema: isaacgym_envs/tasks/go1.py Go1TaskConfig): Unitree's Go1 walks to velocity commands on flat ground, or
# on task.terrain's rough or mixed ground. The robot's constants are mjlab 1.6.0's
# (mjlab/asset_zoo/robots/unitree_go1/go1_constants.py; assets/unitree_go1/PROVENANCE.md): servo gains, action scales,
# the standing pose; the command ranges, 5 ms physics steps and decimation 4 are mjlab's velocity task's
# (mjlab/tasks/velocity/velocity_env_cfg.py). The rest is AnymalTerrain's legged stack (docs/legged.md).
name: Go1
env:
  numEnvs: 4096
  numObservations: 188          # 48 + 140 height points (checked); on flat ground the scan reads the base height
  numActions: 12
  episodeLength: 1000           # control steps; follows learn.episodeLength_s unless given another value
  controlFrequencyInv: 1        # follows control.decimation / sim.substeps
  clipObservations: 5.0
  clipActions: 100.0            # override: as good as none, as mjlab trains: at +-1, 12-85% of Go1's actions sat at the
                                # clip and it did not walk (docs/tasks.md#go1); the joint and effort limits bound them
  baseInitState:
    pos: [0.0, 0.0, 0.278]      # m: go1_constants.py INIT_STATE; on rough ground the height above each world's tile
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
  control:                      # go1_constants.py: joint-name regex -> value, first match wins
    stiffness: {".*_calf_joint": 35.7643, ".*": 15.8952}   # N m/rad: STIFFNESS_KNEE, STIFFNESS_HIP
    damping: {".*_calf_joint": 2.27683, ".*": 1.01192}     # N m s/rad: DAMPING_KNEE, DAMPING_HIP
    actionScale: {".*_calf_joint": 0.248502, ".*": 0.372753}  # GO1_ACTION_SCALE: 0.25 x effort / kp
    decimation: 4               # mjlab's velocity task: 4 physics steps per control step
  defaultJointAngles:           # rad: go1_constants.py INIT_STATE
    FR_hip_joint: 0.1
    FR_thigh_joint: 0.9
    FR_calf_joint: -1.8
    FL_hip_joint: -0.1
    FL_thigh_joint: 0.9
    FL_calf_joint: -1.8
    RR_hip_joint: 0.1
    RR_thigh_joint: 0.9
    RR_calf_joint: -1.8
    RL_hip_joint: -0.1
    RL_thigh_joint: 0.9
    RL_calf_joint: -1.8
  learn:
    allowKneeContacts: true     # false: a thigh touching the ground also ends the episode
    # rewards (each x the control period); AnymalTerrain's terms
    terminalReward: 0.0
    linearVelocityXYRewardScale: 1.0
    linearVelocityZRewardScale: -4.0
    angularVelocityXYRewardScale: -0.05
    angularVelocityZRewardScale: 0.5
    orientationRewardScale: 0.0
    torqueRewardScale: -0.0002  # Go1's torques are about 1/3 of ANYmal's
    jointAccRewardScale: -0.0005
    baseHeightRewardScale: 0.0
    feetAirTimeRewardScale: 0.0   # mjlab's Go1: 0; (air time - 0.5 s) charges Go1's shorter swings (go1.py)
    kneeCollisionRewardScale: -0.25
    feetStumbleRewardScale: 0.0
    actionRateRewardScale: -0.01
    hipRewardScale: 0.0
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
    force_range: [0.0, 100.0]   # override: N: about 0.8 m/s over 0.1 s for the 12 kg robot
    duration: 5
  action_noise_std: 0.01
  action_latency: 1             # control steps
terrain:                        # the ground (schema: isaacgym_envs/config/terrain.py; docs/terrain.md)
  type: flat                    # flat: the floor plane; rough: tiles of bumps; mixed: IsaacGymEnvs' map
  border: 1.0
  curriculum: true
  max_height: 0.05              # override: rough: m, bump height at difficulty 1 (the robot is half ANYmal's height)
