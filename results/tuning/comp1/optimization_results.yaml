name: optuna
best_params:
  method.actor.num_cells: 64
  method.double_dqn: false
  method.eps_end: 0.034044514094885944
  method.eps_init: 0.23283733072956797
  method.gamma: 0.5
  method.lr: 0.0008531636968198191
  method.reward: team
  method.reward_scale: 0.04400917224319419
  method.tau: 0.0025507576660305
  trainer.batch_size: 256
  trainer.updates_per_batch: 32
best_value: 806.052734375
