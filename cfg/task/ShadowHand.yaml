# ShadowHand (schema: isaacgym_envs/tasks/shadow_hand.py ShadowHandTaskConfig; the model, its load-time edits and
# the measurements behind these values are in that module's docstring).
# observationType sizes: full_state 162, full_no_vel 77, openai 42 (layout: shadow_hand.observation_layout).
name: ShadowHand
env:
  numEnvs: 16384
  numActions: 20
  episodeLength: 600            # control steps at 60 Hz (10 s)
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  observationType: full_state   # full_state (162) | full_no_vel (77) | openai (42)
  asymmetric_observations: false  # true: `states` = full_state for the critic (the train config then needs a
                                  # central_value_config: see cfg/train/ShadowHandPPO.yaml)
  meshCollision: false          # true: keep the forearm's convex-mesh collider (slower to compile and step)
  actionsMovingAverage: 1.0
  distRewardScale: -10.0
  rotRewardScale: 1.0
  rotEps: 0.1
  actionPenaltyScale: -0.0002
  reachGoalBonus: 250.0
  fallPenalty: 0.0
  successTolerance: 0.1         # rad
  fallDistance: 0.24            # m
  maxConsecutiveSuccesses: 0
  successAveragingFactor: 0.1
  printNumSuccesses: false      # true (e.g. with test=True): print consecutive successes as episodes finish
  dofVelocityScale: 0.2
  touchForceScale: 1.0
  resetPositionNoise: 0.01
  resetDofPosRandomInterval: 0.2
  resetDofVelRandomInterval: 0.0
  goalOffset: [0.0, 0.0, -0.04]
  goalMarkerDisplacement: [-0.2, -0.06, 0.12]
sim:
  dt: 0.016666666666666666      # 60 Hz control
  substeps: 8                   # 2.08 ms physics timestep (shipped: 2 ms); see the task docstring for the sweep
  use_graph: true
  capture_step: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: null                 # null: the model's worst case (100 contacts per world)
  njmax: null                   # null: the model's worst case (512 constraint rows per world)
  max_unstable_fraction: 0.01  # stop when more world-steps than this blow up or overflow per epoch
  max_qvel: 1000.0           # rad/s or m/s: a faster dof has blown up (reset as a NaN world is)
randomize: false                # true (or top-level randomize=True): apply `randomization` below; see README "Domain randomization"
randomization:                  # schema: isaacgym_envs/config/randomization.py; only the physics named are batched
  physics:                      # name: {enabled: true, range: [low, high], distribution: uniform|loguniform|gaussian,
                                #        operation: scaling|additive, resample_interval: 0 (on reset) | N steps,
                                #        schedule_steps: 0 | N (widen from nominal to range over N control steps)}
    friction: {enabled: true, range: [0.5, 1.5], distribution: uniform, operation: scaling}    # geom sliding friction
    mass: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}        # body mass (inertia scaled with it)
    com: {enabled: true, range: [-0.002, 0.002], distribution: uniform, operation: additive}   # override: m, +-2 mm for the small hand bodies
    damping: {enabled: true, range: [0.8, 1.2], distribution: loguniform, operation: scaling}  # hinge/slide dof damping
    armature: {enabled: true, range: [0.8, 1.2], distribution: uniform, operation: scaling}
    actuator_gain: {enabled: true, range: [0.9, 1.1], distribution: gaussian, operation: scaling}
    gravity: {enabled: true, range: [-0.3, 0.3], distribution: uniform, operation: additive, resample_interval: 500}  # m/s^2
    restitution: {enabled: false, range: [0.0, 0.0], distribution: uniform, operation: absolute}  # the coefficient itself
  push:                         # a horizontal force on `body` every `interval` control steps for `duration` steps
    enabled: true
    body: object                # override: the cube
    force_range: [0.0, 0.5]     # override: N, on the cube
    interval: 120               # override
    duration: 2                 # override
  observation_noise:            # additive gaussian on the returned observations (not on the critic's states)
    std: 0.002                  # override: every column
    terms: {}                   # per-term std by name: the terms of observation_layout(observationType)
    ranges: []                  # [[start, stop, std], ...] column ranges
  action_noise_std: 0.01
  action_latency: 1             # control steps
  terrain:                      # ground slopes: gravity tilted per world, drawn on reset (docs/randomization.md)
    slope_deg: [0.0, 0.0]       # [low, high] degrees; [0, 0]: flat
terrain:                     # the ground: flat only (this model has no floor for task.terrain to replace; docs/terrain.md)
  type: flat
