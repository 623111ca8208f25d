"""Checks of the composed training config, run before any work; errors name the field."""
from __future__ import annotations

import math

import torch
from omegaconf import DictConfig

from uavmarl.envs.config import load_env_config
from uavmarl.methods import ALGORITHMS
from uavmarl.models.nets import ACTIVATIONS
from uavmarl.training.checkpoint import resolve_checkpoint
from uavmarl.training.threads import check_num_threads

ACTORS = ("dnn", "commnet", "leader_commnet")
# an Adam step above 1 moves each weight by more than 1: a tiny run's losses overflow float32 within
# two updates at lr 10; rewards scaled or a temperature above 1e6 overflow the squared TD errors
MAX_LR, MAX_SCALE = 1.0, 1e6


class _Missing(ValueError):
    """A field the config does not have at all."""


def _finite(v) -> bool:
    try:
        return math.isfinite(v)
    except OverflowError:  # an int beyond the float range
        return False


def _num(cfg, field: str, *, lo=None, hi=None, lo_open=False, hi_open=False, integer=False, where: str) -> None:
    if isinstance(cfg, DictConfig) and field not in cfg:
        raise _Missing(f"{where}.{field}: missing")
    v = cfg.get(field) if isinstance(cfg, DictConfig) else getattr(cfg, field, None)
    ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
    if isinstance(v, bool) or not ok_type or not _finite(v):
        raise ValueError(f"{where}.{field}: must be {'an integer' if integer else 'a finite number'}, got {v!r}")
    if integer and not -(2**63) <= v < 2**63:
        raise ValueError(f"{where}.{field}: must fit in a 64-bit integer, got {v}")
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise ValueError(f"{where}.{field}: must be {'>' if lo_open else '>='} {lo}, got {v}")
    if hi is not None and (v >= hi if hi_open else v > hi):
        raise ValueError(f"{where}.{field}: must be {'<' if hi_open else '<='} {hi}, got {v}")


def _choice(value, allowed, field: str) -> None:
    if value not in allowed:
        raise ValueError(f"{field}: must be one of {list(allowed)}, got {value!r}")


def _net(node, where: str, *, actor: bool) -> None:
    if not isinstance(node, DictConfig):
        raise (_Missing if node is None else ValueError)(
            f"{where}: must be a network node with {'actor, ' if actor else ''}depth, num_cells, activation and init, "
            f"got {node!r}")
    if actor:
        _choice(node.get("actor"), ACTORS, f"{where}.actor")
    _num(node, "depth", lo=1, integer=True, where=where)
    _num(node, "num_cells", lo=1, integer=True, where=where)
    _choice(node.get("activation"), tuple(ACTIVATIONS), f"{where}.activation")
    _choice(node.get("init"), ("xavier", "default"), f"{where}.init")


def validate_train_config(cfg: DictConfig) -> None:
    """Raise ``ValueError``/``FileNotFoundError`` naming the first bad field of ``cfg``."""
    load_env_config(cfg.env)
    _num(cfg, "num_envs", lo=1, integer=True, where="config")
    _num(cfg, "seed", lo=0, integer=True, where="config")
    try:
        dev = torch.device(cfg.device)
    except (RuntimeError, TypeError) as err:
        raise ValueError(f"device: not a torch device: {cfg.device!r}") from err
    if dev.type not in ("cpu", "cuda"):
        raise ValueError(f"device: must be cpu, cuda or cuda:N, got {cfg.device!r}")
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device: {cfg.device!r} requested but CUDA is not available")
    m = cfg.method
    _choice(m.get("algorithm"), tuple(ALGORITHMS), "method.algorithm")
    try:
        _check_method(cfg, m)
    except _Missing as err:  # e.g. method.algorithm changed without the fields that algorithm needs
        raise ValueError(f"{err} (method.algorithm={m.algorithm!r} needs it; see configs/method/)") from None
    _validate_trainer(cfg.trainer)
    if cfg.get("resume"):
        resolve_checkpoint(str(cfg.resume))


def _check_method(cfg: DictConfig, m: DictConfig) -> None:
    if m.algorithm in ("ctde_sac", "iql"):
        _net(m.get("actor"), "method.actor", actor=True)
        _choice(m.get("reward"), ("team", "individual"), "method.reward")
        _num(m, "reward_scale", lo=0, lo_open=True, hi=MAX_SCALE, where="method")
        _num(m, "lr", lo=0, lo_open=True, hi=MAX_LR, where="method")
        _num(m, "max_grad_norm", lo=0, lo_open=True, where="method")
        _num(m, "gamma", lo=0, hi=1, hi_open=True, where="method")
        for field in ("eps_init", "eps_end", "eps_anneal_fraction"):
            _num(m, field, lo=0, hi=1, where="method")
        if m.eps_end > m.eps_init:  # epsilon is annealed from eps_init down to eps_end
            raise ValueError(f"method.eps_end: must be <= method.eps_init={m.eps_init}, got {m.eps_end}")
        _choice(m.get("target_update"), ("hard", "soft"), "method.target_update")
        _num(m, "target_update_episodes", lo=1, integer=True, where="method")
        _num(m, "tau", lo=0, hi=1, lo_open=True, where="method")
    if m.algorithm == "ctde_sac":
        _net(m.get("critic"), "method.critic", actor=False)
        _choice(m.critic.get("trunk"), ("shared", "per_agent"), "method.critic.trunk")
        _num(m, "actor_lr", lo=0, lo_open=True, hi=MAX_LR, where="method")
        _num(m, "alpha_lr", lo=0, lo_open=True, hi=MAX_LR, where="method")
        _num(m, "alpha_init", lo=0, lo_open=True, hi=MAX_SCALE, where="method")
        if not isinstance(m.get("fixed_alpha"), bool):
            raise ValueError(f"method.fixed_alpha: must be true or false, got {m.get('fixed_alpha')!r}")
        _num(m, "target_entropy_weight", lo=0, hi=1, where="method")
        _num(m, "num_qvalue_nets", lo=1, integer=True, where="method")
        _choice(m.get("critic_loss"), ("l2", "smooth_l1"), "method.critic_loss")
    if m.algorithm == "spread":
        _num(m, "radius_m", lo=0, where="method")
        _num(m, "first_angle_deg", where="method")
        _num(m, "level", lo=0, hi=len(cfg.env.altitude_levels_m) - 1, integer=True, where="method")
    if m.algorithm == "planner":
        _num(m, "max_sweeps", lo=1, integer=True, where="method")


def _validate_trainer(t: DictConfig) -> None:
    _num(t, "episodes", lo=1, integer=True, where="trainer")
    _num(t, "updates_per_batch", lo=0, integer=True, where="trainer")
    _num(t, "batch_size", lo=1, integer=True, where="trainer")
    _num(t, "buffer_size", lo=t.batch_size, integer=True, where="trainer")
    _num(t, "warmup_episodes", lo=0, integer=True, where="trainer")
    _num(t, "eval_every", lo=0, integer=True, where="trainer")
    _num(t, "eval_envs", lo=1, integer=True, where="trainer")
    _num(t, "final_eval_envs", lo=0, integer=True, where="trainer")
    if not isinstance(t.get("compile"), bool):
        raise ValueError(f"trainer.compile: must be true or false, got {t.get('compile')!r}")
    _num(t, "final_eval_seed", lo=0, integer=True, where="trainer")
    _num(t, "checkpoint_every", lo=1, integer=True, where="trainer")
    check_num_threads(t.get("num_threads"))
    if not isinstance(t.get("progress"), bool):
        raise ValueError(f"trainer.progress: must be true or false, got {t.get('progress')!r}")
