commit: a23d72dca4bb09a7b10603dec016acfe206f32ad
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
- env=pomdp
- method=ctde_dnn_all_norm
- seed=400
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/runs/dec_cand/pomdp_ctde_dnn_all_norm_seed400
time: '2026-12-25T02:15:52+00:00'
amended: 'method.color hotpink replaced by #117733 in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
