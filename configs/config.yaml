# Hydra root config of uavmarl. Override anything from the command line, e.g.
#   python scripts/train.py method=comp1 env=fomdp seed=3 num_envs=128
defaults:
  - env: pomdp
  - method: proposed
  - trainer: quick
  - logger: tensorboard   # tensorboard | csv | wandb | mlflow (configs/logger/)
  - override hydra/job_logging: stdout   # no train.log: a run's record is its config.yaml, metrics.csv and events
  - _self_

seed: 0
device: cpu          # cpu | cuda | cuda:N
num_envs: 64         # parallel worlds stepped together (= episodes per iteration)
resume: null         # a run directory or checkpoint file to continue

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.override_dirname}
