# AnymalTerrain (schema: isaacgym_envs/tasks/anymal_terrain.py AnymalTerrainTaskConfig): ANYmal C walks to velocity
# commands over IsaacGymEnvs' mixed map of slopes, stairs and obstacles. IsaacGymEnvs' AnymalTerrain.yaml keys and
# values; control at 50 Hz, 4 physics steps of 5 ms each (its dt 0.005 and decimation 4).
name: AnymalTerrain
env:
  numEnvs: 4096
  numObservations: 188          # 48 + 140 height points (checked)
  numActions: 12
  episodeLength: 1000           # control steps; follows learn.episodeLength_s unless given another value
  controlFrequencyInv: 1        # sim.step() calls per control step; follows control.decimation / sim.substeps
  clipObservations: 5.0
  clipActions: 1.0
  baseInitState:
    pos: [0.0, 0.0, 0.62]       # m; on the map: the height above each world's tile centre
    rot: [0.0, 0.0, 0.0, 1.0]   # x, y, z, w
    vLinear: [0.0, 0.0, 0.0]    # m/s (episodes start at rest)
    vAngular: [0.0, 0.0, 0.0]   # rad/s
  randomCommandVelocityRanges:  # each world's command ~ U(low, high), drawn on its reset
    linear_x: [-1.0, 1.0]       # m/s, forward (base frame)
    linear_y: [-1.0, 1.0]       # m/s, to the left
    yaw: [-3.14, 3.14]          # rad: the heading (commands.heading_command), else a yaw rate in rad/s
  commands:                     # ours (isaacgym_envs/tasks/base/commands.py CommandsConfig, + heading_command)
    resampling_time: 0.0        # s between new commands in an episode; 0: on reset only (IsaacGymEnvs)
    standing_fraction: 0.0      # fraction of draws that are the zero command
    zero_below: 0.25            # m/s: a drawn xy speed below this becomes a zero command (IsaacGymEnvs)
    heading_command: true       # the yaw-rate command follows a drawn heading: clip(0.5 x heading error, -1, 1)
    fixed: null                 # [vx, vy, yaw_rate]: every world's command (playback), e.g. task.env.commands.fixed=[1.0,0.0,0.0]
  control:                      # the PD drive: the MJCF position servos' kp and kv (torques limited to +-80 N m)
    stiffness: 80.0             # N m/rad
    damping: 2.0                # N m s/rad
    actionScale: 0.5            # joint target = actionScale x action + defaultJointAngles
    decimation: 4               # physics steps per control step, the PD law applied in each
  defaultJointAngles:           # rad, the targets when the action is 0
    LF_HAA: 0.03
    LH_HAA: 0.03
    RF_HAA: -0.03
    RH_HAA: -0.03
    LF_HFE: 0.4
    LH_HFE: -0.4
    RF_HFE: 0.4
    RH_HFE: -0.4
    LF_KFE: -0.8
    LH_KFE: 0.8
    RF_KFE: -0.8
    RH_KFE: 0.8
  learn:
    allowKneeContacts: true     # false: a thigh touching the ground also ends the episode
    # rewards (each x the control period)
    terminalReward: 0.0
    linearVelocityXYRewardScale: 1.0
    linearVelocityZRewardScale: -4.0
    angularVelocityXYRewardScale: -0.05
    angularVelocityZRewardScale: 0.5
    orientationRewardScale: 0.0
    torqueRewardScale: -0.00002
    jointAccRewardScale: -0.0005
    baseHeightRewardScale: 0.0
    feetAirTimeRewardScale: 1.0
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
    pushInterval_s: 15.0        # s (push.interval: 750 control steps)
    episodeLength_s: 20.0       # s (1000 control steps)
sim:
  dt: 0.02                      # s per sim.step(): 50 Hz control
  substeps: 4                   # 5 ms physics steps (IsaacGymEnvs: dt 0.005, decimation 4)
  use_graph: true
  capture_step: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: 64                  # per world; fixed for rough ground (schema: AnymalTerrainSimConfig)
  njmax: 400                   # constraint rows per world (a spawn-tile rollout finds too few)
  max_unstable_fraction: 0.01  # stop when more world-steps than this blow up or overflow per epoch
  max_qvel: 1000.0           # rad/s or m/s: a faster dof has blown up (reset as a NaN world is)
randomize: true                 # override: friction, mass, pushes, action latency and noise below (the observation noise is learn's)
randomization:                  # schema: isaacgym_envs/config/randomization.py; only the physics named are batched
  physics:
    friction: {enabled: true, range: [0.5, 1.25], distribution: uniform, operation: scaling}  # follows learn.frictionRange
    mass: {enabled: false, range: [0.9, 1.1], distribution: uniform, operation: scaling}    # override: off as in IsaacGymEnvs; on the mixed map MuJoCo Warp blows up worlds with it (docs/legged.md)
    com: {enabled: false, range: [-0.01, 0.01], distribution: uniform, operation: additive}  # override
    damping: {enabled: false, range: [0.8, 1.2], distribution: loguniform, operation: scaling}  # override
    armature: {enabled: false, range: [0.8, 1.2], distribution: uniform, operation: scaling}  # override
    actuator_gain: {enabled: false, range: [0.9, 1.1], distribution: gaussian, operation: scaling}  # override
    gravity: {enabled: false, range: [-0.3, 0.3], distribution: uniform, operation: additive, resample_interval: 500}  # override
    restitution: {enabled: false, range: [0.0, 0.0], distribution: uniform, operation: absolute}
  push:                         # a horizontal force on the base for `duration` steps every learn.pushInterval_s
    enabled: true               # follows learn.pushRobots
    body: ''                    # empty: the first body below the world (base)
    force_range: [0.0, 450.0]   # override: N: up to about 1 m/s for the 45 kg robot over 0.1 s (IsaacGymEnvs kicks the base to U(-1, 1) m/s)
    duration: 5
  observation_noise:            # additive gaussian on top of learn's uniform noise
    std: 0.0
    terms: {}                   # name -> std, names of AnymalTerrain.obs_layout (root_lin_vel_b, height_scan, ...)
    ranges: []
  action_noise_std: 0.01
  action_latency: 1             # control steps
  terrain:
    slope_deg: [0.0, 0.0]       # tilted gravity: off, the map has its own slopes
terrain:                        # the ground (schema: isaacgym_envs/config/terrain.py; docs/terrain.md)
  type: mixed                   # override: IsaacGymEnvs' map (its terrainType: trimesh); flat: the floor plane
  border: 1.0                   # m: the episode ends (time-out) when the root gets this close to the map's edge
  curriculum: true              # up a level past half a tile, down short of demote_fraction x the commanded distance
  demote_fraction: 0.25
  seed: 0
  staticFriction: 1.0  # override
  numLevels: 10                 # rows of tiles, level k at difficulty k / numLevels
  numTerrains: 20               # columns of tiles, each of one type
  mapLength: 8.0                # m, a tile along y (the levels)
  mapWidth: 8.0                 # m, a tile along x
  terrainProportions: [0.1, 0.1, 0.35, 0.25, 0.2]  # smooth slope, rough slope, stairs up, stairs down, discrete(, stones)
  maxInitMapLevel: 0            # worlds start at levels 0..maxInitMapLevel
  horizontalScale: 0.1          # m between heightfield samples
  verticalScale: 0.005          # m, the heights' quantum
  borderSize: 20.0              # m of flat ground around the tiles
