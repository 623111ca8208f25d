# The search space of MAPPO's equal-budget study (uavmarl/integrations/benchmarl_tuning.py): the
# budget Proposed's study had (results/tuning/optuna.db, docs/decisions.md "Equal tuning": 10 trials
# of the quick budget at decision seed 200, the defaults first, then TPE with 8 start-up trials,
# the defaults among them), objective final/return on the validation worlds. The trial after k
# finished ones draws with seed sampler.seed + k, so a restarted study draws what it would have.
# Keys: experiment.* (BenchMARL's ExperimentConfig), algorithm.* (the algorithm's config),
# model.width (the MLP's two hidden layers, policy and critic). Every default lies in the space.
n_trials: 10
sampler: {seed: 0, n_startup_trials: 8}
fixed:                                   # every trial: one greedy evaluation, at the end
  experiment.evaluation_interval: 327680
params:
  experiment.lr: {log: [1.0e-5, 3.0e-3]}
  experiment.gamma: {choice: [0.5, 0.7, 0.8, 0.9, 0.99]}
  experiment.on_policy_collected_frames_per_batch: {choice: [2560, 5120, 10240]}   # 1, 2 or 4 episodes per world
  experiment.on_policy_n_minibatch_iters: {choice: [4, 10, 20, 45]}
  experiment.on_policy_minibatch_size: {choice: [400, 1280, 2560]}
  algorithm.entropy_coef: {choice: [0.0, 0.001, 0.01, 0.05]}
  algorithm.clip_epsilon: {choice: [0.1, 0.2, 0.3]}
  algorithm.lmbda: {choice: [0.9, 0.95]}
  model.width: {choice: [64, 128, 256]}
