commit: 7c5058f589a18a97141ac529fdf1db6562a6b19d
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
- seed=102
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/main/outputs/ttq/base_seed102
time: '2026-12-22T03:26:02+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
