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
  reward:                    # keyword arguments of compute_locomotion_reward
    target_velocity: 1.0
    target_height: 0.9
    alive_bonus: 2.0
    velocity_weight: 1.5
    energy_weight: 1.0e-5
    height_weight: 1.0
    angular_penalty_weight: 0.1
    fall_threshold: 0.4
sim:
  dt: 0.016666666666666666   # 1/60 s
  substeps: 2
  use_graph: true
  capture_step: true
  nconmax: null
  njmax: null
