# The search space of MASAC's equal-budget study (see mappo.yaml).
n_trials: 10
sampler: {seed: 0, n_startup_trials: 8}
fixed:
  experiment.evaluation_interval: 327680
params:
  experiment.lr: {log: [1.0e-5, 3.0e-3]}
  experiment.gamma: {choice: [0.5, 0.7, 0.8, 0.9, 0.99]}
  experiment.off_policy_collected_frames_per_batch: {choice: [2560, 5120, 10240]}
  experiment.off_policy_n_optimizer_steps: {choice: [16, 64, 256, 1000]}
  experiment.off_policy_train_batch_size: {choice: [128, 256, 512]}
  algorithm.alpha_init: {log: [0.01, 1.0]}
  algorithm.discrete_target_entropy_weight: {interval: [0.05, 0.5]}
  model.width: {choice: [64, 128, 256]}
