"""Checks of the composed training config, run before any work; errors name the field.

Each node is checked by its schema (:mod:`uavmarl.schema`); what joins nodes or needs the disk is
checked here: the spread formation's ``level`` against the env's altitude levels, and ``resume``.
"""
from __future__ import annotations

from omegaconf import DictConfig

from uavmarl.envs.config import load_env_config
from uavmarl.schema import RunConfig, SpreadConfig, TrainerConfig, build, method_config
from uavmarl.training.checkpoint import resolve_checkpoint


def validate_train_config(cfg: DictConfig) -> None:
    """Raise ``ValueError``/``FileNotFoundError`` naming the first bad field of ``cfg``."""
    env = load_env_config(cfg.env)
    build(RunConfig, {key: cfg.get(key) for key in ("seed", "device", "num_envs")})
    method = method_config(cfg.method)
    if isinstance(method, SpreadConfig) and method.level >= len(env.altitude_levels_m):
        method.fail("level", f"must index env.altitude_levels_m (0..{len(env.altitude_levels_m) - 1}), "
                             f"got {method.level}")
    build(TrainerConfig, cfg.trainer)
    if cfg.get("resume"):
        resolve_checkpoint(str(cfg.resume))
