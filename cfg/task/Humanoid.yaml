# Humanoid (schema: isaacgym_envs/tasks/humanoid.py HumanoidTaskConfig). Control at 60 Hz, 2 physics substeps (120 Hz).
name: Humanoid
env:
  numEnvs: 4096
  numActions: 21
  episodeLength: 1000
  controlFrequencyInv: 1
  clipObservations: 100.0
  clipActions: 1.0
  startHeight: 0.96
  resetPositionNoise: 0.1
  resetVelocityNoise: 0.1
  # Keyword arguments of compute_locomotion_reward. alive 0.5 / velocity 3 (the function's defaults are 2 / 1.5):
  # with 2 / 1.5, standing still earns 3.2 of walking's 4.5 per step and PPO stays standing (351 M env steps, H100);
  # 0.5 / 3 walks at 1 m/s within 67 s of training (README "Humanoid", benchmarks/results/runs/Humanoid_sweep_*).
  reward:
    target_velocity: 1.0
    target_height: 0.9
    alive_bonus: 0.5
    velocity_weight: 3.0
    energy_weight: 1.0e-5
    height_weight: 1.0
    angular_penalty_weight: 0.1
    fall_threshold: 0.4
sim:
  dt: 0.016666666666666666    # 1/60 s, what the shipped policy (assets/policies/Humanoid.pth) was trained at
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
    body: ''                    # empty: the first body below the world (torso)
    force_range: [0.0, 50.0]    # N
    interval: 200
    duration: 5
  observation_noise:            # additive gaussian on the returned observations
    std: 0.0                    # every column
    terms: {}                   # name -> std, names of Humanoid.obs_layout (joint_pos, joint_vel, root_quat_w, ...)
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
