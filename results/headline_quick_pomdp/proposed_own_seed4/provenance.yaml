commit: f8ca2cc4a3cbec7c00e0f2e2a510c99463a5ea33
dirty: false
versions:
  torch: 2.13.0+cpu
  torchrl: 0.14.1
  tensordict: 0.14.3
  numpy: 2.4.6
  hydra-core: 1.3.8
  uavmarl: 0.1.0
python: 3.11.7
platform: Linux-6.18.44-fc-v2836-x86_64-with-glibc2.36
argv:
- scripts/train.py
- trainer.num_threads=1
- trainer.progress=false
- method=proposed
- method.critic.advantage=own
- method.name=proposed_own
- seed=4
- hydra.run.dir=/work/main/outputs/headline_quick_pomdp/proposed_own_seed4
time: '2026-12-18T11:52:24+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
