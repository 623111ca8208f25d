# One run per SLURM job with one CPU core (hydra-submitit-launcher, `pip install -e ".[slurm]"`):
#   python scripts/train.py -m hydra/launcher=slurm_cpu trainer.num_threads=1 method=proposed,comp1 seed=0,1,2
# Set partition/account for your cluster here or on the command line (hydra.launcher.partition=cpu).
defaults:
  - submitit_slurm
  - _self_

cpus_per_task: 1
gpus_per_node: null
tasks_per_node: 1
nodes: 1
mem_gb: 4
timeout_min: 120
partition: null
account: null
array_parallelism: 256
