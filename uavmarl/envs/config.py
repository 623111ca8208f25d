"""The environment's configuration: defaults from ``configs/env/pomdp.yaml``, merged and checked.

``load_env_config(cfg)`` accepts the ``env`` node of the composed Hydra config, a plain
dict with any subset of its keys, or ``None``; unknown keys and bad values raise a
``ValueError`` that names the field and what is allowed, before anything is built.
"""
from __future__ import annotations

import copy
import functools
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Mapping

from omegaconf import DictConfig, OmegaConf

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"

CHOICES = {
    "observability": ("partial", "full"),
    "ue_placement": ("exponential", "uniform"),
    "blade_profile": ("zeng2019", "paper_printed"),
    "pattern_log": ("log10", "ln"),
    "interferer_boresight": ("nadir",),
    "rate_model": ("shannon", "mcs"),
    "overlap": ("union_ratio", "paper_printed"),
    "obs_features": ("offset", "distance"),
    "obs_ue_order": ("nearest", "index"),
}
POSITIVE_INTS = ("n_ues", "n_agents", "episode_steps", "overlap_raster_rows")
NONNEGATIVE_INTS = ("n_nonagents", "agent_start_level")
POSITIVE_FLOATS = (
    "dt_s", "map_size_m", "max_altitude_m", "ue_distance_mean_m", "uav_speed_mps", "battery_mah",
    "battery_v", "air_density", "rotor_solidity", "rotor_disc_area_m2", "blade_angular_velocity",
    "rotor_radius_m", "uav_mass_kg", "gravity_mps2", "tip_speed_mps", "hover_induced_velocity_mps",
    "carrier_ghz", "bandwidth_hz", "antenna_3db_deg", "video_qos_slope", "obs_radius_m",
)
# every number of the config: beyond these float32 positions, powers and their squares overflow or vanish
MIN_MAGNITUDE, MAX_MAGNITUDE = 1e-15, 1e15
MAGNITUDE_WHY = "(beyond that the world's float32 state overflows or vanishes)"
MAX_LINEAR = 1e30  # a power in W or mW that float32 (max 3.4e38) still carries with headroom
LINK_DB_LIMIT = 300.0  # dB: 10^(300/10) = 1e30
POWER_FIELDS = (
    "profile_drag_coef", "air_density", "rotor_solidity", "rotor_disc_area_m2", "blade_angular_velocity",
    "rotor_radius_m", "induced_power_factor", "uav_mass_kg", "gravity_mps2", "tip_speed_mps",
    "hover_induced_velocity_mps", "fuselage_drag_ratio", "uav_speed_mps",
)
NONNEGATIVE_FLOATS = (
    "nonagent_radius_m", "ue_altitude_mean_m", "ue_max_speed_kmh", "profile_drag_coef",
    "induced_power_factor", "fuselage_drag_ratio",
)


@functools.lru_cache(maxsize=1)
def _defaults() -> dict[str, Any]:
    path = CONFIG_DIR / "env" / "pomdp.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"default env config not found at {path}; install uavmarl from its repository (pip install -e .)")
    return OmegaConf.to_container(OmegaConf.load(path), resolve=True)


def default_env_dict() -> dict[str, Any]:
    """The defaults of ``configs/env/pomdp.yaml`` as a new plain dict."""
    return copy.deepcopy(_defaults())


def _fail(field: str, msg: str) -> None:
    raise ValueError(f"env.{field}: {msg}")


def load_env_config(cfg: Mapping[str, Any] | DictConfig | None = None) -> SimpleNamespace:
    """Merge ``cfg`` over the defaults, validate every field and return it as a namespace."""
    merged = default_env_dict()
    if cfg is not None:
        user = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
        user.pop("defaults", None)
        unknown = sorted(set(user) - set(merged))
        if unknown:
            raise ValueError(f"env: unknown key(s) {unknown}; known keys are {sorted(merged)}")
        merged.update(user)
    _validate(merged)
    return SimpleNamespace(**merged)


