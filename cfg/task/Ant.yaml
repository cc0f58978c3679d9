# Ant (schema: isaacgym_envs/tasks/ant.py AntTaskConfig). Control at 60 Hz, 2 physics substeps (120 Hz).
name: Ant
env:
  numEnvs: 4096
  numActions: 8
  episodeLength: 1000
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  startHeight: 0.55
  targetDistance: 1000.0
  headingWeight: 0.5
  upWeight: 0.1
  actionsCost: 0.005
  energyCost: 0.05
  dofVelocityScale: 0.2
  contactForceScale: 0.1
  jointsAtLimitCost: 0.1
  deathCost: -2.0
  terminationHeight: 0.31
  aliveReward: 0.5
  resetPositionNoise: 0.2
  resetVelocityNoise: 0.1
sim:
  dt: 0.0166                  # s per sim.step(): 60 Hz control (IsaacGymEnvs' value)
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
    damping: {enabled: true, range: [0.8, 1.2], distribution: loguniform, operation: scaling}  # hinge/slide dof damping
    armature: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}
    actuator_gain: {enabled: true, range: [0.9, 1.1], distribution: gaussian, operation: scaling}
    gravity: {enabled: true, range: [-0.3, 0.3], distribution: uniform, operation: additive, resample_interval: 500}  # m/s^2
    restitution: {enabled: false, range: [0.0, 0.0], distribution: uniform, operation: absolute}  # the coefficient itself
  push:                         # a horizontal force on `body` every `interval` control steps for `duration` steps
    enabled: true
    body: torso                 # override
    force_range: [0.0, 5.0]     # override: N; the default 0-50 N would throw the 0.9 kg ant
    interval: 200
    duration: 5
  observation_noise:            # additive gaussian on the returned observations
    std: 0.0                    # every column
    terms: {dof_pos_scaled: 0.01, dof_vel_scaled: 0.05}   # override: name -> std, names of Ant.obs_layout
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
