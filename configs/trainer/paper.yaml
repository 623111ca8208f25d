# The paper's scale: 50 000 training episodes.
defaults:
  - quick
  - _self_

name: paper
episodes: ${untimed:${.max_minutes},50000}
eval_every: 25
checkpoint_every: 50
