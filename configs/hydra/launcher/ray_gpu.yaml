# One run per Ray task with one GPU and two CPUs (hydra-ray-launcher); add device=cuda:
#   python scripts/train.py -m hydra/launcher=ray_gpu hydra.launcher.ray.init.address=auto device=cuda seed=0,1,2
defaults:
  - ray_cpu
  - _self_

ray:
  remote:
    num_cpus: 2
    num_gpus: 1
