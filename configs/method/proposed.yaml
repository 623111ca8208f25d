# Proposed: CommNet leader (agent M-1) + DNN followers, centralised critic,
# CTDE off-policy actor-critic (discrete SAC) with replay, target critic and epsilon-greedy.
# Values where the paper is silent come from the tuning study in docs/decisions.md.
defaults:
  - /schema/method/ctde_sac@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: proposed
label: "Proposed"
color: "#D55E00"
algorithm: ctde_sac            # ctde_sac | iql | random | spread | planner
actor:
  actor: leader_commnet        # dnn | commnet | leader_commnet
  share_params: false          # true: one set of weights for the agents of one kind (paper Section IV; the followers here)
  depth: 5                     # hidden layers (CommNet: encoder + depth-1 communication layers); +1 output layer
  num_cells: 64
  activation: relu
  init: xavier                 # xavier | default
critic:                        # uavmarl/models/critics.py; docs/model.md, "Critics"
  trunk: dueling               # dueling (centralised V(o_1..o_M) + advantage A_m(x_m, .)) | shared (one trunk over all observations, a head per agent) | per_agent | joint_action (also reads a_{-m}) | attention (MAAC-style)
  advantage: own               # dueling: A_m reads o_m (own) | o_1..o_M through one trunk (all) | o_1..o_M, one MLP per agent (all_per_agent) | what m's actor reads (actor) | o_m and what m's actor heard (heard)
  depth: 5
  num_cells: 64
  activation: relu
  init: xavier
  layer_norm: false            # a LayerNorm after every hidden linear layer
  residual: false              # hidden layers after the first as residual layers h + act(W LN(h))
  batch_renorm: false          # a batch renormalisation after every hidden linear layer (CrossQ's)
  heads: 4                     # attention only
reward: team                   # team (every agent learns the sum over agents) | individual (its own r_m)
reward_scale: 0.1              # rewards are multiplied by this before they reach the losses
lr: 1.0e-3                     # Adam, critic
actor_lr: 1.0e-3               # Adam, actor
alpha_lr: 1.0e-3               # Adam, SAC temperature
max_grad_norm: 10.0            # per network (actor, critic, temperature)
gamma: 0.8
n_step: 1                      # n-step TD targets: r_t + γ r_t+1 + ... + γ^n V(s_t+n), cut at the episode's end
eps_init: 0.5                  # epsilon-greedy on top of the sampled action
eps_end: 0.0
eps_anneal_fraction: 0.5       # of the run's frames
target_update: soft            # hard (paper: copy every target_update_episodes) | soft (Polyak, tau per update)
target_update_episodes: 20
tau: 0.01                      # soft updates only
reset_every: 0                 # gradient updates between resets of every network, SR-SAC's (0: never)
target_entropy_weight: 0.2     # target entropy = weight * ln(7)
alpha_init: 0.05
fixed_alpha: false             # true: alpha stays at alpha_init (no temperature learning)
num_qvalue_nets: 2             # twin critics, min over them in the target
actor_loss: sac                # sac (TorchRL: E_pi[alpha log pi - Q]) | kl (cross-entropy to softmax(Q / alpha)); methods/losses.py
value_target: actor            # actor (TorchRL: E_pi[Qt - alpha log pi]) | boltzmann (alpha logsumexp(Qt / alpha)); methods/losses.py
critic_loss: l2                # Algorithm 1 line 13: squared TD error (l2 | smooth_l1)
crossq: false                  # true: CrossQ, no target critic, s and s' in one forward (needs critic.batch_renorm)
