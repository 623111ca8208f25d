commit: 728b8c18cd10556a60e7bbe008402e89143ce392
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
- method=comp1
- seed=2
- method.actor.num_cells=64
- method.double_dqn=False
- method.eps_end=0.034044514094885944
- method.eps_init=0.23283733072956797
- method.gamma=0.5
- method.lr=0.0008531636968198191
- method.reward=team
- method.reward_scale=0.04400917224319419
- method.tau=0.0025507576660305
- trainer.batch_size=256
- trainer.updates_per_batch=32
- method.dueling=false
- method.name=comp1_tuned
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/main/outputs/tuned_quick_pomdp/comp1_tuned_seed2
time: '2026-12-18T21:13:30+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
