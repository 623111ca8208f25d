# @package _global_
# Optuna search space of Comp1 (independent Q-learning). Run with
#   python scripts/train.py -m method=comp1 +hparams=comp1
# Objective: the greedy return on the held-out worlds (final/return), maximised.
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

hydra:
  sweep:
    dir: outputs/tuning/${method.name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  sweeper:
    direction: maximize
    study_name: ${method.name}
    storage: null                # keep the study: hydra.sweeper.storage=sqlite:///results/tuning/optuna.db (one file, a study per method)
    n_trials: 24
    n_jobs: 1
    sampler:
      seed: 0
      n_startup_trials: 8
    params:
      method.gamma: choice(0.5, 0.7, 0.8, 0.9)
      method.double_dqn: choice(false, true)
      method.reward: choice(team, individual)
      method.reward_scale: tag(log, interval(0.01, 1.0))
      method.lr: tag(log, interval(1e-4, 3e-3))
      method.tau: tag(log, interval(0.002, 0.05))
      method.eps_init: interval(0.1, 1.0)
      method.eps_end: interval(0.0, 0.1)
      method.actor.num_cells: choice(64, 128)
      # gradient work per trial at most 2x the defaults' (32 x 256), 0.9x on average, so that
      # trials of one budget cost about the same wall time in every study
      trainer.updates_per_batch: choice(16, 32, 64)
      trainer.batch_size: choice(128, 256)
