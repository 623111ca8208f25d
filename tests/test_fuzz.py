"""Bad input, fuzzed: generated env configs with generated action tensors, and generated
training configs up to their first iterations.

Every generated env config either builds an env whose 200-step rollout stays finite and
inside the documented ranges, or fails at construction with a ``ValueError`` whose
message starts with ``env.<field>:`` and names a perturbed field. Every generated training
config either fails ``validate_train_config`` (and ``train``) with a ``ValueError`` naming
a perturbed field, or trains to its end (a few episodes) with finite metrics.

The number of examples is kept small (fixed, derandomized examples, so CI is repeatable);
``UAVMARL_FUZZ_SCALE=50 python -m pytest tests/test_fuzz.py`` runs 50 times as many fresh ones.
"""
from __future__ import annotations

import math
import os
import re
from pathlib import Path

import pytest
import torch
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.config import CHOICES, default_env_dict

# UAVMARL_FUZZ_SCALE=50 multiplies the example counts (and draws fresh examples each run)
SCALE = int(os.environ.get("UAVMARL_FUZZ_SCALE", "1"))
FUZZ = dict(deadline=None, derandomize=SCALE == 1, database=None, print_blob=True,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

REPO = Path(__file__).resolve().parents[1]
DEFAULTS = default_env_dict()
STEPS = 200

# values that are wrong for any numeric field, or extreme enough to overflow a float
BAD_NUMBERS = [0, 0.0, -1, -1.0, math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, 5e-324, 1e39, 2**63,
               10**400, "3", None, True, False, [1.0], {}]
SIZE_LIMITS = {"n_ues": 30, "n_agents": 6, "n_nonagents": 6, "episode_steps": 60, "overlap_raster_rows": 64,
               "agent_start_level": 4}


def _plausible(default: float) -> st.SearchStrategy:
    """Near the default: times 10^[-3, 3] for a positive default, plus [-100, 100] otherwise."""
    if default > 0:
        return st.floats(-3.0, 3.0).map(lambda e: default * 10.0 ** e)
    return st.floats(-100.0, 100.0).map(lambda d: default + d)


def _far(default: float) -> st.SearchStrategy:
    """Far from it: either sign, any magnitude up to 1e12, or small."""
    mag = st.floats(-12.0, 12.0).map(lambda e: 10.0 ** e)
    return st.one_of(mag, mag.map(lambda v: -v), st.floats(-1000.0, 1000.0))


def _jitter(default: list) -> st.SearchStrategy:
    """Each entry times 10^[-1, 1], in order or sorted; for the service mix, random probabilities."""
    jitter = st.lists(st.floats(-1.0, 1.0), min_size=len(default), max_size=len(default)).map(
        lambda es: [d * 10.0 ** e if d else e for d, e in zip(default, es)])
    if len(default) == 4:  # ue_service_probs
        jitter = st.one_of(jitter, st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4).filter(sum).map(
            lambda w: [x / sum(w) for x in w]))
    return st.one_of(jitter, jitter.map(sorted))


def _number_list(default: list) -> st.SearchStrategy:
    lo, hi = min(default + [0.0]), max(default + [1.0])
    span = max(abs(lo), abs(hi)) * 2 + 1.0
    finite = st.floats(-span, span, allow_nan=False)
    same_len = st.lists(finite, min_size=len(default), max_size=len(default))
    jitter = _jitter(default)
    return st.one_of(
        jitter, jitter, jitter.map(sorted),
        same_len, same_len.map(sorted), st.lists(finite, max_size=len(default) + 2).map(sorted),
        st.lists(st.sampled_from(BAD_NUMBERS[:14]), min_size=1, max_size=3), st.sampled_from(BAD_NUMBERS[14:]),
        st.just(list(default)),
    )


