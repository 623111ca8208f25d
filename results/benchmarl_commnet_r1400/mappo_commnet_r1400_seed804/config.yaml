seed: 804
device: cpu
num_envs: 64
env:
  name: pomdp
  observability: partial
  n_ues: 25
  n_agents: 4
  n_nonagents: 3
  episode_steps: 40
  dt_s: 45.0
  map_size_m: 6000.0
  max_altitude_m: 2500.0
  altitude_levels_m:
  - 1500.0
  - 2000.0
  - 2500.0
  leader_altitude_levels_m: []
  agent_start_xy_m:
  - 3000.0
  - 3000.0
  agent_start_level: 0
  nonagent_radius_m: 3000.0
  nonagent_first_angle_deg: 90.0
  nonagent_altitude_m: 2500.0
  nonagent_failure_prob: 0.03
  ue_placement: exponential
  ue_distance_mean_m: 3000.0
  ue_altitude_mean_m: 20.0
  ue_max_speed_kmh: 3.0
  ue_service_probs:
  - 0.25
  - 0.25
  - 0.25
  - 0.25
  uav_speed_mps: 20.0
  battery_mah: 5870.0
  battery_v: 15.2
  blade_profile: zeng2019
  profile_drag_coef: 0.012
  air_density: 1.225
  rotor_solidity: 0.05
  rotor_disc_area_m2: 0.503
  blade_angular_velocity: 300.0
  rotor_radius_m: 0.4
  induced_power_factor: 0.1
  uav_mass_kg: 1.375
  gravity_mps2: 9.80665
  tip_speed_mps: 120.0
  hover_induced_velocity_mps: 4.03
  fuselage_drag_ratio: 0.6
  beamwidth_deg: 80.0
  carrier_ghz: 60.0
  pathloss_const_db: 32.5
  tx_gain_dbi: 19.0
  tx_power_dbm: 24.0
  rx_gain_dbi: 3.0
  bandwidth_hz: 2160000000.0
  thermal_noise_dbm_hz: -174.0
  noise_figure_db: 15.0
  antenna_3db_deg: 10.0
  pattern_log: log10
  rate_model: shannon
  mcs_sensitivity_dbm:
  - -78.0
  - -68.0
  - -66.0
  - -65.0
  - -64.0
  - -63.0
  - -62.0
  - -61.0
  - -59.0
  - -55.0
  - -54.0
  - -53.0
  mcs_rate_mbps:
  - 27.5
  - 385.0
  - 770.0
  - 962.5
  - 1155.0
  - 1540.0
  - 1925.0
  - 2310.0
  - 2502.5
  - 3080.0
  - 3850.0
  - 4620.0
  video_qos_slope: 0.01
  video_qos_midpoint_mbps: 1024.0
  overlap: union_ratio
  overlap_raster_rows: 32
  obs_radius_m: 1400
  obs_features: offset
  obs_time: true
  obs_ue_order: nearest
method:
  name: benchmarl_mappo_commnet
  label: MAPPO + CommNet (BenchMARL)
  color: '#AA4499'
  framework: benchmarl
  benchmarl:
    algorithm: mappo
    algorithm_config:
      share_param_critic: true
      clip_epsilon: 0.2
      entropy_coef: 0.0
      critic_coef: 1.0
      loss_critic_type: l2
      lmbda: 0.9
      scale_mapping: biased_softplus_1.0
      use_tanh_normal: true
      minibatch_advantage: false
    model: commnet
    model_config:
      num_cells: 64
      comm_layers: 4
      activation_class: torch.nn.modules.activation.ReLU
      activation_kwargs: null
    critic_model: mlp
    critic_model_config:
      num_cells:
      - 256
      - 256
      layer_class: torch.nn.modules.linear.Linear
      activation_class: torch.nn.modules.activation.Tanh
      activation_kwargs: null
      norm_class: null
      norm_kwargs: null
      num_feature_dims: 1
trainer:
  name: benchmarl
  episodes: 8192
  frames: 327680
  experiment:
    sampling_device: cpu
    train_device: cpu
    buffer_device: cpu
    share_policy_params: true
    prefer_continuous_actions: true
    collect_with_grad: false
    parallel_collection: false
    gamma: 0.99
    lr: 5.0e-05
    adam_eps: 1.0e-06
    adam_extra_kwargs: {}
    clip_grad_norm: true
    clip_grad_val: 5
    soft_target_update: true
    polyak_tau: 0.005
    hard_target_update_frequency: 5
    exploration_eps_init: 0.8
    exploration_eps_end: 0.01
    exploration_anneal_frames: null
    max_n_iters: null
    max_n_frames: 327680
    on_policy_collected_frames_per_batch: 5120
    on_policy_n_envs_per_worker: 64
    on_policy_n_minibatch_iters: 45
    on_policy_minibatch_size: 400
    off_policy_collected_frames_per_batch: 5120
    off_policy_n_envs_per_worker: 64
    off_policy_n_optimizer_steps: 1000
    off_policy_train_batch_size: 128
    off_policy_memory_size: 1000000
    off_policy_init_random_frames: 0
    off_policy_use_prioritized_replay_buffer: false
    off_policy_prb_alpha: 0.6
    off_policy_prb_beta: 0.4
    evaluation: true
    render: false
    evaluation_interval: 40960
    evaluation_episodes: 64
    evaluation_deterministic_actions: true
    evaluation_static: false
    loggers:
    - csv
    project_name: benchmarl
    wandb_extra_kwargs: {}
    create_json: true
    save_folder: /work/runs/mappo_r1400/mappo_commnet_r1400_seed804/benchmarl
    restore_file: null
    restore_map_location: null
    checkpoint_interval: 0
    checkpoint_at_end: false
    keep_checkpoints_num: 3
    exclude_buffer_from_checkpoint: false
task:
  name: uavbs/pomdp
  env: pomdp
  env_overrides:
    obs_radius_m: 1400
  keep_info:
  - support_rate
  - overlap
  - qos
  - serving_uav
  - energy
  - uav_active
versions:
  benchmarl: 1.5.2
  torchrl: 0.11.1
  tensordict: 0.11.0
  torch: 2.13.0+cpu
