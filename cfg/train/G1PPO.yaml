# PPO for G1: mjlab's G1 runner (config/g1/rl_cfg.py): separate actor and critic MLPs 512-256-128 ELU, horizon 24
# (num_steps_per_env), 5 mini-epochs, 4 minibatches, entropy 0.01, adaptive lr from 1e-3 at kl 0.01; 1000 epochs.
# The reward is already scaled by dt, so reward_shaper 1.0. minibatch_size: auto = num_envs * horizon_length /
# num_minibatches.
params:
  seed: ${...seed}
  algo:
    name: a2c_continuous
  model:
    name: continuous_a2c_logstd
  network:
    name: actor_critic
    separate: true
    space:
      continuous:
        mu_activation: None
        sigma_activation: None
        mu_init:
          name: default
        sigma_init:
          name: const_initializer
          val: 0  # std = 1
        fixed_sigma: true
    mlp:
      units: [512, 256, 128]
      activation: elu
      d2rl: false
      initializer:
        name: default
      regularizer:
        name: None
  config:
    name: G1
    ppo: true
    mixed_precision: false    # IsaacGymEnvs: true (CUDA autocast); off as in the other shipped PPO files
    torch_compile: false
    sync_free_rollout: true   # ours: episode statistics without a host sync per step (false: rl_games' own rollout)
    normalize_input: true
    normalize_value: true
    normalize_advantage: true
    value_bootstrap: true
    reward_shaper:
      scale_value: 1.0
    gamma: 0.99
    tau: 0.95
    e_clip: 0.2
    entropy_coef: 0.01        # mjlab's G1 (config/g1/rl_cfg.py), as the three below
    learning_rate: 1e-3       # adapted by lr_schedule
    lr_schedule: adaptive
    kl_threshold: 0.01
    truncate_grads: true
    grad_norm: 1.0
    horizon_length: 24
    minibatch_size: auto
    num_minibatches: 4
    mini_epochs: 5
    critic_coef: 2
    clip_value: true
    seq_length: 4
    bounds_loss_coef: 0.001   # IsaacGymEnvs: 0 with unclipped actions; here actions are clipped to +-1 (as Anymal)
    max_epochs: 1000
    save_best_after: 100
    score_to_win: 20000
    save_frequency: 50
    print_stats: true
