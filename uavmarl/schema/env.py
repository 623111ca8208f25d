"""Schema of the ``env`` node (``configs/env/*.yaml``): every constant of the world, its type and
the values it may take. The values themselves live in ``configs/env/pomdp.yaml``.

Beyond each field's own range, ``__post_init__`` checks what joins fields: the altitude levels
under the ceiling, the start and the non-agents inside the map, the service mix and the MCS
table, and that the rotary-wing power and the link budget stay finite in float32.
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import math
import warnings
from typing import Any

from omegaconf import OmegaConf

from uavmarl.physics.coverage import circle_xy_m
from uavmarl.physics.energy import rotary_wing_power
from uavmarl.schema.base import CONFIG_DIR, Schema, choice, number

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


def positive():
    return number(gt=0)


def nonnegative():
    return number(ge=0)


@dataclasses.dataclass(kw_only=True)
class EnvConfig(Schema):
    """The multi-UAV 60 GHz world (docs/model.md §2.1-2.9); units as in ``configs/env/pomdp.yaml``."""

    where = "env"

    name: str
    observability: str = choice("partial", "full")
    # world (docs/model.md §2.1)
    n_ues: int = number(ge=1)
    n_agents: int = number(ge=1)
    n_nonagents: int = nonnegative()
    episode_steps: int = number(ge=1)
    dt_s: float = positive()
    map_size_m: float = positive()
    max_altitude_m: float = positive()
    altitude_levels_m: list[float]
    leader_altitude_levels_m: list[float]  # the leader's (agent M-1) own levels, as many; empty: altitude_levels_m
    agent_start_xy_m: list[float]
    agent_start_level: int = nonnegative()
    nonagent_radius_m: float = nonnegative()
    nonagent_first_angle_deg: float
    nonagent_altitude_m: float
    nonagent_failure_prob: float = number(ge=0, le=1)
    ue_placement: str = choice("exponential", "uniform")
    ue_distance_mean_m: float = positive()
    ue_altitude_mean_m: float = nonnegative()
    ue_max_speed_kmh: float = nonnegative()
    ue_service_probs: list[float]
    # motion (docs/model.md §2.2)
    uav_speed_mps: float = positive()
    # energy (docs/model.md §2.3)
    battery_mah: float = positive()
    battery_v: float = positive()
    blade_profile: str = choice("zeng2019", "paper_printed")
    profile_drag_coef: float = nonnegative()
    air_density: float = positive()
    rotor_solidity: float = positive()
    rotor_disc_area_m2: float = positive()
    blade_angular_velocity: float = positive()
    rotor_radius_m: float = positive()
    induced_power_factor: float = nonnegative()
    uav_mass_kg: float = positive()
    gravity_mps2: float = positive()
    tip_speed_mps: float = positive()
    hover_induced_velocity_mps: float = positive()
    fuselage_drag_ratio: float = nonnegative()
    # coverage (docs/model.md §2.4)
    beamwidth_deg: float = number(gt=0, lt=180)
    # 60 GHz channel (docs/model.md §2.5)
    carrier_ghz: float = positive()
    pathloss_const_db: float
    tx_gain_dbi: float
    tx_power_dbm: float
    rx_gain_dbi: float
    bandwidth_hz: float = positive()
    thermal_noise_dbm_hz: float
    noise_figure_db: float
    antenna_3db_deg: float = positive()
    pattern_log: str = choice("log10", "ln")
    rate_model: str = choice("shannon", "mcs")
    mcs_sensitivity_dbm: list[float]
    mcs_rate_mbps: list[float]
    # QoS and reward (docs/model.md §2.8)
    video_qos_slope: float = positive()
    video_qos_midpoint_mbps: float
    overlap: str = choice("union_ratio", "paper_printed")
    overlap_raster_rows: int = number(ge=1)
    # observation (docs/model.md §2.9)
    obs_radius_m: float = positive()
    obs_features: str = choice("offset", "distance")
    obs_time: bool
    obs_ue_order: str = choice("nearest", "index")

    def __post_init__(self) -> None:
        super().__post_init__()
        self._check_magnitudes()
        self._check_geometry()
        self._check_observation()
        self._check_power()
        self._check_link_budget()

    def _check_magnitudes(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, list) and not all(map(_magnitude_ok, v)):
                self.fail(f.name, f"entries must be 0 or of magnitude in [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], "
                                  f"got {v!r} {MAGNITUDE_WHY}")
            if isinstance(v, (int, float)) and not isinstance(v, bool) and not _magnitude_ok(v):
                self.fail(f.name, f"must be 0 or of magnitude in [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}], got {v!r} "
                                  f"{MAGNITUDE_WHY}")

    def _check_geometry(self) -> None:
        probs = self.ue_service_probs
        if len(probs) != 4 or any(not 0.0 <= q <= 1.0 for q in probs) or abs(sum(probs) - 1.0) > 1e-6:
            self.fail("ue_service_probs", f"must be 4 probabilities in [0, 1] (video, gaming, web, voip) summing to 1, "
                                          f"got {probs}")
        levels = self.altitude_levels_m
        if len(levels) == 0:
            self.fail("altitude_levels_m", "must list at least one altitude")
        if any(b <= a for a, b in zip(levels, levels[1:])):
            self.fail("altitude_levels_m", f"must be strictly increasing, got {levels}")
        if levels[0] <= 0 or levels[-1] > self.max_altitude_m:
            self.fail(self._culprit(("altitude_levels_m", "max_altitude_m")),
                      f"altitude_levels_m must lie in (0, max_altitude_m={self.max_altitude_m}], got {levels}")
        lead = self.leader_altitude_levels_m
        if lead and (len(lead) != len(levels) or any(b <= a for a, b in zip(lead, lead[1:]))
                     or lead[0] <= 0 or lead[-1] > self.max_altitude_m):
            self.fail(self._culprit(("leader_altitude_levels_m", "altitude_levels_m", "max_altitude_m")),
                      f"leader_altitude_levels_m must be empty or {len(levels)} strictly increasing altitudes (as many as "
                      f"altitude_levels_m) in (0, max_altitude_m={self.max_altitude_m}], got {lead}")
        if self.agent_start_level >= len(levels):
            self.fail(self._culprit(("agent_start_level", "altitude_levels_m")),
                      f"agent_start_level must index altitude_levels_m (0..{len(levels) - 1}), "
                      f"got {self.agent_start_level}")
        size, xy = self.map_size_m, self.agent_start_xy_m
        if len(xy) != 2 or any(not 0.0 <= v <= size for v in xy):
            self.fail(self._culprit(("agent_start_xy_m", "map_size_m")),
                      f"agent_start_xy_m must be [x, y] inside the map [0, map_size_m={size}], got {xy}")
        xy = circle_xy_m(self.n_nonagents, radius_m=self.nonagent_radius_m, first_angle_deg=self.nonagent_first_angle_deg,
                         map_size_m=size)
        if ((xy < -1e-3) | (xy > size + 1e-3)).any():
            self.fail(self._culprit(("nonagent_radius_m", "map_size_m", "nonagent_first_angle_deg", "n_nonagents")),
                      f"non-agents at radius {self.nonagent_radius_m} m around the centre of the "
                      f"map_size_m={size} m map (angles from nonagent_first_angle_deg="
                      f"{self.nonagent_first_angle_deg}) leave the map")
        ue_step = self.ue_max_speed_kmh / 3.6 * self.dt_s
        if ue_step > size:  # a UE is reflected at most once per step at the map edge
            self.fail(self._culprit(("ue_max_speed_kmh", "dt_s", "map_size_m")),
                      f"a UE step of up to ue_max_speed_kmh / 3.6 * dt_s = {ue_step:g} m must not "
                      f"exceed map_size_m={size}, got ue_max_speed_kmh={self.ue_max_speed_kmh}, "
                      f"dt_s={self.dt_s}")
        if not 0.0 < self.nonagent_altitude_m <= self.max_altitude_m:
            self.fail(self._culprit(("nonagent_altitude_m", "max_altitude_m")),
                      f"nonagent_altitude_m must lie in (0, max_altitude_m={self.max_altitude_m}], "
                      f"got {self.nonagent_altitude_m}")
        sens, rates = self.mcs_sensitivity_dbm, self.mcs_rate_mbps
        if len(sens) == 0 or len(sens) != len(rates):
            self.fail(self._culprit(("mcs_rate_mbps", "mcs_sensitivity_dbm")),
                      f"mcs_rate_mbps must have one rate per entry of mcs_sensitivity_dbm ({len(sens)}), "
                      f"got {len(rates)}")
        if any(b <= a for a, b in zip(sens, sens[1:])):
            self.fail("mcs_sensitivity_dbm", f"must be strictly increasing, got {sens}")

    def _check_observation(self) -> None:
        """``obs_radius_m`` against the map and the coverage (docs/model.md, "Scenarios"): a partial view
        that reaches every corner of the map is the fully observable world and is refused; one below
        the smallest coverage radius (the lowest level over a UE on the ground) gets a one-line notice."""
        if self.observability != "partial":
            return
        radius, diagonal = self.obs_radius_m, self.map_size_m * math.sqrt(2.0)
        if radius >= diagonal:
            self.fail(self._culprit(("obs_radius_m", "map_size_m")),
                      f"obs_radius_m={radius:g} m sees the whole map (its diagonal is {diagonal:.0f} m): that is the "
                      f"fully observable world; use env=fomdp (observability: full) or a radius below {diagonal:.0f} m")
        tan_half = math.tan(math.radians(self.beamwidth_deg) / 2.0)
        low, high = (level * tan_half for level in (self.altitude_levels_m[0], self.altitude_levels_m[-1]))
        if radius < low:
            _notice_once(f"env.obs_radius_m={radius:g} m is below every coverage radius ({low:.0f}-{high:.0f} m over "
                         "a UE on the ground): an agent does not see every UE it could serve")

    def _culprit(self, fields: tuple[str, ...]) -> str:
        """The first of ``fields`` changed from its default (the likely cause of a joint check failing)."""
        defaults = _defaults()
        return next((f for f in fields if getattr(self, f) != defaults[f]), fields[0])

    def power_w(self, speed_mps: float) -> float:
        """The rotary-wing propulsion power (W) at ``speed_mps`` of this UAV (docs/model.md §2.3):
        :func:`uavmarl.physics.rotary_wing_power` with this config's airframe and rotor."""
        kw = {f: getattr(self, f) for f in POWER_FIELDS if f not in ("uav_mass_kg", "gravity_mps2", "uav_speed_mps")}
        return rotary_wing_power(speed_mps, **kw, weight_n=self.uav_mass_kg * self.gravity_mps2, blade_profile=self.blade_profile)

    def _check_power(self) -> None:
        """The hover and move power of the rotary-wing model must be finite, positive and fit in float32."""
        try:
            powers = [self.power_w(v) for v in (0.0, self.uav_speed_mps)]
            bad = next((f"{p!r} W" for p in powers if not (math.isfinite(p) and 0.0 < p <= MAX_LINEAR)), None)
        except (ArithmeticError, ValueError) as err:  # overflow, division by zero, sqrt of a negative
            bad = f"no number ({err})"
        if bad is not None:
            self.fail(self._culprit(POWER_FIELDS), f"the rotary-wing power model (hover and at uav_speed_mps) of "
                                                   f"{', '.join(POWER_FIELDS)} gives {bad}; it must be a finite "
                                                   f"positive power up to {MAX_LINEAR:g} W")

    def _check_link_budget(self) -> None:
        """Every linear power the world computes in float32 must stay within 10^(+-LINK_DB_LIMIT/10)."""
        loss_1m = self.pathloss_const_db + 20.0 * math.log10(self.carrier_ghz)
        eirp = self.tx_gain_dbi + self.tx_power_dbm + self.rx_gain_dbi
        noise = self.thermal_noise_dbm_hz + 10.0 * math.log10(self.bandwidth_hz) + self.noise_figure_db
        levels = (  # name, value in dB, the fields it comes from
            ("the path loss at 1 m, pathloss_const_db + 20 log10(carrier_ghz)", loss_1m,
             ("pathloss_const_db", "carrier_ghz")),
            ("the antenna gain tx_gain_dbi", self.tx_gain_dbi, ("tx_gain_dbi",)),
            ("the transmit power tx_power_dbm", self.tx_power_dbm, ("tx_power_dbm",)),
            ("tx_gain_dbi + tx_power_dbm + rx_gain_dbi", eirp, ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi")),
            ("the noise, thermal_noise_dbm_hz + 10 log10(bandwidth_hz) + noise_figure_db", noise,
             ("thermal_noise_dbm_hz", "bandwidth_hz", "noise_figure_db")),
            ("the received power at 1 m, tx_gain_dbi + tx_power_dbm + rx_gain_dbi - the path loss at 1 m",
             eirp - loss_1m, ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi", "pathloss_const_db", "carrier_ghz")),
            ("an interferer's peak power at 1 m, tx_gain_dbi + tx_power_dbm - the path loss at 1 m",
             self.tx_gain_dbi + self.tx_power_dbm - loss_1m,
             ("tx_gain_dbi", "tx_power_dbm", "pathloss_const_db", "carrier_ghz")),
            ("the SNR at 1 m, the received power at 1 m - the noise", eirp - loss_1m - noise,
             ("tx_gain_dbi", "tx_power_dbm", "rx_gain_dbi", "pathloss_const_db", "carrier_ghz",
              "thermal_noise_dbm_hz", "bandwidth_hz", "noise_figure_db")),
        )
        for name, db, fields in levels:
            if not -LINK_DB_LIMIT <= db <= LINK_DB_LIMIT:
                self.fail(self._culprit(fields), f"{name} is {db:g} dB; it must lie in [-{LINK_DB_LIMIT:g}, "
                                                 f"{LINK_DB_LIMIT:g}] dB so that the link budget's powers in mW stay "
                                                 "finite and nonzero in float32")


@functools.cache
def _notice_once(message: str) -> None:
    """A ``UserWarning`` shown once per process, however often a config is checked."""
    warnings.warn(message, stacklevel=4)


def _magnitude_ok(x: float) -> bool:
    return x == 0 or MIN_MAGNITUDE <= abs(x) <= MAX_MAGNITUDE


@functools.lru_cache(maxsize=1)
def _defaults() -> dict[str, Any]:
    path = CONFIG_DIR / "env" / "pomdp.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"default env config not found at {path}; install uavmarl from its repository "
                                "(pip install -e .)")
    values = OmegaConf.to_container(OmegaConf.load(path), resolve=True)
    values.pop("defaults")  # the schema's entry
    return values


def default_env_dict() -> dict[str, Any]:
    """The defaults of ``configs/env/pomdp.yaml`` as a new plain dict."""
    return copy.deepcopy(_defaults())
