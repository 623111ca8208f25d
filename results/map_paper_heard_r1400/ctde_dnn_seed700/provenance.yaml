commit: ab14f5e78df1d1dbce5c86a9c1dd58ccbb135326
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
- env=pomdp_r1400
- method=ctde_dnn
- seed=700
- trainer=paper
- trainer.num_threads=1
- trainer.progress=false
- hydra.run.dir=/work/runs/paper_r1400/ctde_dnn_seed700
time: '2026-12-25T10:20:42+00:00'
