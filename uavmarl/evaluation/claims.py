"""The paper's orderings between the learning methods (:data:`uavmarl.evaluation.paper.CLAIMS`)
tested on an evaluation's per-run values (:func:`uavmarl.evaluation.views.per_run`): each run (seed)
is one value, and a claim is judged on the difference X − Y with its 95 % Welch interval over the runs.

A claim "X > Y" is ``shown`` when the interval lies above 0, ``reversed`` when below, and ``not
separated`` otherwise. A claim "X ≈ Y" is ``level`` only when the whole interval lies within the
equivalence bound of its metric (:data:`EQUIVALENCE`: ± 20 in return), ``not level`` when it
excludes 0, and ``not separated`` otherwise (a metric without a bound is never ``level``). With
fewer than two runs of either method there is no interval: ``not tested``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rliable import metrics as rly_metrics

from uavmarl.evaluation.paper import Claim
from uavmarl.evaluation.runs import Stat
from uavmarl.evaluation.stats import welch_ci95

MIN_RUNS = 2  # runs of each method for a t-CI
EQUIVALENCE = {"return": 20.0}  # the bound within which "X ≈ Y" is level (also tables.GAP)


@dataclass(frozen=True)
class Verdict:
    """A claim against this evaluation: each method's mean ± t-CI over ``runs`` runs, the
    probability of improvement P(higher > lower) over the pairs of runs (ties count one half),
    ``diff`` the difference higher − lower with its Welch half-width, and the ``outcome`` (module
    docstring)."""

    claim: Claim
    higher: Stat
    lower: Stat
    runs: tuple[int, int]
    p_higher: float
    diff: Stat
    outcome: str


def judge(claim: Claim, higher: list[float], lower: list[float]) -> Verdict:
    """The verdict on ``claim`` from the per-run values of its ``higher`` and ``lower`` method."""
    x, y = Stat.of(higher), Stat.of(lower)
    runs = (len(higher), len(lower))
    p = float(rly_metrics.probability_of_improvement(np.reshape(higher, (-1, 1)), np.reshape(lower, (-1, 1))))
    d = Stat(*welch_ci95(higher, lower))
    bound = EQUIVALENCE.get(claim.metric)
    if min(runs) < MIN_RUNS:
        outcome = "not tested"
    elif claim.relation == ">":
        outcome = "shown" if d.mean - d.ci > 0 else "reversed" if d.mean + d.ci < 0 else "not separated"
    elif bound is not None and abs(d.mean) + d.ci < bound:
        outcome = f"level (within ± {bound:.0f})"
    else:
        outcome = "not level" if abs(d.mean) > d.ci else "not separated"
    return Verdict(claim, x, y, runs, p, d, outcome)

