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
  dt: 0.0166
  substeps: 2
  use_graph: true
  capture_step: true
  nconmax: null
  njmax: null
