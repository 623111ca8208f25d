# Comp1: independent Q-learning, one DNN per agent on its own observation, no critic.
defaults:
  - /schema/method/iql@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: comp1
label: "Comp1"
color: "#0072B2"
algorithm: iql
actor:
  actor: dnn
  share_params: false
  depth: 5
  num_cells: 64
  activation: relu
  init: xavier
reward: team                   # team | individual (see proposed.yaml)
reward_scale: 0.1
lr: 1.0e-3
max_grad_norm: 10.0
gamma: 0.5
n_step: 1                      # n-step TD targets (see proposed.yaml)
eps_init: 0.5
eps_end: 0.02
eps_anneal_fraction: 0.5
target_update: soft
target_update_episodes: 20
tau: 0.01
reset_every: 0                 # gradient updates between resets of every network, SR-SAC's (0: never)
double_dqn: false           # true: the next action by the online network, its value by the target network
dueling: true               # each agent's network gives V and A, Q = V + A - mean A (a dueling Q-network; false: the paper's plain Q-network); docs/decisions.md
