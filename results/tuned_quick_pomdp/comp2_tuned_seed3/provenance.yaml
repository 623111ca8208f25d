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
- method=comp2
- seed=3
- method.actor_loss=sac
- method.actor_lr=0.001
- method.alpha_init=0.05
- method.critic.advantage=own
- method.critic.num_cells=64
- method.critic.trunk=dueling
- method.eps_init=0.5
- method.gamma=0.8
- method.lr=0.001
- method.reward=team
- method.reward_scale=0.1
- method.target_entropy_weight=0.2
- method.tau=0.01
- trainer.batch_size=256
- trainer.updates_per_batch=32
- method.name=comp2_tuned
- trainer.num_threads=1
- trainer.progress=false
- trainer.checkpoint_buffer=false
- hydra.run.dir=/work/main/outputs/tuned_quick_pomdp/comp2_tuned_seed3
time: '2026-12-18T22:01:16+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
