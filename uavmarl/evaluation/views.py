"""Views of the results table (:class:`uavmarl.evaluation.records.Records`) as pandas frames: the
numbers every printout, report section and figure of the evaluation shows.

The seed is the unit of every interval: each run is one value, its mean over its episodes
(:func:`per_run`), and a group's interval is over its runs (:func:`per_agent`;
none with one run); a curve over time (:func:`served`) is the mean over runs too. A CI
is the half-width of the 95 % Student-t interval (:func:`ci95`). Energies are battery
fractions in ``[0, 1]``, gains in %.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from uavmarl.evaluation.stats import mean_ci95

GROUP = ["env", "method"]


def ci95(values: pd.Series) -> float:
    """The half-width of the 95 % Student-t CI of the mean of ``values`` (NaNs left out): 0 for one
    value, NaN for none (:func:`uavmarl.evaluation.stats.mean_ci95`)."""
    return mean_ci95(values.tolist())[1]


def mean_pm(values, fmt: str = ".0f") -> str:
    """``mean ± half-width`` of the 95 % t-interval of ``values`` as text; the mean alone for one value."""
    m, h = mean_ci95(list(values))
    return f"{m:{fmt}}" if len(values) < 2 else f"{m:{fmt}} ± {h:{fmt}}"


def select(table: pd.DataFrame, *, policy: str = "trained", view: str = "real") -> pd.DataFrame:
    """The rows of ``policy`` on ``view`` (tables written before the ``policy`` column hold the
    trained policy alone)."""
    keep = table["view"] == view
    if "policy" in table:
        keep &= table["policy"] == policy
    return table[keep]


def agent_columns(table: pd.DataFrame, prefix: str = "return_agent") -> list[str]:
    """``prefix{m}`` columns of ``table`` in agent order; the last is the leader's (agent ``M - 1``)."""
    return sorted((c for c in table if c.startswith(prefix) and c.removeprefix(prefix).isdigit()),
                  key=lambda c: int(c.removeprefix(prefix)))


def per_run(episodes: pd.DataFrame, *, view: str = "real", policy: str = "trained") -> pd.DataFrame:
    """One row per run (``env``, ``method``, ``seed``, ``run``): the means over its episodes of
    ``policy`` on ``view``, in the order the runs appear."""
    rows = select(episodes, policy=policy, view=view).drop(columns=["episode", "learns"], errors="ignore")
    return rows.groupby([*GROUP, "seed", "run"], sort=False).mean(numeric_only=True).reset_index()


def _over_runs(values: pd.Series) -> float:
    """:func:`ci95` over runs; NaN for one run (no interval over seeds)."""
    return ci95(values) if values.notna().sum() > 1 else math.nan


def per_agent(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per group and agent ``m`` (index ``env``, ``method``, ``agent``): mean and ``ci95`` over the
    runs (each its mean over episodes) of the agent's ``return`` and of the ``qos`` of the UEs it
    serves (summed over UEs and steps)."""
    runs = per_run(episodes)
    long = pd.concat([runs[[*GROUP, f"return_agent{m}", f"qos_agent{m}"]].set_axis([*GROUP, "return", "qos"], axis=1)
                      .assign(agent=m) for m in range(len(agent_columns(runs)))], ignore_index=True)
    agg = long.dropna(subset=["return"]).groupby([*GROUP, "agent"])[["return", "qos"]].agg(["mean", _over_runs])
    return agg.rename(columns={"_over_runs": "ci95"}, level=1)


def served(steps: pd.DataFrame, *, policy: str = "trained") -> pd.DataFrame:
    """Per group and state ``t`` (index ``env``, ``method``, ``t``; ``t = 0..T`` up to the group's
    shortest episode): the mean over runs (each its mean over episodes, as ``steps`` holds it) of the
    UEs served by the agents (``agents``), by the non-agents (``nonagents``), by each agent
    (``agent{m}``) and of the agents' battery fraction (``energy``)."""
    rows = select(steps, policy=policy)
    shortest = rows.groupby([*GROUP, "run"], sort=False)["t"].max().groupby(GROUP, sort=False).min().rename("T")
    rows = rows.join(shortest, on=GROUP)
    rows = rows[rows["t"] <= rows["T"]]
    columns = {"served_by_agents": "agents", "served_by_nonagents": "nonagents", "energy": "energy"}
    columns.update({c: c.replace("served_", "") for c in agent_columns(rows, "served_agent")})
    return rows.groupby([*GROUP, "t"])[list(columns)].mean().rename(columns=columns)


def energy_gain_pct(trained: float, untrained: float) -> float:
    """``100 (trained / untrained - 1)``: how much more residual energy the trained policy keeps,
    in %; NaN when ``untrained`` is 0 or either is NaN."""
    if untrained == 0 or math.isnan(trained) or math.isnan(untrained):
        return math.nan
    return 100.0 * (trained / untrained - 1.0)


def energy(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per group (index ``env``, ``method``): the agents' mean residual battery fraction at the end
    (``*_final``) and over the episode (``*_mean``), trained and untrained (NaN for a method
    without learning), and the gains ``gain_final_pct``, ``gain_mean_pct``."""
    def means(policy: str) -> pd.DataFrame:
        return select(episodes, policy=policy).groupby(GROUP, sort=False)[["energy_final", "energy_mean"]].mean()

    trained = means("trained")
    untrained = means("untrained").reindex(trained.index) if "policy" in episodes else trained * np.nan
    out = pd.DataFrame({"trained_final": trained["energy_final"], "untrained_final": untrained["energy_final"],
                        "trained_mean": trained["energy_mean"], "untrained_mean": untrained["energy_mean"]})
    for kind in ("final", "mean"):
        out[f"gain_{kind}_pct"] = [energy_gain_pct(t, u) for t, u in zip(out[f"trained_{kind}"], out[f"untrained_{kind}"])]
    return out


def markdown(header: list[str], rows: list[list[str]]) -> list[str]:
    """A Markdown table's lines: the header, its rule, one line per row of cells."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in rows)]
