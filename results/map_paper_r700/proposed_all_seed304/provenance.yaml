commit: 7bf0f1edd990e316db2d3c5fabf9999705db76b3
dirty: false
versions:
  torch: 2.13.0+cpu
  torchrl: 0.14.1
  tensordict: 0.14.3
  numpy: 2.4.6
  hydra-core: 1.3.8
  uavmarl: 0.1.0
python: 3.11.7
platform: Linux-6.18.44-fc-v5701-x86_64-with-glibc2.36
argv:
- scripts/train.py
- env=pomdp_r700
- method=proposed_all
- seed=304
- trainer=paper
- trainer.num_threads=1
- trainer.progress=false
- hydra.run.dir=outputs/map/paper_r700/proposed_all_seed304
time: '2026-12-23T20:09:19+00:00'
amended: 'method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
