"""The env config: YAML defaults as docs/model.md states them, merging, and clear errors."""
from __future__ import annotations

import math

import pytest
from omegaconf import OmegaConf

from uavmarl.envs.config import load_env_config
from uavmarl.schema import CONFIG_DIR, default_env_dict


def test_defaults_are_the_spec_values():
    c = load_env_config()
    assert (c.n_ues, c.n_agents, c.n_nonagents, c.episode_steps) == (25, 4, 3, 40)
    assert c.dt_s == 45.0 and c.map_size_m == 6000.0 and c.max_altitude_m == 2500.0
    assert list(c.altitude_levels_m) == [1500.0, 2000.0, 2500.0]
    assert list(c.agent_start_xy_m) == [3000.0, 3000.0] and c.agent_start_level == 0
    assert c.nonagent_radius_m == 3000.0 and c.nonagent_altitude_m == 2500.0 and c.nonagent_failure_prob == 0.03
    assert c.uav_speed_mps * c.dt_s == 900.0
    assert c.ue_max_speed_kmh / 3.6 * c.dt_s == pytest.approx(37.5)
    assert c.battery_mah / 1000 * 3600 * c.battery_v == pytest.approx(321206.4)
    assert (c.profile_drag_coef, c.air_density, c.rotor_solidity, c.rotor_disc_area_m2) == (0.012, 1.225, 0.05, 0.503)
    assert (c.blade_angular_velocity, c.rotor_radius_m, c.induced_power_factor) == (300.0, 0.4, 0.1)
    assert c.uav_mass_kg * c.gravity_mps2 == pytest.approx(1.375 * 9.80665)
    assert (c.tip_speed_mps, c.hover_induced_velocity_mps, c.fuselage_drag_ratio) == (120.0, 4.03, 0.6)
    assert c.beamwidth_deg == 80.0 and c.antenna_3db_deg == 10.0
    assert (c.tx_gain_dbi, c.tx_power_dbm, c.rx_gain_dbi, c.bandwidth_hz) == (19.0, 24.0, 3.0, 2.16e9)
    assert (c.thermal_noise_dbm_hz, c.noise_figure_db, c.carrier_ghz, c.pathloss_const_db) == (-174.0, 15.0, 60.0, 32.5)
    assert c.mcs_sensitivity_dbm[0] == -78.0 and c.mcs_sensitivity_dbm[-1] == -53.0
    assert c.mcs_rate_mbps[0] == 27.5 and c.mcs_rate_mbps[-1] == 4620.0 and len(c.mcs_rate_mbps) == 12
    assert c.video_qos_slope == 0.01 and c.video_qos_midpoint_mbps == 1024.0
    assert c.obs_radius_m == 2100.0
    assert list(c.ue_service_probs) == [0.25] * 4
    # the documented defaults for every [D-n] option
    assert (c.observability, c.ue_placement, c.blade_profile, c.pattern_log, c.rate_model, c.overlap, c.obs_features) == (
        "partial", "exponential", "zeng2019", "log10", "shannon", "union_ratio", "offset")
    assert c.obs_time is True


def test_partial_override_keeps_other_defaults():
    c = load_env_config({"n_ues": 10, "observability": "full"})
    d = load_env_config()
    assert c.n_ues == 10 and c.observability == "full"
    for k, v in vars(d).items():
        if k not in ("n_ues", "observability"):
            assert getattr(c, k) == v, k


def test_default_dict_is_a_fresh_copy():
    a = default_env_dict()
    a["altitude_levels_m"].append(9999.0)
    a["n_ues"] = 1
    assert default_env_dict()["altitude_levels_m"] == [1500.0, 2000.0, 2500.0]
    assert load_env_config().n_ues == 25


def test_dictconfig_and_fomdp_yaml():
    node = OmegaConf.load(CONFIG_DIR / "env" / "fomdp.yaml")  # carries a Hydra 'defaults' list
    c = load_env_config(node)
    assert c.observability == "full" and c.n_ues == 25


def test_hydra_composed_env_node():
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(CONFIG_DIR), version_base=None):
        cfg = compose("config", overrides=["env=fomdp", "env.n_ues=30"])
    c = load_env_config(cfg.env)
    assert c.observability == "full" and c.n_ues == 30 and c.n_agents == 4


