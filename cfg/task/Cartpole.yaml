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
  maxPoleAngle: 1.5707963
  failureReward: -2.0
  poleAngleWeight: 1.0
  cartVelocityWeight: 0.01
  poleVelocityWeight: 0.005
  resetPositionNoise: 0.2
  resetVelocityNoise: 0.5
sim:
  dt: 0.0166
  substeps: 2
  use_graph: true
  capture_step: true
  whole_step_graph: false
  compile_step: false
  deterministic: false
  nconmax: null
  njmax: null
