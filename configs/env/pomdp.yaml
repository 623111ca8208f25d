# The multi-UAV 60 GHz mobile-access world (docs/model.md, section 2).
# Every constant of the model lives here; its schema (types, ranges) is uavmarl/schema/env.py.
# Units: metres, seconds, watts, dB/dBm/dBi, Mbps.
defaults:
  - /schema/env@_here_   # types and allowed values: uavmarl/schema/
  - _self_

name: pomdp
observability: partial          # partial (POMDP) | full (FOMDP)

# --- world (docs/model.md 2.1) ---
n_ues: 25
n_agents: 4                     # agent n_agents-1 is the leader in the Proposed method
n_nonagents: 3
episode_steps: 40               # T
dt_s: 45.0                      # one step
map_size_m: 6000.0              # the map is [0, map_size_m]^2
max_altitude_m: 2500.0
altitude_levels_m: [1500.0, 2000.0, 2500.0]   # agent levels, sorted ascending
leader_altitude_levels_m: []                  # the leader's (agent n_agents-1) own levels, as many; [] = altitude_levels_m
agent_start_xy_m: [3000.0, 3000.0]            # [D-1] map centre
agent_start_level: 0                          # [D-1] index into altitude_levels_m
nonagent_radius_m: 3000.0                     # [D-2] circle around the map centre
nonagent_first_angle_deg: 90.0                # [D-2] then evenly spaced: 90, 210, 330
nonagent_altitude_m: 2500.0
nonagent_failure_prob: 0.03                   # per step, permanent for the episode
ue_placement: exponential                     # [D-3] exponential | uniform
ue_distance_mean_m: 3000.0                    # exponential distance from the centre
ue_altitude_mean_m: 20.0                      # exponential altitude, capped at max_altitude_m
ue_max_speed_kmh: 3.0                         # uniform speed in [0, max]; uniform heading
ue_service_probs: [0.25, 0.25, 0.25, 0.25]    # video, gaming, web, voip

# --- motion (2.2) ---
uav_speed_mps: 20.0             # horizontal move = speed * dt = 900 m; vertical = one level

# --- energy, rotary-wing model of Zeng et al. 2019 (2.3, paper Table II) ---
battery_mah: 5870.0
battery_v: 15.2
blade_profile: zeng2019         # [D-4] zeng2019 (3v^2/U_tip^2) | paper_printed (3v^2/U_tip)
profile_drag_coef: 0.012        # delta
air_density: 1.225              # rho, kg/m^3
rotor_solidity: 0.05            # s
rotor_disc_area_m2: 0.503       # A
blade_angular_velocity: 300.0   # Omega, rad/s
rotor_radius_m: 0.4             # R
induced_power_factor: 0.1       # k
uav_mass_kg: 1.375
gravity_mps2: 9.80665
tip_speed_mps: 120.0            # U_tip (= Omega R)
hover_induced_velocity_mps: 4.03  # v0
fuselage_drag_ratio: 0.6        # d0

# --- coverage (2.4) ---
beamwidth_deg: 80.0             # theta_W; [D-5] radius = max(0, H_uav - H_ue) tan(theta_W / 2)

# --- 60 GHz channel (2.5, 2.6) ---
carrier_ghz: 60.0
pathloss_const_db: 32.5         # IEEE 802.11ad LOS: 32.5 + 20 log10(f_GHz) + 20 log10(d)
tx_gain_dbi: 19.0               # also the antenna pattern's G_max
tx_power_dbm: 24.0
rx_gain_dbi: 3.0
bandwidth_hz: 2.16e9
thermal_noise_dbm_hz: -174.0
noise_figure_db: 15.0
antenna_3db_deg: 10.0           # phi_3 = theta_3
pattern_log: log10              # [D-6] log10 (ITU-R F.1336) | ln (paper)
rate_model: shannon             # [D-8] shannon | mcs
mcs_sensitivity_dbm: [-78.0, -68.0, -66.0, -65.0, -64.0, -63.0, -62.0, -61.0, -59.0, -55.0, -54.0, -53.0]
mcs_rate_mbps: [27.5, 385.0, 770.0, 962.5, 1155.0, 1540.0, 1925.0, 2310.0, 2502.5, 3080.0, 3850.0, 4620.0]

# --- QoS and reward (2.7, 2.8) ---
video_qos_slope: 0.01           # video QoS = 1 / (1 + exp(-slope (A - midpoint)))
video_qos_midpoint_mbps: 1024.0
overlap: union_ratio            # [D-9] union_ratio | paper_printed
overlap_raster_rows: 32         # raster rows (187.5 m strips), exact union per row; |d omega| <= 0.011 vs exact geometry (scripts/bench.py overlap)

# --- observation (2.9) ---
obs_radius_m: 2100.0            # POMDP visibility radius (horizontal)
obs_features: offset            # [D-10] offset (dx, dy, dz) | distance (paper)
obs_time: true                  # [D-11] append t / T
obs_ue_order: nearest           # UE entries nearest first (horizontal distance; unseen UEs last) | index (UE 0..N-1)
