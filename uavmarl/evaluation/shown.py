"""What a run says it is, read from its own ``config.yaml`` only: its method's ``label`` and
``color`` (``method.label``, ``method.color``) and its world's visibility radius (``env.observability``,
``env.obs_radius_m``). Every reader of runs calls :func:`remember`: :func:`uavmarl.evaluation.runs.load_run`,
and :func:`uavmarl.evaluation.tables.load`, which first forgets the runs of the view before; the views
ask :func:`label_of`, :func:`colour_of` and :func:`radius_of` by name. Nothing is looked up in today's ``configs/``: a run
that records no label or colour says so (one notice per method) and is shown by its name, in the
figure's next colour."""
from __future__ import annotations

import math
import warnings
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

_SHOWN: dict[str, dict[str, str | None]] = {}  # method name -> {"label": ..., "color": ...}
_RADIUS: dict[str, float] = {}  # env name -> visibility radius (m); inf: full observation
_SAID: set[tuple[str, str]] = set()  # (method, what) already said to be missing or in conflict


def _say(method: str, what: str, message: str) -> None:
    if (method, what) not in _SAID:
        _SAID.add((method, what))
        warnings.warn(message, stacklevel=3)


def forget() -> None:
    """Drop what earlier runs said: the next view names its methods by the runs it reads only."""
    _SHOWN.clear()
    _RADIUS.clear()
    _SAID.clear()


def remember(cfg: DictConfig, where: Path) -> None:
    """Note what the run at ``where`` (its ``config.yaml`` read as ``cfg``) calls its method and its
    world. A run of a method that another run already named differently keeps the first name, said once."""
    method = str(OmegaConf.select(cfg, "method.name"))
    for key in ("label", "color"):
        value = OmegaConf.select(cfg, f"method.{key}", default=None) or None
        known = _SHOWN.setdefault(method, {})
        if value is None:
            _say(method, key, f"{where}: its config.yaml records no method.{key}: {method} is shown "
                              f"{'by its name' if key == 'label' else 'in the next colour'}")
        elif key not in known or known[key] is None:
            known[key] = str(value)
        elif known[key] != str(value):
            _say(method, f"{key}!", f"{where}: method.{key} {value!r} differs from {known[key]!r} of another "
                                    f"run of {method}; shown as {known[key]!r}")
    env = str(OmegaConf.select(cfg, "env.name"))
    full = OmegaConf.select(cfg, "env.observability", default=None) == "full"
    radius = OmegaConf.select(cfg, "env.obs_radius_m", default=None)
    if full or radius is not None:
        _RADIUS.setdefault(env, math.inf if full else float(radius))


def label_of(method: str) -> str:
    """What tables and figures call ``method``: the ``method.label`` its runs record, else its name."""
    return _SHOWN.get(method, {}).get("label") or method


def colour_of(method: str) -> str | None:
    """The ``method.color`` its runs record, else None (the figure's next colour)."""
    return _SHOWN.get(method, {}).get("color")


def radius_of(env: str) -> float:
    """The visibility radius (m) that the runs of scenario ``env`` record; ``inf`` for full observation."""
    if env not in _RADIUS:
        raise ValueError(f"no run read records the visibility radius of env {env!r} (env.obs_radius_m): the map needs it")
    return _RADIUS[env]