def test_accepted_boundary_values():
    c = load_env_config({"nonagent_failure_prob": 0.0, "n_nonagents": 0, "altitude_levels_m": [2500.0],
                         "ue_service_probs": [1.0, 0.0, 0.0, 0.0]})
    assert c.n_nonagents == 0
    assert load_env_config({"nonagent_failure_prob": 1.0}).nonagent_failure_prob == 1.0
    assert load_env_config({"n_ues": 200, "n_agents": 1}).n_ues == 200


def _raises(cfg, field):
    with pytest.raises(ValueError, match=field):
        load_env_config(cfg)


@pytest.mark.parametrize("field", ["rate_model", "overlap", "observability", "obs_features", "ue_placement",
                                   "blade_profile", "pattern_log"])
def test_unknown_option_value(field):
    _raises({field: "nonsense"}, field)


@pytest.mark.parametrize("value", ["FULL", "fomdp", None])
def test_unknown_observability_spellings(value):
    _raises({"observability": value}, "observability")


def test_unknown_keys_are_named():
    _raises({"n_uavs": 3}, "n_uavs")
    _raises({"n_ues": 5, "obs_radius": 100.0}, "obs_radius")


@pytest.mark.parametrize("cfg,field", [
    ({"n_ues": 0}, "n_ues"), ({"n_ues": -5}, "n_ues"), ({"n_agents": 0}, "n_agents"),
    ({"episode_steps": 0}, "episode_steps"), ({"n_nonagents": -1}, "n_nonagents"),
    ({"overlap_raster_rows": 0}, "overlap_raster_rows"),
    ({"map_size_m": -1}, "map_size_m"), ({"map_size_m": 0.0}, "map_size_m"), ({"dt_s": 0.0}, "dt_s"),
    ({"battery_mah": -10.0}, "battery_mah"), ({"obs_radius_m": 0.0}, "obs_radius_m"),
    ({"uav_speed_mps": -20.0}, "uav_speed_mps"), ({"bandwidth_hz": 0.0}, "bandwidth_hz"),
    ({"ue_max_speed_kmh": -1.0}, "ue_max_speed_kmh"),
])
def test_non_positive_counts_and_sizes(cfg, field):
    _raises(cfg, field)


@pytest.mark.parametrize("cfg,field", [
    ({"n_ues": 2.5}, "n_ues"), ({"n_agents": True}, "n_agents"), ({"episode_steps": "40"}, "episode_steps"),
    ({"dt_s": float("nan")}, "dt_s"), ({"map_size_m": math.inf}, "map_size_m"), ({"obs_time": 1}, "obs_time"),
    ({"tx_power_dbm": "24"}, "tx_power_dbm"),
])
def test_wrong_types(cfg, field):
    _raises(cfg, field)


@pytest.mark.parametrize("levels", [[2000.0, 1500.0, 2500.0], [1500.0, 1500.0, 2500.0], [1500.0, 2000.0, 3000.0],
                                    [0.0, 1500.0], [-500.0, 1500.0], []])
def test_bad_altitude_levels(levels):
    _raises({"altitude_levels_m": levels}, "altitude_levels_m")


def test_levels_must_fit_under_a_lowered_ceiling():
    _raises({"max_altitude_m": 2000.0}, "altitude_levels_m")


def test_agent_start_inside_the_world():
    _raises({"agent_start_level": 3}, "agent_start_level")
    _raises({"agent_start_xy_m": [7000.0, 3000.0]}, "agent_start_xy_m")
    _raises({"agent_start_xy_m": [3000.0]}, "agent_start_xy_m")


@pytest.mark.parametrize("p", [1.5, -0.1])
def test_failure_prob_outside_unit_interval(p):
    _raises({"nonagent_failure_prob": p}, "nonagent_failure_prob")


@pytest.mark.parametrize("probs", [[0.5, 0.5, 0.5, 0.5], [0.3, 0.3, 0.3, 0.0], [1.5, -0.5, 0.0, 0.0], [0.5, 0.5], [0.2] * 5])
def test_service_probs(probs):
    _raises({"ue_service_probs": probs}, "ue_service_probs")


def test_other_geometry_checks():
    _raises({"nonagent_altitude_m": 3000.0}, "nonagent_altitude_m")
    _raises({"beamwidth_deg": 180.0}, "beamwidth_deg")
    _raises({"beamwidth_deg": 0.0}, "beamwidth_deg")


def test_mcs_table_checks():
    _raises({"mcs_rate_mbps": [27.5, 385.0]}, "mcs_rate_mbps")
    _raises({"mcs_sensitivity_dbm": [-78.0, -79.0], "mcs_rate_mbps": [27.5, 385.0]}, "mcs_sensitivity_dbm")
