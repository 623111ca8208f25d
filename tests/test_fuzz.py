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

import dataclasses
import math
import os
import re

import pytest
import torch
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st
from repo import REPO

from uavmarl.envs import UAVBSEnv
from uavmarl.schema import EnvConfig, default_env_dict

# UAVMARL_FUZZ_SCALE=50 multiplies the example counts (and draws fresh examples each run)
SCALE = int(os.environ.get("UAVMARL_FUZZ_SCALE", "1"))
FUZZ = dict(deadline=None, derandomize=SCALE == 1, database=None, print_blob=True,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


DEFAULTS = default_env_dict()
CHOICES = {f.name: f.metadata["choices"] for f in dataclasses.fields(EnvConfig) if "choices" in f.metadata}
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
    plausible = draw(st.booleans())
    fields = draw(st.lists(st.sampled_from(ENV_FIELDS), max_size=8 if plausible else 5, unique=True))
    cfg = {f: draw(field_strategy(f, DEFAULTS[f], plausible)) for f in fields}
    # keep the world small enough to step 200 times quickly
    cfg.setdefault("n_ues", draw(st.integers(1, 12)))
    cfg.setdefault("overlap_raster_rows", 8)
    if draw(st.integers(0, 19)) == 0:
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
    """The field the message leads with (``env.<field>: ...``) is one of those perturbed; a message
    about the config as a whole (``env: ...``, e.g. an unknown key) names one of them."""
    lead = re.match(r"env\.(\w+):", msg)
    if lead:
        return lead.group(1) in perturbed
    return any(re.search(rf"\b{re.escape(f)}\b", msg) for f in perturbed)


def check_ranges(td, cfg) -> None:
    """The documented ranges (docs/model.md) over a whole rollout, reset step included."""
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


@pytest.mark.slow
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
        event("refused")
        return
    event("built and stepped")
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


# ----------------------------------------------------------------------------- training configs
METHODS = ("proposed", "comp1", "comp2", "random", "spread", "planner")
TINY_TRAIN = [  # every example is a run of 2-4 episodes in 2 tiny worlds
    "num_envs=2", "trainer.episodes=4", "trainer.updates_per_batch=2", "trainer.batch_size=8",
    "trainer.buffer_size=200", "trainer.warmup_episodes=2", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.final_eval_envs=2", "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=4", "env.n_agents=2", "env.n_nonagents=1", "env.episode_steps=4", "env.overlap_raster_rows=8",
]
BAD_INTS = [0, -1, 2.5, "3", None, True, math.nan, 2**63, 2**64, 10**400, [1], {}]
BAD_FLOATS = [0.0, -1.0, -1e-3, math.nan, math.inf, -math.inf, 1e300, 1e-300, 1e39, 10**400, "0.1", None, True, [0.1]]
BAD_CHOICES = ["", "nonsense", None, 1, True, [1]]
# plausible values: small where they set the amount of work, anything where they do not
INT_RANGES = {
    "num_envs": (1, 2), "seed": (0, 2**62), "episodes": (2, 4), "updates_per_batch": (0, 3), "batch_size": (1, 32),
    "buffer_size": (1, 400), "warmup_episodes": (0, 4), "eval_every": (0, 3), "eval_envs": (1, 2),
    "final_eval_envs": (0, 2), "final_eval_seed": (0, 2**62), "checkpoint_every": (1, 3), "depth": (1, 3),
    "num_cells": (1, 16), "target_update_episodes": (1, 100), "num_qvalue_nets": (1, 3), "level": (0, 2),
    "max_sweeps": (1, 2),
}
UNIT_FLOATS = ("gamma", "eps_init", "eps_end", "eps_anneal_fraction", "tau", "target_entropy_weight")
CHOICE_VALUES = {
    "actor": ("dnn", "commnet", "leader_commnet"), "activation": ("relu", "tanh", "elu"), "init": ("xavier", "default"),
    "trunk": ("shared", "per_agent"), "target_update": ("hard", "soft"), "critic_loss": ("l2", "smooth_l1"),
    "reward": ("team", "individual"), "algorithm": ("ctde_sac", "iql", "random", "spread", "planner"),
}


def compose_train(method: str):
    """The composed config as an untyped copy: the schema's typed nodes refuse a value of the wrong
    type on assignment already (tests/test_schema.py); a config from code must be refused by
    ``validate_train_config`` alike."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return OmegaConf.create(OmegaConf.to_container(compose("config", overrides=[f"method={method}", *TINY_TRAIN])))


def _leaves(node, prefix=""):
    from omegaconf import DictConfig

    for k, v in node.items():
        if isinstance(v, DictConfig):
            yield f"{prefix}{k}", v  # a whole node may be replaced too
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


def train_value_strategy(key: str, default) -> st.SearchStrategy:
    leaf = key.rsplit(".", 1)[-1]
    if key in ("method.actor", "method.critic"):
        return st.sampled_from([None, 3, "dnn", [1, 2]])
    if leaf == "num_threads":
        return st.one_of(st.sampled_from([1, 2, "auto"]), st.sampled_from([0, -1, "two", None, 1.5, True]))
    if key == "device":
        return st.sampled_from(["cpu", "cpu", "cuda", "cuda:1", "meta", "mps", "xla", "tpu", "", None, 3, "cpu:0"])
    if leaf == "compile":  # true compiles the networks: minutes, not part of a tiny example
        return st.sampled_from([False, "yes", None, 1])
    if isinstance(default, bool):
        return st.sampled_from([True, False, "yes", None, 1])
    if leaf == "name":
        return st.sampled_from(["x", "", None, 3])
    if leaf in CHOICE_VALUES:
        ok = st.sampled_from(CHOICE_VALUES[leaf])
        return st.one_of(ok, ok, st.sampled_from(BAD_CHOICES))
    if leaf in INT_RANGES:
        lo, hi = INT_RANGES[leaf]
        ok = st.integers(lo, hi)
        return st.one_of(ok, ok, st.sampled_from(BAD_INTS))
    if isinstance(default, float) or leaf in UNIT_FLOATS:
        ok = st.floats(0.0, 1.0) if leaf in UNIT_FLOATS else st.floats(-2.0, 2.0).map(lambda e: float(default or 1.0) * 10.0 ** e)
        return st.one_of(ok, ok, st.sampled_from(BAD_FLOATS))
    return st.sampled_from(BAD_CHOICES + BAD_INTS)


@st.composite
def train_configs(draw):
    from omegaconf import OmegaConf, open_dict

    method = draw(st.sampled_from(METHODS))
    cfg = compose_train(method)
    keys = [("method." + k, v) for k, v in _leaves(cfg.method)] + [("trainer." + k, v) for k, v in _leaves(cfg.trainer)]
    keys += [("num_envs", cfg.num_envs), ("seed", cfg.seed), ("device", cfg.device)]
    chosen = draw(st.lists(st.sampled_from(keys), max_size=4, unique_by=lambda kv: kv[0]))
    changes = {}
    for key, default in chosen:
        if any(key.startswith(k + ".") for k in changes):
            continue  # inside a node already replaced
        changes[key] = draw(train_value_strategy(key, default))
    with open_dict(cfg):
        for key, value in changes.items():
            OmegaConf.update(cfg, key, value, merge=False, force_add=True)
    return method, changes, cfg


def names_a_changed_key(msg: str, changes) -> bool:
    """The message leads with a dotted field name that is a changed key, lies under or over one
    (``method.actor`` for ``method.actor.depth``), or is its leaf where the node was renamed; a
    message that leads with another field (one made missing by a changed ``method.algorithm``)
    names the changed key in full."""
    lead = re.match(r"([a-z_]+(?:\.\w+)*):", msg)
    if not lead:
        return False
    field = lead.group(1)
    related = lambda k: field == k or field.startswith(k + ".") or k.startswith(field + ".") or field.rsplit(".", 1)[-1] == k  # noqa: E731
    return any(related(k) for k in changes) or any(re.search(rf"\b{re.escape(k)}\b", msg) for k in changes if "." in k)


@pytest.mark.slow
@settings(max_examples=25 * SCALE, **FUZZ)
@given(case=train_configs())
def test_train_config_trains_or_names_the_field(case, tmp_path_factory):
    from uavmarl.training import train
    from uavmarl.training.config import validate_train_config

    method, changes, cfg = case
    note(f"method={method} changes={changes!r}")
    run_dir = tmp_path_factory.mktemp("fuzz") / "run"
    try:
        validate_train_config(cfg)
    except ValueError as err:
        assert names_a_changed_key(str(err), changes), str(err)
        event("refused")
        with pytest.raises(ValueError):  # train() checks first, before any work
            train(cfg, run_dir)
        assert not run_dir.exists()
        return
    event("trained")
    metrics = train(cfg, run_dir)
    assert metrics and all(math.isfinite(v) for v in metrics.values()), metrics
    assert (run_dir / "checkpoints" / "last.pt").is_file() and (run_dir / "metrics.csv").is_file()


# training configs the fuzzing found before the checks existed: each failed with another error than a
# ValueError naming the field (or ran without end)
FOUND_TRAIN = [
    ("planner", {"method.algorithm": "iql"}),  # omegaconf ConfigAttributeError: method.actor missing
    ("comp1", {"method.algorithm": "planner"}),  # "method.max_sweeps: must be an integer, got None": missing, not None
    ("proposed", {"method.actor": None}),  # AttributeError: 'NoneType' object has no attribute 'get'
    ("proposed", {"method.alpha_init": 1e39}),  # trained into an infinite temperature: non-finite losses
    ("comp1", {"method.lr": 10.0}),  # losses overflow within two updates
    ("comp1", {"method.eps_init": 0.0}),  # torchrl RuntimeError: eps should decrease over time
    ("proposed", {"trainer.updates_per_batch": 2**63}),  # ran "forever"
    ("proposed", {"trainer.episodes": 10**400}),  # OverflowError: integer division result too large for a float
    ("random", {"device": "meta"}),  # RuntimeError: META device type not an accelerator
    ("random", {"trainer.progress": "yes"}),  # trained, but is not a flag: now refused like the env's flags
]


@pytest.mark.parametrize("method,changes", FOUND_TRAIN, ids=[next(iter(c)) for _, c in FOUND_TRAIN])
def test_training_configs_found_by_fuzzing_fail_naming_the_field(method, changes, tmp_path):
    from omegaconf import OmegaConf, open_dict

    from uavmarl.training import train

    cfg = compose_train(method)
    with open_dict(cfg):
        for key, value in changes.items():
            OmegaConf.update(cfg, key, value, merge=False, force_add=True)
    with pytest.raises(ValueError) as info:
        train(cfg, tmp_path / "run")
    assert names_a_changed_key(str(info.value), changes), str(info.value)
    assert not (tmp_path / "run").exists()
