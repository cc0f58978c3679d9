# Top-level run options (schema: isaacgym_envs/config.py TopLevelConfig). Task and train groups below.
defaults:
  - task: Cartpole
  - train: ${task}PPO
  - _self_

task_name: ${task.name}
experiment: ${task.name}      # run name: outputs go to runs/<experiment>_<date>_<time>/
num_envs: null                # overrides task.env.numEnvs
seed: 42
torch_deterministic: false
max_iterations: null          # overrides train.params.config.max_epochs
sim_device: auto              # auto: cuda:0 if CUDA is available, else cpu (Warp's CPU device)
rl_device: auto
headless: false
test: false                   # true: play `checkpoint` back for `test_steps` control steps, then exit
checkpoint: ''                # with test: the policy; without test: resume training from it
test_steps: 1000
multi_gpu: false
randomize: null               # true/false: overrides task.randomize (domain randomization, README "Domain randomization")
verbose: false                # true: also print rl_games' own output (per-epoch fps lines, checkpoint saves, ...)

wandb_activate: false
wandb_project: isaacgym_envs
wandb_entity: ''
wandb_group: ''
wandb_name: ${experiment}

capture_video: false
capture_video_freq: 1464
capture_video_len: 100

hydra:
  run:
    dir: runs/${experiment}_${now:%Y-%m-%d_%H-%M-%S-%f}
  sweep:
    dir: runs/${experiment}_multirun_${now:%Y-%m-%d_%H-%M-%S-%f}
    subdir: ${hydra:job.num}_${hydra:job.override_dirname}
  callbacks:
    run_dir_check:  # a run or sweep dir that cannot be written is one line (exit 2), before Hydra creates it
      _target_: isaacgym_envs.run_dirs.RunDirCheck
    sweep_summary:  # multirun: summary.md/.csv and rewards.png in the sweep dir; exit 1 if a job failed
      _target_: isaacgym_envs.sweep.SweepSummary
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [task, train]
