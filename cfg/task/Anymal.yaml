# Anymal (schema: isaacgym_envs/tasks/anymal.py AnymalTaskConfig): ANYmal C walks to per-world velocity commands on
# flat ground. IsaacGymEnvs' Anymal.yaml values and keys; control at 50 Hz, 2 physics substeps (100 Hz).
name: Anymal
env:
  numEnvs: 4096
  numActions: 12
  episodeLength: 2500           # control steps; follows learn.episodeLength_s unless given another value
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  baseInitState:
    pos: [0.0, 0.0, 0.62]       # m; on rough ground: the height above each world's tile
    rot: [0.0, 0.0, 0.0, 1.0]   # x, y, z, w
    vLinear: [0.0, 0.0, 0.0]    # m/s (episodes start at rest)
    vAngular: [0.0, 0.0, 0.0]   # rad/s
  randomCommandVelocityRanges:  # each world's command ~ U(low, high), drawn on its reset
    linear_x: [-2.0, 2.0]       # m/s, forward (base frame)
    linear_y: [-1.0, 1.0]       # m/s, to the left
    yaw: [-1.0, 1.0]            # rad/s
  commands:                     # ours (isaacgym_envs/tasks/base/commands.py CommandsConfig)
    resampling_time: 0.0        # s between new commands in an episode; 0: on reset only (IsaacGymEnvs)
    standing_fraction: 0.0      # fraction of draws that are the zero command
    forward_fraction: 0.0       # fraction of draws that walk straight ahead: vx = max(|vx|, 0.3) m/s, no vy, no yaw
    zero_below: 0.0             # m/s: a drawn xy speed below this becomes a zero command
    fixed: null                 # [vx, vy, yaw_rate]: every world's command (playback), e.g. task.env.commands.fixed=[1.0,0.0,0.0]
  control:                      # the PD drive: the MJCF position servos' kp and kv (torques limited to +-80 N m)
    stiffness: 85.0             # N m/rad
    damping: 2.0                # N m s/rad
    actionScale: 0.5            # joint target = actionScale x action + defaultJointAngles
    controlFrequencyInv: 1      # the same as env.controlFrequencyInv (IsaacGymEnvs' place for it)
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
    # rewards (each x the control period)
    linearVelocityXYRewardScale: 1.0
    angularVelocityZRewardScale: 0.5
    torqueRewardScale: -0.000025
    # observation scales
    linearVelocityScale: 2.0
    angularVelocityScale: 0.25
    dofPositionScale: 1.0
    dofVelocityScale: 0.05
    episodeLength_s: 50.0       # s (2500 control steps)
sim:
  dt: 0.02                      # s per sim.step(): 50 Hz control (IsaacGymEnvs' value)
  substeps: 2
  use_graph: true
  capture_step: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: null
  njmax: null
  max_unstable_fraction: 0.01  # stop when more world-steps than this blow up or overflow per epoch
  max_qvel: 1000.0           # rad/s or m/s: a faster dof has blown up (reset as a NaN world is)
randomize: false                # true (or top-level randomize=True): apply `randomization` below; see README "Domain randomization"
randomization:                  # schema: isaacgym_envs/config/randomization.py; only the physics named are batched
  physics:                      # name: {enabled: true, range: [low, high], distribution: uniform|loguniform|gaussian,
                                #        operation: scaling|additive, resample_interval: 0 (on reset) | N steps,
                                #        schedule_steps: 0 | N (widen from nominal to range over N control steps)}
    friction: {enabled: true, range: [0.5, 1.5], distribution: uniform, operation: scaling}    # geom sliding friction
    mass: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}        # body mass (inertia scaled with it)
    com: {enabled: true, range: [-0.01, 0.01], distribution: uniform, operation: additive}     # m, body centre-of-mass offset
    damping: {enabled: true, range: [0.8, 1.2], distribution: loguniform, operation: scaling}  # hinge/slide dof damping (0 here)
    armature: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}    # (0 here)
    actuator_gain: {enabled: true, range: [0.9, 1.1], distribution: gaussian, operation: scaling}  # the servos' kp
    gravity: {enabled: true, range: [-0.3, 0.3], distribution: uniform, operation: additive, resample_interval: 500}  # m/s^2
    restitution: {enabled: false, range: [0.0, 0.0], distribution: uniform, operation: absolute}  # the coefficient itself
  push:                         # a horizontal force on `body` every `interval` control steps for `duration` steps
    enabled: true
    body: ''                    # empty: the first body below the world (base)
    force_range: [0.0, 50.0]    # N
    interval: 200
    duration: 5
  observation_noise:            # additive gaussian on the returned observations
    std: 0.0                    # every column
    terms: {}                   # name -> std, names of Anymal.obs_layout (root_lin_vel_b, dof_pos, ...)
    ranges: []                  # [[start, stop, std], ...] column ranges
  action_noise_std: 0.01
  action_latency: 1             # control steps
  terrain:                      # ground slopes: gravity tilted per world, drawn on reset (docs/randomization.md)
    slope_deg: [0.0, 0.0]       # [low, high] degrees; [0, 0]: flat
terrain:                        # the ground (schema: isaacgym_envs/config/terrain.py; docs/terrain.md)
  type: flat                    # flat: the floor plane; rough: levels x tiles tiles of bumps; mixed: IsaacGymEnvs' map
  levels: 10                    # rough: rows of tiles, difficulty rising linearly from difficulty[0] to difficulty[1]
  tiles: 4                      # rough: tiles per level, each its own random ground
  tile_size: [8.0, 8.0]         # rough: m, [x, y]
  difficulty: [0.0, 1.0]        # rough: of the first and the last level
  max_height: 0.1               # rough: m, bump height at difficulty 1
  bump_size: 0.4                # rough: m between random heights
  resolution: 0.1               # rough: m per heightfield cell
  border: 1.0                   # m: the episode ends (time-out) when the root gets this close to its patch's edge
  curriculum: true              # up a level after getting promote_distance from the spawn point, down after a fall
  start_level: 0                # rough: worlds start at levels 0..start_level
  promote_distance: 3.0         # m
  demote_fraction: 0.25         # with a commanded distance: down a level short of this fraction of it
  seed: 0                       # the heightfield's random heights
  staticFriction: null          # the heightfield's sliding friction; null: the floor's
  numLevels: 10                 # mixed: rows of tiles, level k at difficulty k / numLevels
  numTerrains: 20               # mixed: columns of tiles, each of one type
  mapLength: 8.0                # mixed: m, a tile along y (the levels)
  mapWidth: 8.0                 # mixed: m, a tile along x
  terrainProportions: [0.1, 0.1, 0.35, 0.25, 0.2]  # mixed: smooth, rough slope, stairs up, down, discrete(, stones)
  maxInitMapLevel: 0            # mixed: worlds start at levels 0..maxInitMapLevel
  horizontalScale: 0.1          # mixed: m between heightfield samples
  verticalScale: 0.005          # mixed: m, the heights' quantum
  borderSize: 20.0              # mixed: m of flat ground around the tiles
