# @package _global_
# Proposed, tuned: the best of the 10 trials of its equal-budget study
# (results/tuning/optuna.db, study "proposed": trial 0, 947.3 on the validation
# worlds at trainer=quick, decision seed 200; docs/decisions.md, "Equal tuning"); trial 0 is the shipped defaults, which no other trial beat. Every key the
# study searched is here; the rest is configs/method/proposed.yaml.
#   python scripts/train.py +experiment=tuned_proposed
defaults:
  - override /method: proposed

method:
  name: proposed_tuned
  label: "Proposed-tuned"
  color: "#882255"
  actor_loss: sac
  actor_lr: 0.001
  alpha_init: 0.05
  critic:
    advantage: own
    num_cells: 64
    trunk: dueling
  eps_init: 0.5
  gamma: 0.8
  lr: 0.001
  reward: team
  reward_scale: 0.1
  target_entropy_weight: 0.2
  tau: 0.01
trainer:
  batch_size: 256
  updates_per_batch: 32
