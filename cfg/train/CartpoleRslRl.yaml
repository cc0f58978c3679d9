# rsl_rl's own PPO for Cartpole (`python train.py task=Cartpole train=CartpoleRslRl`). `runner` is the dict rsl_rl's
# OnPolicyRunner takes (rsl-rl-lib 6.x), plus max_iterations; values follow CartpolePPO.yaml where the two APIs
# share a meaning (docs/rl-libraries.md).
library: rsl_rl
runner:
  num_steps_per_env: 16
  max_iterations: 100
  save_interval: 50
  obs_groups:
    actor: [policy]
    critic: [policy]
  actor:
    class_name: MLPModel
    hidden_dims: [32, 32]
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: MLPModel
    hidden_dims: [32, 32]
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: PPO
    num_learning_epochs: 8
    num_mini_batches: 2
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.0
    learning_rate: 3.0e-4
    max_grad_norm: 1.0
    use_clipped_value_loss: true
    schedule: adaptive
    desired_kl: 0.008