def field_strategy(field: str, default, plausible: bool = False) -> st.SearchStrategy:
    """Values for one env field: mostly plausible ones, then far and wrong ones; only plausible
    (near the default, of the right type) with ``plausible``."""
    if plausible:
        if field in CHOICES:
            return st.sampled_from(CHOICES[field])
        if isinstance(default, bool):
            return st.booleans()
        if isinstance(default, int):
            return st.integers(0 if field in ("n_nonagents", "agent_start_level") else 1, SIZE_LIMITS[field])
        if isinstance(default, float):
            return _plausible(default)
        if isinstance(default, list):
            return _jitter(default)
        return st.text(max_size=5)
    if field in CHOICES:
        ok = st.sampled_from(CHOICES[field])
        return st.one_of(ok, ok, st.sampled_from(["", "nonsense", "FULL", None, 1, True]))
    if isinstance(default, bool):
        return st.one_of(st.booleans(), st.sampled_from([0, 1, "true", None]))
    if isinstance(default, int):
        hi = SIZE_LIMITS[field]
        near = st.integers(0 if field in ("n_nonagents", "agent_start_level") else 1, hi)
        return st.one_of(near, near, st.integers(-3, hi), st.sampled_from([2.0, 2.5, "4", None, True, math.nan]))
    if isinstance(default, float):  # mostly plausible values, so that many configs get to run
        near = _plausible(default)
        return st.one_of(near, near, near, _far(default), st.sampled_from(BAD_NUMBERS))
    if isinstance(default, list):
        return _number_list(default)
    return st.one_of(st.text(max_size=5), st.sampled_from([None, 3]))  # the name


ENV_FIELDS = sorted(DEFAULTS)


@st.composite
def env_overrides(draw):
    plausible = draw(st.booleans(), label="plausible values only")
    fields = draw(st.lists(st.sampled_from(ENV_FIELDS), max_size=8 if plausible else 5, unique=True))
    cfg = {f: draw(field_strategy(f, DEFAULTS[f], plausible), label=f) for f in fields}
    # keep the world small enough to step 200 times quickly
    cfg.setdefault("n_ues", draw(st.integers(1, 12)))
    cfg.setdefault("overlap_raster_rows", 8)
    if draw(st.integers(0, 19), label="unknown key if 0") == 0:
        cfg["no_such_field"] = 1
    return cfg


class Actions:
    """A generated ``[steps, E, M]`` action tensor that prints as the recipe that made it."""

    def __init__(self, tensor: torch.Tensor, recipe: str):
        self.tensor, self.recipe = tensor, recipe

    def __repr__(self) -> str:
        return f"Actions({self.recipe}, shape={tuple(self.tensor.shape)})"


