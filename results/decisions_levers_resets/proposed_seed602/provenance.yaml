commit: 4adcea5ca4e624bb0a444e4d064e7ad07d91f400
dirty: false
versions:
  torch: 2.13.0+cpu
  torchrl: 0.14.1
  tensordict: 0.14.3
  numpy: 2.4.6
  hydra-core: 1.3.8
  uavmarl: 0.1.0
python: 3.11.7
platform: Linux-7.3.0-fc-v793-x86_64-with-glibc2.36
argv:
- scripts/train.py
- method=proposed
- seed=602
- trainer.max_minutes=5
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- method.name=proposed
- method.label='Proposed'
- method.color='#D55E00'
- hydra.run.dir=/work/runs/levers/resets/proposed_seed602
time: '2026-12-25T16:51:35+00:00'
