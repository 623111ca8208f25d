commit: 48e522b0aa2ecff4f37a49b3db3025899438dd4e
dirty: false
versions:
  torch: 2.13.0+cpu
  torchrl: 0.14.1
  tensordict: 0.14.3
  numpy: 2.4.6
  hydra-core: 1.3.8
  uavmarl: 0.1.0
python: 3.11.7
platform: Linux-6.18.44-fc-v3296-x86_64-with-glibc2.36
argv:
- scripts/train.py
- -m
- method=comp1
- +hparams=comp1
- seed=200
- hydra.sweeper.n_trials=10
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.sweeper.storage=sqlite:////work/main/outputs/tuning/comp1.db
- hydra.sweep.dir=/work/main/outputs/tuning/comp1
time: '2026-12-18T20:59:32+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
