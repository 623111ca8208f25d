# Proposed: CommNet leader (agent M-1) + DNN followers, centralised critic,
# CTDE off-policy actor-critic (discrete SAC) with replay, target critic and epsilon-greedy.
name: proposed
algorithm: ctde_sac            # ctde_sac | iql | random
actor:
  actor: leader_commnet        # dnn | commnet | leader_commnet
  depth: 5                     # hidden layers (CommNet: encoder + depth-1 communication layers); +1 output layer
  num_cells: 64
  activation: relu
  init: xavier                 # xavier | default
critic:
  depth: 5
  num_cells: 64
  activation: relu
  init: xavier
lr: 1.0e-3                     # Adam, actor and critic
alpha_lr: 3.0e-4               # Adam, SAC temperature
max_grad_norm: 10.0
gamma: 0.95
eps_init: 0.5                  # epsilon-greedy on top of the sampled action
eps_end: 0.0
eps_anneal_fraction: 0.5       # of the run's frames
target_update: hard            # hard (paper: copy every target_update_episodes) | soft
target_update_episodes: 20
tau: 0.01                      # soft updates only
target_entropy_weight: 0.3     # target entropy = weight * ln(7)
alpha_init: 1.0
num_qvalue_nets: 2             # twin critics, min over them in the target
critic_loss: l2                # Algorithm 1 line 13: squared TD error (l2 | smooth_l1)
