# rl_games' own SAC for Cartpole (`python train.py task=Cartpole train=CartpoleSAC`). IsaacGymEnvs ships no
# CartpoleSAC; these are AntSAC's values scaled for a CPU run of seconds: a smaller network and batch (see
# docs/rl-libraries.md for each difference and why).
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
      units: [64, 64]
      activation: relu
      initializer:
        name: default
    log_std_bounds: [-5, 2]
  config:
    name: Cartpole
    torch_compile: false
    normalize_input: true
    reward_shaper:
      scale_value: 1.0
    max_epochs: 200
    num_steps_per_episode: 8      # env steps per epoch (every env); one SAC update after each step
    save_best_after: 10
    save_frequency: 100
    gamma: 0.99
    init_alpha: 1.0
    alpha_lr: 0.005
    actor_lr: 0.0005
    critic_lr: 0.0005
    critic_tau: 0.005
    batch_size: 512
    learnable_temperature: true
    num_warmup_steps: 5           # epochs of uniform random actions before the first update
    replay_buffer_size: 100000
