"""Methods: Proposed and Comp2 (CTDE actor-critic), Comp1 (independent Q-learning), Random,
and the reference policies Spread (a fixed formation) and Planner (one-step lookahead)."""
from uavmarl.methods.base import Method, expand_done_to_agents
from uavmarl.methods.ctde import CTDEActorCritic
from uavmarl.methods.iql import IndependentQLearning
from uavmarl.methods.reference import ReferenceMethod

ALGORITHMS = {
    "ctde_sac": CTDEActorCritic, "iql": IndependentQLearning, "random": Method,
    "spread": ReferenceMethod, "planner": ReferenceMethod,
}


def build_method(cfg, env, **kwargs) -> Method:
    """The method named by ``cfg.algorithm`` (the ``method`` config node), built for ``env``."""
    if cfg.algorithm not in ALGORITHMS:
        raise ValueError(f"method.algorithm must be one of {sorted(ALGORITHMS)}, got {cfg.algorithm!r}")
    return ALGORITHMS[cfg.algorithm](cfg, env, **kwargs)


__all__ = ["ALGORITHMS", "Method", "build_method", "expand_done_to_agents"]
