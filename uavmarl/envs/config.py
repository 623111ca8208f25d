"""The environment's configuration: the defaults of ``configs/env/pomdp.yaml`` with the given keys
on top, checked by the schema :class:`uavmarl.schema.EnvConfig`.

``load_env_config(cfg)`` accepts the ``env`` node of the composed Hydra config, a plain dict with
any subset of its keys, or ``None``; unknown keys and bad values raise a ``ValueError`` that names
the field and what is allowed, before anything is built.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from omegaconf import DictConfig, OmegaConf

from uavmarl.schema import EnvConfig, build, default_env_dict


def load_env_config(cfg: Mapping[str, Any] | DictConfig | None = None) -> EnvConfig:
    """Merge ``cfg`` over the defaults and return it checked, as an :class:`EnvConfig`."""
    merged = default_env_dict()
    if cfg is not None:
        merged.update(OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg)
        merged.pop("defaults", None)
    return build(EnvConfig, merged)
