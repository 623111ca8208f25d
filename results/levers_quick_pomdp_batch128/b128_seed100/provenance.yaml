commit: 3c5d1165085188dbfdda203f5ded58543a6fdab6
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
- seed=100
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/main/outputs/ttq/b128_seed100
- trainer.batch_size=128
time: '2026-12-22T03:54:41+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
