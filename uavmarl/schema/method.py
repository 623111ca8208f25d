"""Schema of the ``method`` node (``configs/method/*.yaml``): one dataclass per algorithm, the
fields of ``method.algorithm``'s class and no other. :data:`METHODS` maps each algorithm to it and is
the one registry of methods: each class names the :class:`uavmarl.methods.Method` it configures
(``method_class``, ``module:Class``, imported only when a method is built); :func:`register` adds one,
from a module of the user's that a method YAML names as ``module`` (:func:`ensure_registered`).
:func:`method_config` picks the class by ``algorithm`` and builds it.
"""
from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import os
import sys
from pathlib import Path
from typing import ClassVar

from uavmarl.schema.base import Schema, build, choice, number

# an Adam step above 1 moves each weight by more than 1: a tiny run's losses overflow float32 within
# two updates at lr 10; rewards scaled or a temperature above 1e6 overflow the squared TD errors
MAX_LR, MAX_SCALE = 1.0, 1e6
ACTIVATIONS = ("relu", "tanh", "elu")  # their modules: uavmarl.models.nets.ACTIVATIONS


def rate():
    return number(gt=0, le=MAX_LR)


def unit():
    return number(ge=0, le=1)


@dataclasses.dataclass(kw_only=True)
class NetConfig(Schema):
    """A network: ``depth`` hidden layers of ``num_cells`` units."""

    depth: int = number(ge=1)
    num_cells: int = number(ge=1)
    activation: str = choice(*ACTIVATIONS)
    init: str = choice("xavier", "default")


@dataclasses.dataclass(kw_only=True)
class ActorConfig(NetConfig):
    where = "method.actor"

    actor: str = choice("dnn", "commnet", "leader_commnet", "leader_broadcast")
    share_params: bool  # one set of weights for the agents of one kind (models/nets.py: build_actor_net)
    message_dim: int = number(ge=1, default=16)  # leader_broadcast: the length of the leader's message to the followers


@dataclasses.dataclass(kw_only=True)
class CriticConfig(NetConfig):
    """The centralised critic (uavmarl/models/critics.py; docs/model.md, "Critics")."""

    where = "method.critic"

    trunk: str = choice("shared", "per_agent", "joint_action", "dueling", "attention")
    # dueling only: what A_m reads (DuelingCritic): o_m | o_1..o_M through one trunk | o_1..o_M, one MLP per agent |
    # what agent m's actor reads | o_m and what m's actor heard from the others
    advantage: str = choice("own", "all", "all_per_agent", "actor", "heard")
    layer_norm: bool = False  # a LayerNorm after every hidden linear layer of the critic's MLPs
    residual: bool = False  # the hidden layers after the first as pre-norm residual layers, h + act(W LN(h))
    batch_renorm: bool = False  # a batch renormalisation (CrossQ's) after every hidden linear layer, in place of layer_norm
    heads: int = number(ge=1, default=4)  # attention only: attention heads; must divide num_cells

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.trunk != "dueling" and self.advantage in ("all_per_agent", "heard"):
            self.fail("advantage", f"{self.advantage!r} needs method.critic.trunk=dueling, got trunk={self.trunk!r}")
        if self.trunk == "attention" and self.num_cells % self.heads:
            self.fail("heads", f"must divide method.critic.num_cells={self.num_cells}, got {self.heads}")
        if self.trunk == "attention" and self.depth < 2:
            self.fail("depth", f"must be >= 2 for trunk=attention (an encoder layer and a head), got {self.depth}")
        if self.batch_renorm and (self.layer_norm or self.residual or self.trunk in ("attention", "joint_action")):
            self.fail("batch_renorm", "needs method.critic.layer_norm=false, residual=false and trunk dueling, shared or "
                                      f"per_agent, got layer_norm={self.layer_norm}, residual={self.residual}, trunk={self.trunk!r}")


@dataclasses.dataclass(kw_only=True)
class MethodConfig(Schema):
    """What every method has; ``random`` has nothing else."""

    where = "method"
    method_class: ClassVar[str] = "uavmarl.methods.base:Method"  # the Method it configures, module:Class

    name: str
    algorithm: str
    # a method defined outside uavmarl: the module (dotted, importable from the working directory) or
    # .py file that defines its classes and calls register(), imported before the node is checked
    module: str = ""
    label: str = ""  # what tables and figures call the method (empty: its name)
    color: str = ""  # its colour in figures, a matplotlib colour (empty: the next of the cycle)


@dataclasses.dataclass(kw_only=True)
class SpreadConfig(MethodConfig):
    method_class: ClassVar[str] = "uavmarl.methods.reference:ReferenceMethod"
    radius_m: float = number(ge=0)
    first_angle_deg: float
    level: int = number(ge=0)  # an index into env.altitude_levels_m (checked against the env by the trainer)


@dataclasses.dataclass(kw_only=True)
class PlannerConfig(MethodConfig):
    method_class: ClassVar[str] = "uavmarl.methods.reference:ReferenceMethod"
    max_sweeps: int = number(ge=1)


