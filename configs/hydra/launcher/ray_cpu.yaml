# One run per Ray task with one CPU (hydra-ray-launcher, `pip install -e ".[ray]"`). With
# ray.init.address null a local Ray instance is started; "auto" joins the cluster this machine
# belongs to, "ray://HEAD:10001" a remote one:
#   python scripts/train.py -m hydra/launcher=ray_cpu hydra.launcher.ray.init.address=auto trainer.num_threads=1 seed=0,1,2
defaults:
  - ray
  - _self_

ray:
  init:
    address: null
  remote:
    num_cpus: 1