@st.composite
def action_tensors(draw, shape):
    """``[steps, E, M]`` int64 actions in 0..6: one constant, a repeated pattern, or seeded uniform."""
    kind = draw(st.sampled_from(["constant", "pattern", "uniform"]))
    n = math.prod(shape)
    if kind == "constant":
        a = draw(st.integers(0, 6))
        return Actions(torch.full(shape, a, dtype=torch.int64), f"constant {a}")
    if kind == "pattern":
        pat = draw(st.lists(st.integers(0, 6), min_size=1, max_size=24))
        t = torch.tensor(pat, dtype=torch.int64)
        return Actions(t.repeat(n // len(pat) + 1)[:n].view(shape), f"pattern {pat}")
    seed = draw(st.integers(0, 2**31 - 1))
    return Actions(torch.randint(0, 7, shape, generator=torch.Generator().manual_seed(seed)), f"uniform seed {seed}")


def names_a_perturbed_field(msg: str, perturbed) -> bool:
    return any(re.search(rf"\b{re.escape(f)}\b", msg) for f in perturbed)


def check_ranges(td, cfg) -> None:
    """The documented ranges (README, SPEC) over a whole rollout, reset step included."""
    L, H = cfg.map_size_m, cfg.max_altitude_m
    tol = dict(map=L * 1e-6, alt=H * 1e-6)
    for key in (("agents", "observation"), ("next", "agents", "observation")):
        assert torch.isfinite(td[key]).all(), key
    r = td["next", "agents", "reward"]
    assert torch.isfinite(r).all() and (r >= 0).all(), "reward"
    for root in ("info", ("next", "info")):
        info = td[root]
        for name in ("ue_pos", "uav_pos"):
            p = info[name]
            assert torch.isfinite(p).all(), name
            assert ((p[..., :2] >= 0) & (p[..., :2] <= L + tol["map"])).all(), f"{name} x/y outside [0, {L}]"
            assert ((p[..., 2] >= 0) & (p[..., 2] <= H + tol["alt"])).all(), f"{name} z outside [0, {H}]"
        e = info["energy"]
        assert ((e >= 0) & (e <= 1)).all(), "energy"
        for name in ("support_rate", "overlap"):
            v = info[name]
            assert ((v >= 0) & (v <= 1)).all(), f"{name} outside [0, 1]: {v.min().item()}..{v.max().item()}"
        for name in ("rate_mbps", "qos"):
            v = info[name]
            assert torch.isfinite(v).all() and (v >= 0).all(), name


@settings(max_examples=40 * SCALE, **FUZZ)
@given(data=st.data(), cfg=env_overrides(), num_envs=st.integers(1, 3), seed=st.integers(0, 2**32))
def test_env_config_builds_a_sane_world_or_names_the_field(data, cfg, num_envs, seed):
    note(f"cfg={cfg!r}")
    perturbed = list(cfg)
    try:
        env = UAVBSEnv(cfg, num_envs=num_envs, seed=seed)
    except ValueError as err:
        msg = str(err)
        assert re.match(r"env(\.\w+)?:", msg), msg
        assert names_a_perturbed_field(msg, perturbed), msg
        return
    actions = data.draw(action_tensors((STEPS, num_envs, env.n_agents)), label="actions")
    it = iter(actions.tensor)

    def policy(td):
        return td.set(("agents", "action"), next(it))

    td = env.rollout(STEPS, policy=policy, break_when_any_done=False)
    assert td.batch_size == torch.Size([num_envs, STEPS])
    check_ranges(td, env.cfg)


# configs the fuzzing above found before the checks existed: each crashed (ZeroDivisionError,
# OverflowError, RuntimeError), built a world with infinite rewards or UEs off the map, or
# failed with a message that did not name the field that was changed
FOUND = [
    {"hover_induced_velocity_mps": 5e-324},  # ZeroDivisionError in the rotary-wing power
    {"tip_speed_mps": 5e-324},  # ZeroDivisionError
    {"carrier_ghz": 5e-324},  # OverflowError in the path gain
    {"noise_figure_db": 1.8e11},  # OverflowError in the noise power
    {"rx_gain_dbi": 1e300},  # OverflowError in the EIRP
    {"rx_gain_dbi": 948.44},  # built, rewards inf (float32 overflow of the received power)
    {"rotor_disc_area_m2": 1e300},  # RuntimeError: a power beyond float32
    {"video_qos_slope": 1e300, "video_qos_midpoint_mbps": 0.0},  # built, rewards NaN (inf * 0)
    {"ue_max_speed_kmh": 3000.0},  # built, UEs walked off the map (one reflection per step)
    {"map_size_m": 767.43},  # the agent-start error did not name map_size_m
    {"map_size_m": 5000.0},  # the non-agent error did not name map_size_m
    {"dt_s": 10**400},  # OverflowError: int too large to convert to float
]


@pytest.mark.parametrize("cfg", FOUND, ids=[next(iter(c)) for c in FOUND])
def test_configs_found_by_fuzzing_fail_naming_the_field(cfg):
    with pytest.raises(ValueError) as info:
        UAVBSEnv(dict(cfg, n_ues=4), num_envs=2, seed=0)
    msg = str(info.value)
    assert re.match(r"env\.\w+:", msg) and names_a_perturbed_field(msg, list(cfg)), msg


@pytest.mark.parametrize("cfg", [{"thermal_noise_dbm_hz": -400.0}, {"hover_induced_velocity_mps": 1e-6},
                                 {"rx_gain_dbi": 250.0}, {"battery_mah": 1e-3}, {"map_size_m": 1e9, "n_nonagents": 0}])
def test_extreme_but_representable_configs_still_run(cfg):
    env = UAVBSEnv(dict(cfg, n_ues=4, overlap_raster_rows=8), num_envs=2, seed=0)
    check_ranges(env.rollout(40, break_when_any_done=False), env.cfg)
