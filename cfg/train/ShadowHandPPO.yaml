# PPO for ShadowHand (IsaacGymEnvs ShadowHandPPO). minibatch_size: auto = num_envs * horizon_length / num_minibatches
# (32768 at 16384 envs, as IsaacGymEnvs, and still valid for any other num_envs).
# With task.env.asymmetric_observations=True the critic needs a central value network here as well, e.g. (its
# minibatch_size must divide num_envs * horizon_length: 32768 fits 16384 envs)
#   '+train.params.config.central_value_config={minibatch_size:32768,mini_epochs:5,learning_rate:5e-4,
#    lr_schedule:adaptive,schedule_type:standard,kl_threshold:0.016,clip_value:True,normalize_input:True,
#    truncate_grads:True,network:{name:actor_critic,central_value:True,mlp:{units:[512,512,256,128],
#    activation:elu,d2rl:False,initializer:{name:default},regularizer:{name:None}}}}'
# (without it rl_games ignores `states` and the critic sees the policy's observations).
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
      units: [512, 512, 256, 128]
      activation: elu
      d2rl: false
      initializer:
        name: default
      regularizer:
        name: None
  config:
    name: ShadowHand
    ppo: true
    mixed_precision: false
    torch_compile: false
    sync_free_rollout: true   # ours: episode statistics without a host sync per step (false: rl_games' own rollout)
    normalize_input: true
    normalize_value: true
    value_bootstrap: true
    reward_shaper:
      scale_value: 0.01
    normalize_advantage: true
    gamma: 0.99
    tau: 0.95
    learning_rate: 5e-4
    lr_schedule: adaptive
    schedule_type: standard
    kl_threshold: 0.016
    score_to_win: 100000
    max_epochs: 5000
    save_best_after: 100
    save_frequency: 200
    print_stats: true
    grad_norm: 1.0
    entropy_coef: 0.0
    truncate_grads: true
    e_clip: 0.2
    horizon_length: 8
    minibatch_size: auto
    num_minibatches: 4
    mini_epochs: 5
    critic_coef: 4
    clip_value: true
    seq_length: 4
    bounds_loss_coef: 0.0001
    player:
      deterministic: true
      games_num: 100000
      print_stats: true
