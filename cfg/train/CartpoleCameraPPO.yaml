# PPO for CartpoleCamera from pixels: rl_games' own conv2d encoder (A2CBuilder `cnn`) on the (N, C, H, W) image.
# permute_input: false because our images are already channels-first. With observations [front/rgb, state] use
# network name actor_critic_dict (isaacgym_envs/rl/networks.py): the same cnn per image, concatenated with state.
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
    cnn:
      type: conv2d
      activation: relu
      permute_input: false
      initializer:
        name: default
      regularizer:
        name: None
      convs:            # 64x64 -> 30 -> 14 -> 6 (a 32x32 image: 14 -> 6 -> 2)
        - filters: 32
          kernel_size: 5
          strides: 2
          padding: 0
        - filters: 64
          kernel_size: 3
          strides: 2
          padding: 0
        - filters: 64
          kernel_size: 3
          strides: 2
          padding: 0
    mlp:
      units: [256]
      activation: elu
      initializer:
        name: default
      regularizer:
        name: None
  config:
    name: CartpoleCamera
    ppo: true
    mixed_precision: false
    torch_compile: false
    sync_free_rollout: true
    normalize_input: false   # images: uint8 / 255 in rl_games; a per-pixel running mean/std would add little
    normalize_value: true
    value_bootstrap: true
    reward_shaper:
      scale_value: 0.1
    normalize_advantage: true
    gamma: 0.99
    tau: 0.95
    learning_rate: 3e-4
    lr_schedule: adaptive
    kl_threshold: 0.008
    score_to_win: 20000
    max_epochs: 300
    save_best_after: 10
    save_frequency: 50
    grad_norm: 1.0
    entropy_coef: 0.0
    truncate_grads: true
    e_clip: 0.2
    horizon_length: 32
    minibatch_size: auto
    num_minibatches: 4
    mini_epochs: 5
    critic_coef: 2
    clip_value: true
    seq_length: 4
    bounds_loss_coef: 0.0001
    print_stats: true
