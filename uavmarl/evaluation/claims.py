"""The paper's orderings between the learning methods (:data:`uavmarl.evaluation.paper.CLAIMS`)
tested on an evaluation's per-run values (:func:`uavmarl.evaluation.views.per_run`): each run (seed) is one value, a method's 95 % Student-t
CI is over its runs, and two methods are separated when their CIs do not overlap.

A claim "X > Y" is ``shown`` when X's CI lies wholly above Y's, ``reversed`` when wholly below,
and ``not separated`` when they overlap; a claim "X ≈ Y" is ``level`` when they overlap and ``not
level`` otherwise. With fewer than two runs of either method there is no CI: ``not tested``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from rliable import metrics as rly_metrics

from uavmarl.evaluation.paper import Claim
from uavmarl.evaluation.runs import Stat

MIN_RUNS = 2  # runs of each method for a t-CI


@dataclass(frozen=True)
class Verdict:
    """A claim against this evaluation: each method's mean ± t-CI over ``runs`` runs, the
    probability of improvement P(higher > lower) over the pairs of runs (ties count one half)
    and the ``outcome`` (module docstring)."""

    claim: Claim
    higher: Stat
    lower: Stat
    runs: tuple[int, int]
    p_higher: float
    outcome: str


def judge(claim: Claim, higher: list[float], lower: list[float]) -> Verdict:
    """The verdict on ``claim`` from the per-run values of its ``higher`` and ``lower`` method."""
    x, y = Stat.of(higher), Stat.of(lower)
    runs = (len(higher), len(lower))
    p = float(rly_metrics.probability_of_improvement(np.reshape(higher, (-1, 1)), np.reshape(lower, (-1, 1))))
    if min(runs) < MIN_RUNS:
        outcome = "not tested"
    elif x.mean - x.ci > y.mean + y.ci:
        outcome = "shown" if claim.relation == ">" else "not level"
    elif y.mean - y.ci > x.mean + x.ci:
        outcome = "reversed" if claim.relation == ">" else "not level"
    else:
        outcome = "not separated" if claim.relation == ">" else "level"
    return Verdict(claim, x, y, runs, p, outcome)


def verdicts(runs: pd.DataFrame, claims: tuple[Claim, ...]) -> list[Verdict]:
    """The verdict on each claim whose env and two methods ``runs`` (one row per run: ``env``,
    ``method`` and the metrics) holds, in ``claims``' order; a claim on a metric ``runs`` lacks is
    left out."""
    out = []
    for c in claims:
        if c.metric not in runs:
            continue
        a, b = (runs[(runs["env"] == c.env) & (runs["method"] == m)][c.metric].dropna().tolist() for m in (c.higher, c.lower))
        if a and b:
            out.append(judge(c, a, b))
    return out