def _validate(c: dict[str, Any]) -> None:
    for field, default in _defaults().items():  # every field keeps its default's type
        v = c[field]
        if isinstance(default, bool) and not isinstance(v, bool):
            _fail(field, f"must be true or false, got {v!r}")
        if isinstance(default, (int, float)) and not isinstance(default, bool):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v):
                _fail(field, f"must be a finite number, got {v!r}")
            if not _magnitude_ok(v):
                _fail(field, f"must be 0 or of magnitude in [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], got {v!r} {MAGNITUDE_WHY}")
        if isinstance(default, list):
            if not isinstance(v, (list, tuple)) or any(isinstance(x, bool) or not isinstance(x, (int, float)) or not _finite(x) for x in v):
                _fail(field, f"must be a list of finite numbers, got {v!r}")
            if not all(_magnitude_ok(x) for x in v):
                _fail(field, f"entries must be 0 or of magnitude in [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], got {v!r} {MAGNITUDE_WHY}")
    for field, allowed in CHOICES.items():
        if c[field] not in allowed:
            _fail(field, f"must be one of {list(allowed)}, got {c[field]!r}")
    for field in POSITIVE_INTS + NONNEGATIVE_INTS:
        v = c[field]
        if isinstance(v, bool) or not isinstance(v, int):
            _fail(field, f"must be an integer, got {v!r}")
        if field in POSITIVE_INTS and v <= 0:
            _fail(field, f"must be > 0, got {v}")
        if v < 0:
            _fail(field, f"must be >= 0, got {v}")
    for field in POSITIVE_FLOATS + NONNEGATIVE_FLOATS:
        v = c[field]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            _fail(field, f"must be a finite number, got {v!r}")
        if field in POSITIVE_FLOATS and v <= 0:
            _fail(field, f"must be > 0, got {v}")
        if v < 0:
            _fail(field, f"must be >= 0, got {v}")
    p = c["nonagent_failure_prob"]
    if not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
        _fail("nonagent_failure_prob", f"must be a probability in [0, 1], got {p!r}")
    probs = c["ue_service_probs"]
    if len(probs) != 4 or any(not 0.0 <= q <= 1.0 for q in probs) or abs(sum(probs) - 1.0) > 1e-6:
        _fail("ue_service_probs", f"must be 4 probabilities in [0, 1] (video, gaming, web, voip) summing to 1, got {probs}")
    levels = c["altitude_levels_m"]
    if len(levels) == 0:
        _fail("altitude_levels_m", "must list at least one altitude")
    if any(b <= a for a, b in zip(levels, levels[1:])):
        _fail("altitude_levels_m", f"must be strictly increasing, got {levels}")
    if levels[0] <= 0 or levels[-1] > c["max_altitude_m"]:
        _fail("altitude_levels_m", f"must lie in (0, max_altitude_m={c['max_altitude_m']}], got {levels}")
    if c["agent_start_level"] >= len(levels):
        _fail("agent_start_level", f"must index altitude_levels_m (0..{len(levels) - 1}), got {c['agent_start_level']}")
    size = c["map_size_m"]
    xy = c["agent_start_xy_m"]
    if len(xy) != 2 or any(not 0.0 <= v <= size for v in xy):
        _fail("agent_start_xy_m", f"must be [x, y] inside the map [0, map_size_m={size}], got {xy}")
    r, k = c["nonagent_radius_m"], c["n_nonagents"]
    for i in range(k):  # on a circle around the map centre, evenly spaced from nonagent_first_angle_deg
        a = math.radians(c["nonagent_first_angle_deg"] + 360.0 / k * i)
        if not all(-1e-3 <= size / 2.0 + r * f(a) <= size + 1e-3 for f in (math.cos, math.sin)):
            _fail("nonagent_radius_m", f"non-agents at radius {r} m around the centre of the map_size_m={size} m map "
                                       f"(angles from nonagent_first_angle_deg={c['nonagent_first_angle_deg']}) leave the map")
    ue_step = c["ue_max_speed_kmh"] / 3.6 * c["dt_s"]
    if ue_step > size:  # a UE is reflected at most once per step at the map edge
        _fail("ue_max_speed_kmh", f"a UE step of up to ue_max_speed_kmh / 3.6 * dt_s = {ue_step:g} m must not exceed "
                                  f"map_size_m={size}, got ue_max_speed_kmh={c['ue_max_speed_kmh']}, dt_s={c['dt_s']}")
    if not 0.0 < c["nonagent_altitude_m"] <= c["max_altitude_m"]:
        _fail("nonagent_altitude_m", f"must lie in (0, max_altitude_m={c['max_altitude_m']}], got {c['nonagent_altitude_m']}")
    if not 0.0 < c["beamwidth_deg"] < 180.0:
        _fail("beamwidth_deg", f"must lie in (0, 180), got {c['beamwidth_deg']}")
    sens, rates = c["mcs_sensitivity_dbm"], c["mcs_rate_mbps"]
    if len(sens) == 0 or len(sens) != len(rates):
        _fail("mcs_rate_mbps", f"must have one rate per entry of mcs_sensitivity_dbm ({len(sens)}), got {len(rates)}")
    if any(b <= a for a, b in zip(sens, sens[1:])):
        _fail("mcs_sensitivity_dbm", f"must be strictly increasing, got {sens}")
    _check_power(c)
    _check_link_budget(c)


