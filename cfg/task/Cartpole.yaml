# Cartpole (schema: isaacgym_envs/tasks/cartpole.py CartpoleTaskConfig).
name: Cartpole
env:
  numEnvs: 256
  numActions: 1
  episodeLength: 500
  controlFrequencyInv: 1
  clipObservations: 5.0
  clipActions: 1.0
  resetDist: 3.0
  maxPoleAngle: 1.5707963267948966   # pi / 2
  failureReward: -2.0
  poleAngleWeight: 1.0
  cartVelocityWeight: 0.01
  poleVelocityWeight: 0.005
  resetPositionNoise: 0.2
  resetVelocityNoise: 0.5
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
terrain:                     # the ground: flat only (this model has no floor for task.terrain to replace; docs/terrain.md)
  type: flat
