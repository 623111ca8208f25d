commit: 2b80ee24b6497cc8d4b4df48599711ff690ce3d9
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
- trainer=paper
- trainer.num_threads=1
- trainer.progress=false
- method=comp1
- method.name=comp1_dueling
- trainer.checkpoint_buffer=false
- seed=2
- hydra.run.dir=/work/main/outputs/comp1_dueling_paper_pomdp/comp1_dueling_seed2
time: '2026-12-20T11:50:26+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
