# @package _global_
# Optuna search space of Comp2: the same CTDE actor-critic as Proposed, every agent a CommNet.
#   python scripts/train.py -m method=comp2 +hparams=comp2
defaults:
  - proposed
