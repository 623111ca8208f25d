commit: e61d170e3596cd1b49d6fd736d999d1609bb5256
dirty: true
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
- scripts/train.py
- seed=101
- trainer.num_threads=1
- trainer.progress=false
- method.critic.advantage=own
- method.name=proposed_adv_own
- hydra.run.dir=outputs/decide/proposed_adv_own_s101
time: '2026-12-18T10:24:37+00:00'
amended: 'method.label added; method.color added in config.yaml at 5244322: display only (the label the views showed the run with; a colour-blind-safe colour)'
