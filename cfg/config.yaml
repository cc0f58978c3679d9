# Top-level run options (schema: isaacgym_envs/config/top_level.py TopLevelConfig). Task and train groups below.
defaults:
  - task: Cartpole
  - train: ${task}PPO
  - pbt: no_pbt  # population-based training off; pbt=pbt_default turns it on (docs/pbt.md)
  - viewer: gl  # headless=False opens MuJoCo's window; viewer=web streams worlds to a browser (docs/viewer.md)
  - override hydra/job_logging: console  # no empty <run dir>/train.log (cfg/hydra/job_logging/console.yaml)
  - _self_

experiment: ${task.name}      # run name: outputs go to runs/<experiment>_<date>_<time>/
num_envs: null                # overrides task.env.numEnvs
seed: 42                      # -1: a random seed, printed and recorded in the run's config.yaml
torch_deterministic: false
max_iterations: null          # overrides train.params.config.max_epochs
sim_device: auto              # auto: cuda:0 if CUDA is available, else cpu (Warp's CPU device)
rl_device: auto
physics: null                 # auto (null): MuJoCo Warp on CUDA, MuJoCo C on the CPU; warp; mujoco (CPU only)
physics_threads: null         # MuJoCo C's threads; null: every core
mujoco_engine: null           # how MuJoCo C steps: batch (mujoco.batch, the default) or rollout; null: task.sim's
headless: false
test: false                   # true: play `checkpoint` back for `test_steps` control steps, then exit
checkpoint: ''                # with test: the policy; without test: resume training from it
test_steps: 1000
multi_gpu: false
randomize: null               # true/false: overrides task.randomize (domain randomization, README "Domain randomization")
sigma: null                   # training: the fixed action std the policy starts from (rl_games; fixed_sigma networks)
verbose: false                # true: also print rl_games' own output (per-epoch fps lines, checkpoint saves, ...)

wandb_activate: false
wandb_project: isaacgym_envs
wandb_entity: ''
wandb_group: ''
wandb_name: ${experiment}
wandb_tags: []                # tags of the wandb run
wandb_logcode_dir: ''         # non-empty: upload the code under this folder to the wandb run

capture_video: false
capture_video_freq: 1464
capture_video_len: 100
capture_video_renderer: auto  # auto: OpenGL if it works here, else MuJoCo Warp's batched renderer; gl; batched
capture_video_grid: 1         # K > 1: each frame tiles worlds 0..K-1
capture_video_camera: ''      # an MJCF camera; empty: the free camera (gl) / the model's first camera (batched)

# IsaacGymEnvs keys for Isaac Gym itself: accepted so its command lines run; a given one prints that it is ignored.
pipeline: null                # ignored: the whole step runs on sim_device
physics_engine: null          # ignored: the simulator is MuJoCo (no physx / flex); see physics
force_render: null            # ignored: rendering follows headless and capture_video
graphics_device_id: null      # ignored: the viewer and video capture render with MuJoCo on the host
num_threads: null             # ignored: PhysX's CPU threads (MuJoCo C's: physics_threads)
solver_type: null             # ignored: PhysX's solver; MuJoCo's is set in the task's MJCF
num_subscenes: null           # ignored: PhysX scenes; all worlds are one MuJoCo Warp batch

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
