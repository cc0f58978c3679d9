# FrankaCubeStack (schema: isaacgym_envs/tasks/franka_cube_stack.py FrankaCubeStackTaskConfig). Control at 60 Hz,
# 2 physics substeps (120 Hz), as IsaacGymEnvs. controlType=joint_tor needs numActions=8.
name: FrankaCubeStack
env:
  numEnvs: 8192
  numActions: 7               # osc: 7 (pose offset 6, gripper 1); joint_tor: 8 (arm torques 7, gripper 1)
  episodeLength: 300
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  startPositionNoise: 0.25    # m: cube centres ~ table centre + U(-n, n) in x and y
  startRotationNoise: 0.785   # rad: cube yaw ~ U(-n, n)
  frankaDofNoise: 0.25        # rad: arm joints = default + U(-n, n) at reset
  actionScale: 1.0
  distRewardScale: 0.1
  liftRewardScale: 1.5
  alignRewardScale: 2.0
  stackRewardScale: 16.0
  controlType: osc            # osc: end-effector pose offsets through operational-space control; joint_tor: torques
  frankaPositionNoise: 0.0    # the base is fixed: only 0
  frankaRotationNoise: 0.0
sim:
  dt: 0.01667                 # s per sim.step(): IsaacGymEnvs' 1/60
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
    body: cubeA                 # override: the cube to pick
    force_range: [0.0, 0.5]     # override: N, on a 0.125 kg cube
    interval: 200
    duration: 5
  observation_noise:            # additive gaussian on the returned observations
    std: 0.0                    # every column
    terms: {}                   # name -> std, names of FrankaCubeStack.obs_layout
    ranges: []                  # [[start, stop, std], ...] column ranges
  action_noise_std: 0.01
  action_latency: 1             # control steps
  terrain:                      # ground slopes: gravity tilted per world, drawn on reset (docs/randomization.md)
    slope_deg: [0.0, 0.0]       # [low, high] degrees; [0, 0]: flat
terrain:                     # the ground: flat only (this model has no floor for task.terrain to replace; docs/terrain.md)
  type: flat
