# FrankaCabinet (schema: isaacgym_envs/tasks/franka_cabinet.py FrankaCabinetTaskConfig). Control at 60 Hz, 2 physics
# substeps (120 Hz): the handle holds through the whole pull at 8.3 ms, it slips at IsaacGymEnvs' 16.6 ms single step.
# No props in the drawer (IsaacGymEnvs has 16: task.env.numProps=16), so that it trains on a CPU.
name: FrankaCabinet
env:
  numEnvs: 4096
  numActions: 9
  episodeLength: 500
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  startPositionNoise: 0.0     # m: each world's cabinet moves by x, y ~ U(-n/2, n/2), z ~ U(0, n/2), once
  numProps: 0                 # override: IsaacGymEnvs puts 16 loose 8 cm boxes in the drawer, 8x the physics cost here
  actionScale: 7.5
  dofVelocityScale: 0.1
  distRewardScale: 2.0
  rotRewardScale: 0.5
  aroundHandleRewardScale: 0.25
  openRewardScale: 7.5
  fingerDistRewardScale: 5.0
  actionPenaltyScale: 0.01
  resetPositionNoise: 0.25    # rad: joint positions = default + U(-n/2, n/2) at reset
  successOpening: 0.3         # m: drawer/success_rate counts episodes that end this far open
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
    damping: {enabled: true, range: [0.8, 1.2], distribution: loguniform, operation: scaling}  # hinge/slide dof damping (the drawer's)
    armature: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}
    actuator_gain: {enabled: true, range: [0.9, 1.1], distribution: gaussian, operation: scaling}  # the servos' kp
    gravity: {enabled: true, range: [-0.3, 0.3], distribution: uniform, operation: additive, resample_interval: 500}  # m/s^2
    restitution: {enabled: false, range: [0.0, 0.0], distribution: uniform, operation: absolute}  # the coefficient itself
  push:                         # a horizontal force on `body` every `interval` control steps for `duration` steps
    enabled: false              # override: nothing here is meant to be pushed
    body: ''
    force_range: [0.0, 50.0]
    interval: 200
    duration: 5
  observation_noise:            # additive gaussian on the returned observations
    std: 0.0                    # every column
    terms: {}                   # name -> std, names of FrankaCabinet.obs_layout
    ranges: []                  # [[start, stop, std], ...] column ranges
  action_noise_std: 0.01
  action_latency: 1             # control steps
  terrain:                      # ground slopes: gravity tilted per world, drawn on reset (docs/randomization.md)
    slope_deg: [0.0, 0.0]       # [low, high] degrees; [0, 0]: flat
terrain:                     # the ground: flat only (this model has no floor for task.terrain to replace; docs/terrain.md)
  type: flat
