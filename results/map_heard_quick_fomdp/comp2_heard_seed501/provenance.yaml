commit: e916ef16e89b182e9535f722646c6f8f065a92b1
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
- env=fomdp
- method=comp2_heard
- seed=501
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/runs/map/fomdp/comp2_heard_seed501
time: '2026-12-25T09:09:05+00:00'
amended: 'method.color limegreen replaced by #117733 in config.yaml at ed0600f: display only (the label the views showed the run with; a colour-blind-safe colour)'
