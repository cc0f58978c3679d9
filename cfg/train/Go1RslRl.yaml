# rsl_rl's own PPO for Go1 (`python train.py task=Go1 train=Go1RslRl`) with mjlab 1.6.0's Go1 runner values
# (mjlab/tasks/velocity/config/go1/rl_cfg.py: unitree_go1_ppo_runner_cfg), so that our Go1 and mjlab's are trained by
# the same learner with the same settings (docs/tasks.md#go1). mjlab trains 10000 iterations; 1000 here, as Go1PPO.
library: rsl_rl
runner:
  num_steps_per_env: 24
  max_iterations: 1000
  save_interval: 50
  obs_groups:
    actor: [policy]
    critic: [policy]
  actor:
    class_name: MLPModel
    hidden_dims: [512, 256, 128]
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: MLPModel
    hidden_dims: [512, 256, 128]
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: PPO
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.01
    learning_rate: 1.0e-3
    max_grad_norm: 1.0
    use_clipped_value_loss: true
    schedule: adaptive
    desired_kl: 0.01
