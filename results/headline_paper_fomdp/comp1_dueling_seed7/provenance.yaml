commit: 157b6682f034048b0055a93bcbcb19953ee10dd4
dirty: false
versions:
  torch: 2.13.0+cpu
  torchrl: 0.14.1
  tensordict: 0.14.3
  numpy: 2.4.6
  hydra-core: 1.3.8
  uavmarl: 0.1.0
python: 3.11.7
platform: Linux-6.18.44-fc-v4990-x86_64-with-glibc2.36
argv:
- scripts/train.py
- trainer=paper
- env=fomdp
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- method=comp1
- method.name=comp1_dueling
- seed=7
- hydra.run.dir=/work/main/outputs/headline_paper_fomdp/comp1_dueling_seed7
time: '2026-12-22T01:53:27+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
