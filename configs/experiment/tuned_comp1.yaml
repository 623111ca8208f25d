# @package _global_
# Comp1, tuned: the best of the 10 trials of its equal-budget study
# (results/tuning/optuna.db, study "comp1": trial 9, 806.1 on the validation
# worlds at trainer=quick, decision seed 200; docs/decisions.md, "Equal tuning"). Every key the
# study searched is here; the rest is configs/method/comp1.yaml (but dueling: false, the Q-network the study had).
#   python scripts/train.py +experiment=tuned_comp1
defaults:
  - override /method: comp1

method:
  name: comp1_tuned
  label: "Comp1-tuned"
  color: "#332288"
  actor:
    num_cells: 64
  double_dqn: false
  eps_end: 0.034044514094885944
  eps_init: 0.23283733072956797
  gamma: 0.5
  lr: 0.0008531636968198191
  reward: team
  reward_scale: 0.04400917224319419
  tau: 0.0025507576660305
  dueling: false
trainer:
  batch_size: 256
  updates_per_batch: 32
