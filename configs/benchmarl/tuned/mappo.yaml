study: benchmarl_mappo
trial: 0
value: 729.7245458984376
finished: 10
params:
  algorithm.clip_epsilon: 0.2
  algorithm.entropy_coef: 0.0
  algorithm.lmbda: 0.9
  experiment.gamma: 0.99
  experiment.lr: 5.0e-05
  experiment.on_policy_collected_frames_per_batch: 5120
  experiment.on_policy_minibatch_size: 400
  experiment.on_policy_n_minibatch_iters: 45
  model.width: 256
