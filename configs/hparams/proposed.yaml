# @package _global_
# Optuna search space of the CTDE actor-critic (Proposed; comp2.yaml reuses it). Run with
#   python scripts/train.py -m +hparams=proposed
# Each trial is one training run of the selected trainer (quick by default); its objective is
# the greedy return on the held-out worlds (final/return, trainer.final_eval_*), maximised.
# The study's trials and best values are recorded in docs/decisions.md.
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
      n_startup_trials: 8        # random trials before TPE models the objective
    params:
      method.gamma: choice(0.5, 0.7, 0.8, 0.9)
      method.reward: choice(team, individual)
      method.reward_scale: tag(log, interval(0.01, 1.0))
      method.lr: tag(log, interval(1e-4, 3e-3))
      method.actor_lr: tag(log, interval(1e-4, 3e-3))
      method.tau: tag(log, interval(0.002, 0.05))
      method.alpha_init: tag(log, interval(0.005, 0.5))
      method.target_entropy_weight: interval(0.05, 0.5)
      method.eps_init: interval(0.0, 0.6)   # the space holds every default, so a study can start from them
      method.critic.num_cells: choice(64, 128)
      method.critic.trunk: choice(dueling, shared)
      method.critic.advantage: choice(actor, own)
      method.actor_loss: choice(sac, kl)
      # gradient work per trial at most 2x the defaults' (32 x 256), 0.9x on average, so that
      # trials of one budget cost about the same wall time in every study
      trainer.updates_per_batch: choice(16, 32, 64)
      trainer.batch_size: choice(128, 256)
