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
- env=pomdp_r1400
- method=proposed_all
- seed=302
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=outputs/map/r1400/proposed_all_seed302
time: '2026-12-22T12:50:02+00:00'
amended: 'method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
