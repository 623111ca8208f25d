commit: 0ff61fe2cbbe204cefd74459092022d19d492f33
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
- /work/dqn_tree/scripts/train.py
- trainer.num_threads=1
- trainer.progress=false
- method=comp1
- method.double_dqn=true
- method.name=comp1_double
- seed=101
- hydra.run.dir=/work/main/outputs/decisions_comp1_dqn/comp1_double_s101
time: '2026-12-18T16:56:10+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
