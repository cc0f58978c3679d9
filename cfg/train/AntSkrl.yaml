# skrl 2's own PPO for Ant (`python train.py task=Ant train=AntSkrl`). `runner` is the dict skrl's
# skrl.utils.runner.torch.Runner takes; values follow AntPPO.yaml where the two APIs share a meaning
# (docs/rl-libraries.md). max_iterations=N trains N PPO updates of `rollouts` steps (trainer.timesteps is set so).
library: skrl
runner:
  models:
    separate: false
    policy:
      class: GaussianMixin
      clip_actions: false
      clip_log_std: true
      min_log_std: -20.0
      max_log_std: 2.0
      initial_log_std: 0.0
      network:
        - name: net
          input: OBSERVATIONS
          layers: [256, 128, 64]
          activations: elu
      output: ACTIONS
    value:
      class: DeterministicMixin
      clip_actions: false
      network:
        - name: net
          input: OBSERVATIONS
          layers: [256, 128, 64]
          activations: elu
      output: ONE
  memory:
    class: RandomMemory
    memory_size: -1              # -1: the agent's rollouts
  agent:
    class: PPO
    rollouts: 16
    learning_epochs: 4
    mini_batches: 2
    discount_factor: 0.99
    gae_lambda: 0.95
    learning_rate: 3.0e-4
    learning_rate_scheduler: KLAdaptiveLR
    learning_rate_scheduler_kwargs:
      kl_threshold: 0.008
    observation_preprocessor: RunningStandardScaler
    observation_preprocessor_kwargs: null
    value_preprocessor: RunningStandardScaler
    value_preprocessor_kwargs: null
    grad_norm_clip: 1.0
    ratio_clip: 0.2
    value_clip: 0.2
    entropy_loss_scale: 0.0
    value_loss_scale: 2.0
    kl_threshold: 0.0
    rewards_shaper_scale: 0.01
    time_limit_bootstrap: true
    experiment:
      write_interval: auto
      checkpoint_interval: auto
  trainer:
    class: SequentialTrainer
    timesteps: 8000              # 500 updates of 16 rollouts
    disable_progressbar: true
