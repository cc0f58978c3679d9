# Hyperparameter search with Optuna (hydra-optuna-sweeper: `pip install -e .[sweep]`), maximizing the final mean
# episode reward that each train.py job returns.
#   python train.py -m hydra/sweeper=optuna_ppo task=Cartpole hydra.sweeper.n_trials=20
# An example search space over PPO hyperparameters: adapt the ranges to your task. Command-line sweeps join it
# (seed=1,2,3 becomes a categorical parameter). Extends the plugin's `optuna` config (TPE sampler by default).
defaults:
  - optuna
  - _self_

direction: maximize
study_name: ppo
storage: null  # e.g. sqlite:///runs/optuna.db to keep the study and resume it
n_trials: 20
n_jobs: 1  # trials launched together: with hydra/launcher=ray_per_gpu, the number of GPUs
max_failure_rate: 1.0  # a failed job returns NaN: Optuna marks its trial FAIL and the search goes on
sampler:
  seed: 42
params:
  train.params.config.learning_rate: tag(log, interval(1e-4, 3e-3))
  train.params.config.gamma: choice(0.98, 0.99, 0.995)
  train.params.config.e_clip: interval(0.1, 0.3)
