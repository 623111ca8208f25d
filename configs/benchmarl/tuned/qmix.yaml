study: benchmarl_qmix
trial: 7
value: 832.6609231567382
finished: 10
params:
  algorithm.mixing_embed_dim: 32
  experiment.exploration_eps_end: 0.05
  experiment.exploration_eps_init: 0.8
  experiment.gamma: 0.9
  experiment.lr: 1.5453429867405868e-05
  experiment.off_policy_collected_frames_per_batch: 2560
  experiment.off_policy_n_optimizer_steps: 256
  experiment.off_policy_train_batch_size: 512
  model.width: 128
