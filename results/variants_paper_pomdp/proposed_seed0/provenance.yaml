commit: 6bc9e7a13a5d345ee1a547686ed6baa0dfc81cea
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
- trainer=paper
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- method=proposed
- seed=0
- hydra.run.dir=/work/main/outputs/variants_paper_pomdp/proposed_seed0
time: '2026-12-18T13:14:44+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
