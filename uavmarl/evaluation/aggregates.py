"""Aggregate statistics over seeds from rliable (Agarwal et al., 2021, "Deep RL at the edge of the
statistical precipice"): the interquartile mean (IQM) and mean with stratified-bootstrap 95 % CIs,
performance profiles (the fraction of runs scoring above each threshold τ, with bootstrap CIs) and the
probability of improvement P(X > Y) of each method over each other.

A score is one number per run, e.g. the run's mean greedy return over the evaluation episodes; each
env is a suite of one task, so a method's scores are rliable's ``[runs, 1]`` matrix. The bootstrap
draws from numpy's global generator (rliable resamples with ``np.random.choice``); it is seeded with
``seed`` and restored afterwards, so that a report is reproducible and the caller's state untouched.
"""
from __future__ import annotations

import contextlib
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from rliable import library as rly
from rliable import metrics as rly_metrics
from rliable import plot_utils

from uavmarl.evaluation.plots_episode import DPI, save_png
from uavmarl.evaluation.style import legend_beside

REPS = 1000  # bootstrap replications (`scripts/results.py report --reps`)
N_TAUS = 51  # thresholds of a performance profile
PROFILE_SIZE = (7.0, 4.5)  # inches: 700 x 450 px
INTERVAL_ROW_IN, IMPROVEMENT_ROW_IN = 0.45, 0.45  # height per method / per pair, inches


@dataclass(frozen=True)
class Estimate:
    """A point estimate and its 95 % CI ``[low, high]``."""

    value: float
    low: float
    high: float


@dataclass
class Aggregates:
    """rliable's aggregates of one env's scores (``scores[method]`` holds one score per run)."""

    scores: dict[str, np.ndarray]
    iqm: dict[str, Estimate]
    mean: dict[str, Estimate]
    taus: np.ndarray  # [N_TAUS] thresholds of the profiles, score units
    profiles: dict[str, np.ndarray]  # [N_TAUS] fraction of runs scoring above each τ
    profile_cis: dict[str, np.ndarray]  # [2, N_TAUS] low and high 95 % bounds
    improvement: dict[tuple[str, str], Estimate]  # (X, Y) -> P(X > Y), X before Y in the method order


@contextlib.contextmanager
def _seeded_numpy(seed: int):
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


def _estimates(points: dict, intervals: dict) -> dict:
    return {k: Estimate(float(np.ravel(points[k])[0]), float(intervals[k][0][0]), float(intervals[k][1][0]))
            for k in points}


def aggregate(scores: dict[str, list[float]], *, reps: int = REPS, seed: int = 0) -> Aggregates:
    """IQM, mean, performance profiles and pairwise probabilities of improvement of ``scores``
    (method -> one score per run, in the order the methods should be shown), each with its
    stratified-bootstrap 95 % CI over ``reps`` resamples."""
    matrices = {m: np.asarray(v, dtype=float).reshape(-1, 1) for m, v in scores.items()}
    everything = np.concatenate(list(matrices.values()))
    margin = 0.05 * (np.ptp(everything) or 1.0)  # every profile starts at 1 and ends at 0
    taus = np.linspace(everything.min() - margin, everything.max() + margin, N_TAUS)
    with _seeded_numpy(seed):
        iqm = _estimates(*rly.get_interval_estimates(matrices, lambda x: np.array([rly_metrics.aggregate_iqm(x)]), reps=reps))
        mean = _estimates(*rly.get_interval_estimates(matrices, lambda x: np.array([rly_metrics.aggregate_mean(x)]), reps=reps))
        profiles, profile_cis = rly.create_performance_profile(matrices, taus, reps=reps)
        pairs = {pair: [matrices[pair[0]], matrices[pair[1]]] for pair in itertools.combinations(matrices, 2)}
        improvement = _estimates(*rly.get_interval_estimates(
            pairs, lambda x, y: np.array([rly_metrics.probability_of_improvement(x, y)]), reps=reps)) if pairs else {}
    return Aggregates({m: v.ravel() for m, v in matrices.items()}, iqm, mean, taus,
                      {m: np.asarray(p) for m, p in profiles.items()}, {m: np.asarray(c) for m, c in profile_cis.items()},
                      improvement)


def interval_figure(agg: Aggregates, path: Path, *, labels: dict[str, str], colors: dict[str, str], title: str,
                    score: str) -> Path:
    """IQM and mean of each method as a dot with its 95 % CI bar, one row per method, two panels."""
    methods = list(agg.scores)
    fig = Figure(figsize=(9.0, 1.4 + INTERVAL_ROW_IN * len(methods)), dpi=DPI, layout="constrained")
    for ax, (name, est) in zip(fig.subplots(1, 2, sharey=True), (("IQM", agg.iqm), ("mean", agg.mean))):
        for row, m in enumerate(methods):
            e = est[m]
            ax.plot([e.low, e.high], [row, row], lw=8, alpha=0.5, color=colors.get(m), solid_capstyle="butt")
            ax.plot([e.value], [row], "|", ms=16, mew=2, color="black")
        ax.set_yticks(range(len(methods)), [labels.get(m, m) for m in methods])
        ax.set_ylim(len(methods) - 0.5, -0.5)  # the first method on top
        ax.set_xlabel(score)
        ax.set_title(f"{name} with 95 % stratified-bootstrap CI", fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle(title, fontsize=11)
    return save_png(fig, path)


def profile_figure(agg: Aggregates, path: Path, *, labels: dict[str, str], colors: dict[str, str], title: str,
                   score: str) -> Path:
    """rliable's performance profiles: the fraction of runs scoring above τ, with 95 % CI bands."""
    fig = Figure(figsize=PROFILE_SIZE, dpi=DPI, layout="constrained")
    ax = fig.subplots()
    plot_utils.plot_performance_profiles(
        {labels.get(m, m): p for m, p in agg.profiles.items()}, agg.taus,
        performance_profile_cis={labels.get(m, m): c for m, c in agg.profile_cis.items()},
        colors={labels.get(m, m): colors.get(m, "tab:gray") for m in agg.profiles}, ax=ax,
        xlabel=f"{score} τ", ylabel="fraction of runs with score > τ", labelsize="medium", ticklabelsize="small")
    legend_beside(ax)
    ax.set_title(title, fontsize=10)
    return save_png(fig, path)


def improvement_figure(agg: Aggregates, path: Path, *, labels: dict[str, str], title: str) -> Path:
    """rliable's probability-of-improvement plot: P(X > Y) and its 95 % CI, one row per pair."""
    fig = Figure(figsize=(7.0, 1.4 + IMPROVEMENT_ROW_IN * len(agg.improvement)), dpi=DPI, layout="constrained")
    ax = fig.subplots()
    points = {f"{labels.get(x, x)};{labels.get(y, y)}": e.value for (x, y), e in agg.improvement.items()}
    intervals = {f"{labels.get(x, x)};{labels.get(y, y)}": (e.low, e.high) for (x, y), e in agg.improvement.items()}
    plot_utils.plot_probability_of_improvement(points, intervals, pair_separator=";", ax=ax, xticks=[0, 0.25, 0.5, 0.75, 1],
                                               left_ylabel="method X", right_ylabel="method Y",
                                               ylabel_x_coordinate=0.1, labelsize="medium", ticklabelsize="small")
    for each in fig.axes:  # rliable labels its bars with the methods, which the two y axes already name: no legend
        for handle in each.get_legend_handles_labels()[0]:
            handle.set_label("_nolegend_")
    ax.axvline(0.5, ls=":", color="gray")
    ax.set_xlim(0, 1)
    ax.set_title(title, fontsize=10)
    return save_png(fig, path)