@dataclasses.dataclass(kw_only=True)
class OffPolicyConfig(MethodConfig):
    """What the replay-based learners share: the actor, the reward, the optimiser, the exploration
    and the target networks."""

    actor: ActorConfig
    reward: str = choice("team", "individual")
    reward_scale: float = number(gt=0, le=MAX_SCALE)
    lr: float = rate()
    max_grad_norm: float = number(gt=0)
    gamma: float = number(ge=0, lt=1)
    n_step: int = number(ge=1, le=40)  # rewards in a TD target before it bootstraps (docs/model.md, "Choices where the paper is silent")
    eps_init: float = unit()
    eps_end: float = unit()
    eps_anneal_fraction: float = unit()
    target_update: str = choice("hard", "soft")
    target_update_episodes: int = number(ge=1)
    tau: float = number(gt=0, le=1)
    reset_every: int = number(ge=0, default=0)  # gradient updates between resets of every network (0: never)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.eps_end > self.eps_init:  # epsilon is annealed from eps_init down to eps_end
            self.fail("eps_end", f"must be <= method.eps_init={self.eps_init}, got {self.eps_end}")


@dataclasses.dataclass(kw_only=True)
class IQLConfig(OffPolicyConfig):
    """Independent Q-learning (Comp1)."""

    method_class: ClassVar[str] = "uavmarl.methods.iql:IndependentQLearning"

    double_dqn: bool  # the TD target's next action chosen by the online network, valued by the target one
    dueling: bool  # each agent's network outputs a state value and advantages: Q = V + A - mean A


@dataclasses.dataclass(kw_only=True)
class CTDESACConfig(OffPolicyConfig):
    """The CTDE discrete-SAC actor-critic (Proposed, Comp2)."""

    method_class: ClassVar[str] = "uavmarl.methods.ctde:CTDEActorCritic"

    critic: CriticConfig
    actor_lr: float = rate()
    alpha_lr: float = rate()
    alpha_init: float = number(gt=0, le=MAX_SCALE)
    fixed_alpha: bool
    target_entropy_weight: float = unit()
    num_qvalue_nets: int = number(ge=1)
    actor_loss: str = choice("sac", "kl")
    value_target: str = choice("actor", "boltzmann")
    critic_loss: str = choice("l2", "smooth_l1")
    # CrossQ (Bhatt et al., 2024): no target critic; s and s' through the batch-renormalised critic in one forward
    crossq: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.crossq and not self.critic.batch_renorm:
            self.fail("crossq", "needs method.critic.batch_renorm=true (CrossQ's critic normalises s and s' together)")


METHODS: dict[str, type[MethodConfig]] = {
    "ctde_sac": CTDESACConfig, "iql": IQLConfig, "random": MethodConfig, "spread": SpreadConfig, "planner": PlannerConfig,
}


def register(algorithm: str, schema: type[MethodConfig]) -> None:
    """Add ``algorithm`` with its config class to :data:`METHODS` and to Hydra's ConfigStore as
    ``/schema/method/<algorithm>``, so that a YAML can name it (README, "Extending")."""
    from hydra.core.config_store import ConfigStore

    METHODS[algorithm] = schema
    ConfigStore.instance().store(group="schema/method", name=algorithm, node=schema)


def load_module(spec: str):
    """Import ``spec``: a ``.py`` file (relative to the working directory, imported under its stem, so
    that ``method_class = "<stem>:Class"`` finds it) or a dotted module importable from there."""
    if spec.endswith(".py"):
        path = Path(spec).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"{spec}: no such file")
        module_spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(module_spec)
        sys.modules[path.stem] = module
        module_spec.loader.exec_module(module)
        return module
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    return importlib.import_module(spec)


_LOADED: set[str] = set()  # the modules ensure_registered has imported in this process


def ensure_registered(node) -> None:
    """Import ``node.module`` (once per process) where one is named; ``ValueError`` naming
    ``method.module`` if it cannot be imported or ``node.algorithm`` is still not registered."""
    algorithm = node.get("algorithm") if hasattr(node, "get") else None
    module = node.get("module") if hasattr(node, "get") else None
    if not module:
        return
    if str(module) not in _LOADED:
        try:
            load_module(str(module))
        except Exception as err:  # the user's module: any error of its import is theirs to see
            MethodConfig.fail("module", f"cannot import {module!r}: {type(err).__name__}: {err}")
        _LOADED.add(str(module))
    if algorithm not in METHODS:
        MethodConfig.fail("module", f"{module!r} registers no algorithm {algorithm!r} (it should end with "
                                    f"uavmarl.schema.register({algorithm!r}, <its config class>))")


def method_config(node) -> MethodConfig:
    """The ``method`` node built as the class of its ``algorithm`` (after importing its ``module``,
    :func:`ensure_registered`); ``ValueError`` naming the field."""
    ensure_registered(node)
    algorithm = node.get("algorithm") if hasattr(node, "get") else None
    if not isinstance(algorithm, str) or algorithm not in METHODS:
        MethodConfig.fail("algorithm", f"must be one of {list(METHODS)}, got {algorithm!r}")
    return build(METHODS[algorithm], node, context=f" for method.algorithm={algorithm!r} (see configs/method/)")
