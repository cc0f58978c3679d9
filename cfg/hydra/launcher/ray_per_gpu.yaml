# Parallel jobs on a Ray cluster, one GPU each (hydra-ray-launcher: `pip install -e .[sweep]`).
#   python train.py -m hydra/launcher=ray_per_gpu task=Ant seed=1,2,3,4
# Extends the plugin's `ray` config (its schema checks these keys). ray.init's address: null connects to the
# cluster named by RAY_ADDRESS, else to the one `ray start --head` started on this machine, else starts a local one.
# On a cluster without GPUs each job gets one CPU instead and runs there (sim_device=auto picks cpu).
defaults:
  - ray
  - _self_

ray:
  init:
    address: null
    include_dashboard: false
  remote:
    num_gpus: ${ray_gpus_per_job:1}  # 1 if the cluster has a GPU, else 0; set a number to force it
    num_cpus: 1
    max_calls: 1  # a fresh worker process per job: its GPU memory goes back to the driver when the job ends
