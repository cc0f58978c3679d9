# rl_games' own SAC for Humanoid (`python train.py task=Humanoid train=HumanoidSAC`): IsaacGymEnvs'
# HumanoidSAC.yaml values, except where docs/rl-libraries.md says why not.
params:
  seed: ${...seed}
  algo:
    name: sac
  model:
    name: soft_actor_critic
  network:
    name: soft_actor_critic
    separate: true
    space:
      continuous:
    mlp:
      units: [512, 256]
      activation: relu
      initializer:
        name: default
    log_std_bounds: [-5, 2]
  config:
    name: Humanoid
    torch_compile: false
    normalize_input: true
    reward_shaper:
      scale_value: 1.0
    max_epochs: 50000
    num_steps_per_episode: 8
    save_best_after: 100
    save_frequency: 1000
    gamma: 0.99
    init_alpha: 1.0
    alpha_lr: 0.005
    actor_lr: 0.0005
    critic_lr: 0.0005
    critic_tau: 0.005
    batch_size: 4096
    learnable_temperature: true
    num_warmup_steps: 10
    replay_buffer_size: 1000000
