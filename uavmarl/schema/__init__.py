"""The config schema: dataclasses that declare the type and allowed values of every field of the
``env``, ``method`` and ``trainer`` nodes, registered in Hydra's ConfigStore (group ``schema``) so
that each YAML of ``configs/`` names its schema first in its defaults list::

    defaults:
      - /schema/method/iql@_here_
      - _self_

Hydra then types the node at composition (unknown keys and values of the wrong type are refused
there, naming the key); :func:`build` checks a node or a plain dict from code the same way, with the
ranges and cross-field checks of each class's ``__post_init__``.
"""
from hydra.core.config_store import ConfigStore

from uavmarl.schema.base import CONFIG_DIR, Schema, build, compose_file
from uavmarl.schema.env import EnvConfig, default_env_dict
from uavmarl.schema.method import (
    METHODS,
    ActorConfig,
    CriticConfig,
    CTDESACConfig,
    IQLConfig,
    MethodConfig,
    PlannerConfig,
    SpreadConfig,
    method_config,
    register,
)
from uavmarl.schema.run import RunConfig, TrainerConfig

_store = ConfigStore.instance()
_store.store(group="schema", name="env", node=EnvConfig)
_store.store(group="schema", name="trainer", node=TrainerConfig)
for _algorithm, _schema in list(METHODS.items()):
    register(_algorithm, _schema)

__all__ = ["CONFIG_DIR", "METHODS", "ActorConfig", "CTDESACConfig", "CriticConfig", "EnvConfig", "IQLConfig",
           "MethodConfig", "PlannerConfig", "RunConfig", "Schema", "SpreadConfig", "TrainerConfig", "build", "compose_file",
           "default_env_dict", "method_config", "register"]
