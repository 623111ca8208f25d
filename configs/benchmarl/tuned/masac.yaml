study: benchmarl_masac
trial: 7
value: 688.5716049194336
finished: 10
params:
  algorithm.alpha_init: 0.4362308685360856
  algorithm.discrete_target_entropy_weight: 0.23594042066728138
  experiment.gamma: 0.7
  experiment.lr: 0.0016282566426989113
  experiment.off_policy_collected_frames_per_batch: 2560
  experiment.off_policy_n_optimizer_steps: 256
  experiment.off_policy_train_batch_size: 512
  model.width: 64
