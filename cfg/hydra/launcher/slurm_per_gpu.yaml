# One SLURM job per sweep job, one GPU each (hydra-submitit-launcher: `pip install -e .[sweep]`).
#   python train.py -m hydra/launcher=slurm_per_gpu hydra.launcher.partition=gpu task=Ant seed=1,2,3,4
# Extends the plugin's `submitit_slurm` config; every sbatch option it knows can be set as hydra.launcher.<key>.
# The sweep dir must be on a file system shared by the login node and the compute nodes (records and the summary
# are read from there). Submitit's own logs go to <sweep dir>/.submitit/<job id>/.
defaults:
  - submitit_slurm
  - _self_

timeout_min: 240  # wall-clock limit of one job, minutes
nodes: 1
tasks_per_node: 1
gpus_per_node: 1
cpus_per_task: 8
mem_gb: 32
partition: null  # your cluster's GPU partition, e.g. hydra.launcher.partition=gpu
account: null
array_parallelism: 64  # jobs of the array that may run at once
