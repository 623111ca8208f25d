"""Methods: Proposed and Comp2 (CTDE actor-critic), Comp1 (independent Q-learning), Random,
and the reference policies Spread (a fixed formation) and Planner (one-step lookahead). Which
class an ``algorithm`` builds is said once, by its config class in ``uavmarl.schema.METHODS``."""
import importlib

from uavmarl.methods.base import Method, expand_done_to_agents
from uavmarl.schema import METHODS
from uavmarl.schema.base import with_defaults
from uavmarl.schema.method import ensure_registered


def method_class(algorithm: str) -> type[Method]:
    """The :class:`Method` subclass that ``METHODS[algorithm].method_class`` names."""
    if algorithm not in METHODS:
        raise ValueError(f"method.algorithm must be one of {sorted(METHODS)}, got {algorithm!r}")
    module, name = METHODS[algorithm].method_class.split(":")
    return getattr(importlib.import_module(module), name)


def build_method(cfg, env, **kwargs) -> Method:
    """The method named by ``cfg.algorithm`` (the ``method`` config node), built for ``env``; a method
    defined outside uavmarl is imported from ``cfg.module`` first. Fields newer than ``cfg`` take
    their schema default (:func:`uavmarl.schema.base.with_defaults`)."""
    ensure_registered(cfg)
    cls = method_class(cfg.algorithm)
    return cls(with_defaults(METHODS[cfg.algorithm], cfg), env, **kwargs)


__all__ = ["Method", "build_method", "expand_done_to_agents", "method_class"]
