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

from uavmarl.schema import CONFIG_DIR, EnvConfig, build, compose_file, default_env_dict


def load_env_config(cfg: Mapping[str, Any] | DictConfig | None = None) -> EnvConfig:
    """Merge ``cfg`` over the defaults and return it checked, as an :class:`EnvConfig`."""
    merged = default_env_dict()
    if cfg is not None:
        merged.update(OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg)
        merged.pop("defaults", None)
    return build(EnvConfig, merged)


def scenario_values(name: str) -> dict[str, Any]:
    """The values of the named scenario ``configs/env/<name>.yaml`` (the scenarios it extends merged
    below it); ``FileNotFoundError`` if there is no such file."""
    return OmegaConf.to_container(compose_file(CONFIG_DIR / "env", name), resolve=True)


def scenario_name(cfg: Mapping[str, Any] | DictConfig) -> str:
    """The name a run's world is reported under: ``cfg.name`` where ``cfg`` holds the values of
    ``configs/env/<name>.yaml``; else the name with the changed fields appended
    (``pomdp+obs_radius_m=700.0``), so that an overridden world is never pooled with the named one.
    A name with no file of its own is kept as it is."""
    values = OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else dict(cfg)
    base = str(values["name"]).split("+", 1)[0]
    try:
        named = scenario_values(base)
    except FileNotFoundError:
        return str(values["name"])
    changed = [f"{k}={values[k]}" for k in sorted(values) if k not in ("name", "defaults") and values[k] != named.get(k)]
    return "+".join([base, *changed])
