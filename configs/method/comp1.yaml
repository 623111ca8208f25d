# Comp1: independent Q-learning, one DNN per agent on its own observation, no critic.
name: comp1
algorithm: iql
actor:
  actor: dnn
  depth: 5
  num_cells: 64
  activation: relu
  init: xavier
lr: 1.0e-3
max_grad_norm: 10.0
gamma: 0.95
eps_init: 1.0
eps_end: 0.05
eps_anneal_fraction: 0.5
target_update: hard
target_update_episodes: 20
tau: 0.01
