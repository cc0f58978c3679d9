# PPO for FrankaCubeStack (IsaacGymEnvs FrankaCubeStackPPO). minibatch_size: auto = num_envs * horizon_length /
# num_minibatches (16384 at 8192 envs, as IsaacGymEnvs, and still valid for any other num_envs).
params:
  seed: ${...seed}
  algo:
    name: a2c_continuous
  model:
    name: continuous_a2c_logstd
  network:
    name: actor_critic
    separate: false
    space:
      continuous:
        mu_activation: None
        sigma_activation: None
        mu_init:
          name: default
        sigma_init:
          name: const_initializer
          val: 0
        fixed_sigma: true
    mlp:
      units: [256, 128, 64]
      activation: elu
      d2rl: false
      initializer:
        name: default
      regularizer:
        name: None
  config:
    name: FrankaCubeStack
    ppo: true
    mixed_precision: false
    torch_compile: false
    sync_free_rollout: true   # ours: episode statistics without a host sync per step (false: rl_games' own rollout)
    normalize_input: true
    normalize_value: true
    value_bootstrap: true
    reward_shaper:
      scale_value: 1.0
    normalize_advantage: true
    gamma: 0.99
    tau: 0.95
    learning_rate: 5e-4
    lr_schedule: adaptive
    schedule_type: standard
    kl_threshold: 0.008
    score_to_win: 10000
    max_epochs: 10000
    save_best_after: 200
    save_frequency: 100
    grad_norm: 1.0
    entropy_coef: 0.0
    truncate_grads: true
    e_clip: 0.2
    horizon_length: 32
    minibatch_size: auto
    num_minibatches: 16
    mini_epochs: 5
    critic_coef: 4
    clip_value: true
    seq_length: 4
    bounds_loss_coef: 0.0001
    print_stats: true
