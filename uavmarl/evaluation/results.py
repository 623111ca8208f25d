"""Typed results of the greedy evaluation (:func:`uavmarl.evaluation.evaluate.evaluate_runs`).

Runs are grouped by env and method (``cfg.env.name``, ``cfg.method.name``); a group pools the
evaluation episodes of its runs. Energies are battery fractions in ``[0, 1]``, gains in %, UE
counts are means over episodes, ``t`` counts states (``t = 0`` after reset, ``T`` steps).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uavmarl.evaluation.runs import mean_ci95

# the figures of a group, in the report's order: kind -> what it shows
FIGURE_KINDS = {
    "served": "UEs served per time step by each agent and by the non-agents (paper Fig. 6)",
    "energy": "agents' residual energy over the episode, trained vs untrained (paper Fig. 9)",
    "per_agent": "each agent's return and served QoS (paper Figs. 4 and 7)",
    "map": "UAV-BS positions and coverage at t = 0, 5, … (paper Fig. 10)",
    "altitude": "agents' altitude over time (paper Fig. 11)",
    "episode_gif": "animation of the same episode (GIF)",
}


@dataclass(frozen=True)
class Stat:
    """A mean and the half-width of its 95 % Student-t CI (0 for one value, NaN for none)."""

    mean: float
    ci: float

    @classmethod
    def of(cls, values) -> Stat:
        return cls(*mean_ci95([float(v) for v in values]))


@dataclass
class TableIV:
    """The paper's Table IV: UEs served by agents / by non-agents at the states ``t`` (``[len(t)]``
    each); ``total_*`` are the means over episodes and every state ``t = 0..T``."""

    t: list[int]
    agents: list[float]
    nonagents: list[float]
    total_agents: float
    total_nonagents: float


@dataclass
class EnergyGain:
    """Agents' mean residual battery fraction at ``t = T`` (``*_final``) and averaged over
    ``t = 1..T`` (``*_mean``), trained vs the same network before training; gains
    ``100 (trained / untrained - 1)`` in % (``None`` when untrained is 0)."""

    trained_final: float
    untrained_final: float
    gain_final_pct: float | None
    trained_mean: float
    untrained_mean: float
    gain_mean_pct: float | None


@dataclass
class GroupResult:
    """The evaluation of one env and method. A group with no evaluated run keeps only
    ``env``, ``method`` and ``skipped``."""

    env: str
    method: str
    learns: bool = True  # False for a method without learning (random, spread, planner): no untrained baseline
    runs: list[str] = field(default_factory=list)  # evaluated run paths, as given
    skipped: list[tuple[str, str]] = field(default_factory=list)  # (path, reason)
    metrics: dict[str, Stat] = field(default_factory=dict)  # METRICS over the episodes of all runs pooled
    per_run: dict[str, list[float]] = field(default_factory=dict)  # METRICS: each run's mean over its episodes
    table_iv: TableIV | None = None
    per_agent_return: list[Stat] = field(default_factory=list)  # [M] episode return of each agent
    per_agent_qos: list[Stat] = field(default_factory=list)  # [M] QoS each agent serves, summed over UEs and steps
    energy: EnergyGain | None = None  # None for methods without learning
    energy_curve: list[float] = field(default_factory=list)  # [T+1] mean battery fraction at t = 0..T
    energy_curve_untrained: list[float] | None = None  # [T+1], the network before training
    figures: dict[str, Path] = field(default_factory=dict)  # FIGURE_KINDS -> file

    @property
    def key(self) -> str:
        return f"{self.env}/{self.method}"


@dataclass
class Evaluation:
    """Every group of an evaluation, in the order their first run was given."""

    groups: list[GroupResult] = field(default_factory=list)

    def group(self, env: str, method: str) -> GroupResult:
        """The group of ``env``/``method``, added (empty) if there is none yet."""
        for g in self.groups:
            if (g.env, g.method) == (env, method):
                return g
        self.groups.append(GroupResult(env, method))
        return self.groups[-1]

    @property
    def evaluated(self) -> list[GroupResult]:
        return [g for g in self.groups if g.runs]

    def to_json(self) -> dict[str, Any]:
        """``{"groups": {"<env>/<method>": fields}}`` with paths as strings, tuples as lists and
        non-finite floats as ``None`` (strict JSON)."""
        return {"groups": {g.key: _jsonable(dataclasses.asdict(g)) for g in self.groups}}


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
