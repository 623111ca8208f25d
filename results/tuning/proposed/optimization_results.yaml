name: optuna
best_params:
  method.actor_loss: sac
  method.actor_lr: 0.001
  method.alpha_init: 0.05
  method.critic.advantage: own
  method.critic.num_cells: 64
  method.critic.trunk: dueling
  method.eps_init: 0.5
  method.gamma: 0.8
  method.lr: 0.001
  method.reward: team
  method.reward_scale: 0.1
  method.target_entropy_weight: 0.2
  method.tau: 0.01
  trainer.batch_size: 256
  trainer.updates_per_batch: 32
best_value: 947.3043212890625