def _finite(x: float) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:  # an int beyond the float range
        return False


def _magnitude_ok(x: float) -> bool:
    return x == 0 or MIN_MAGNITUDE <= abs(x) <= MAX_MAGNITUDE


def _culprit(c: dict[str, Any], fields: tuple[str, ...]) -> str:
    """The first of ``fields`` changed from its default (the likely cause of a joint check failing)."""
    return next((f for f in fields if c[f] != _defaults()[f]), fields[0])


def _check_power(c: dict[str, Any]) -> None:
    """The hover and move power of the rotary-wing model must be finite, positive and fit in float32."""
    from uavmarl.physics import rotary_wing_power

    kw = {f: c[f] for f in POWER_FIELDS if f not in ("uav_mass_kg", "gravity_mps2", "uav_speed_mps")}
    kw.update(weight_n=c["uav_mass_kg"] * c["gravity_mps2"], blade_profile=c["blade_profile"])
    try:
        powers = [rotary_wing_power(v, **kw) for v in (0.0, c["uav_speed_mps"])]
        bad = next((f"{p!r} W" for p in powers if not (math.isfinite(p) and 0.0 < p <= MAX_LINEAR)), None)
    except (ArithmeticError, ValueError) as err:  # overflow, division by zero, sqrt of a negative
        bad = f"no number ({err})"
    if bad is not None:
        _fail(_culprit(c, POWER_FIELDS), f"the rotary-wing power model (hover and at uav_speed_mps) of "
                                         f"{', '.join(POWER_FIELDS)} gives {bad}; it must be a finite positive power "
                                         f"up to {MAX_LINEAR:g} W")


def _check_link_budget(c: dict[str, Any]) -> None:
    """Every linear power the world computes in float32 must stay within 10^(+-LINK_DB_LIMIT/10)."""
    loss_1m = c["pathloss_const_db"] + 20.0 * math.log10(c["carrier_ghz"])
    eirp = c["tx_gain_dbi"] + c["tx_power_dbm"] + c["rx_gain_dbi"]
    noise = c["thermal_noise_dbm_hz"] + 10.0 * math.log10(c["bandwidth_hz"]) + c["noise_figure_db"]
    levels = (  # name, value in dB, the fields it comes from
        ("the path loss at 1 m, pathloss_const_db + 20 log10(carrier_ghz)", loss_1m, ("pathloss_const_db", "carrier_ghz")),
        ("the antenna gain tx_gain_dbi", c["tx_gain_dbi"], ("tx_gain_dbi",)),
        ("the transmit power tx_power_dbm", c["tx_power_dbm"], ("tx_power_dbm",)),
        ("tx_gain_dbi + tx_power_dbm + rx_gain_dbi", eirp, ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi")),
        ("the noise, thermal_noise_dbm_hz + 10 log10(bandwidth_hz) + noise_figure_db", noise,
         ("thermal_noise_dbm_hz", "bandwidth_hz", "noise_figure_db")),
        ("the received power at 1 m, tx_gain_dbi + tx_power_dbm + rx_gain_dbi - the path loss at 1 m", eirp - loss_1m,
         ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi", "pathloss_const_db", "carrier_ghz")),
        ("an interferer's peak power at 1 m, tx_gain_dbi + tx_power_dbm - the path loss at 1 m",
         c["tx_gain_dbi"] + c["tx_power_dbm"] - loss_1m, ("tx_gain_dbi", "tx_power_dbm", "pathloss_const_db", "carrier_ghz")),
        ("the SNR at 1 m, the received power at 1 m - the noise", eirp - loss_1m - noise,
         ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi", "pathloss_const_db", "carrier_ghz", "thermal_noise_dbm_hz",
          "bandwidth_hz", "noise_figure_db")),
    )
    for name, db, fields in levels:
        if not -LINK_DB_LIMIT <= db <= LINK_DB_LIMIT:
            _fail(_culprit(c, fields), f"{name} is {db:g} dB; it must lie in [-{LINK_DB_LIMIT:g}, {LINK_DB_LIMIT:g}] dB "
                                       "so that the link budget's powers in mW stay finite and nonzero in float32")
