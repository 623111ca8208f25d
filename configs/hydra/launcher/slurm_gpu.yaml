# One run per SLURM job with one GPU and two CPU cores (hydra-submitit-launcher, `pip install -e ".[slurm]"`);
# add device=cuda so that the run uses it:
#   python scripts/train.py -m hydra/launcher=slurm_gpu device=cuda num_envs=1024 method=proposed,comp2 seed=0,1,2
defaults:
  - slurm_cpu
  - _self_

cpus_per_task: 2
gpus_per_node: 1
mem_gb: 16
