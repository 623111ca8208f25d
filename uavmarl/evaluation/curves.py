"""Learning-curve figures of a sweep, from each run's ``metrics.csv`` (the paper's Figs. 3-5 and 8).

Per env (``pomdp``, ``fomdp``), one PNG per quantity with one line per method: the mean over
seeds and its 95 % confidence band (Student t, :func:`uavmarl.evaluation.views.ci95`), pandas frames
of step by seed.

- ``<env>_return.png``, ``<env>_support_rate.png``, ``<env>_qos_total.png``, ``<env>_overlap.png``:
  two panels, the greedy evaluations (``eval/``, step 0 = the untrained policy) and the
  training episodes (``train/``, with exploration).
- ``<env>_return_per_agent_eval.png`` / ``_train.png``: one panel per agent, methods as lines.
- ``<env>_binned_<quantity>.png``: the training episodes averaged per 10 % of training (bars with
  95 % CI), like the paper's "average overlapping rate" figure. Each run's steps are cut into ten
  equal slices of its configured length (``trainer.episodes``), slice ``k`` holding the steps in
  ``(k/10, (k+1)/10]`` of it (step 0 and steps past the end go to the first and last slice); each
  run is averaged within each slice, and the slices are then averaged over seeds.

A method without learning (its runs' ``method.algorithm`` is random, spread or planner; see
:attr:`Run.learns`) is a dashed horizontal reference line at its mean over seeds and logged steps.

Seeds are aligned on the steps they all logged; if they share none (different lengths or
batch sizes), every step averages the seeds that logged it. Missing metrics are skipped and
described in ``notes``. Every function takes a list of :class:`Run` and an output directory
and returns :data:`Figures`, ``{env: {kind: path}}`` (kinds: the file name after ``<env>_``).
"""
from __future__ import annotations

import math
import re
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from uavmarl.evaluation.plots_episode import DPI, save_png
from uavmarl.evaluation.runs import Run
from uavmarl.evaluation.shown import colour_of, label_of
from uavmarl.evaluation.style import legend_beside
from uavmarl.evaluation.views import ci95

FIGSIZE = (11.0, 4.5)  # inches: 1100 x 450 px, two panels
GRID_FIGSIZE = (11.0, 7.0)  # 1100 x 700 px, one panel per agent
BAR_FIGSIZE = (11.0, 4.5)
N_BINS = 10

ENVS = ("pomdp", "fomdp")
ENV_LABELS = {"pomdp": "POMDP (partial observation)", "fomdp": "FOMDP (full observation)"}
METHODS = ("proposed", "proposed_tuned", "proposed_own", "proposed_shared", "comp1", "comp1_individual", "comp1_double", "comp1_dueling",
           "comp1_tuned", "comp2", "comp2_tuned", "comp2_own", "ctde_dnn", "random", "spread", "formation", "planner")


QUANTITIES = {
    "return": "episode return (reward summed over agents and steps)",
    "support_rate": "support rate τ (fraction of UEs served)",
    "qos_total": "total QoS per step (summed over UEs)",
    "overlap": "overlap ratio ω (mean over steps)",
}
SHORT = {"return": "Return", "support_rate": "Support rate τ", "qos_total": "Total QoS", "overlap": "Overlap ω"}
SOURCES = {"eval": "greedy evaluation (step 0 = untrained)", "train": "training episodes (ε-greedy exploration)"}
X_LABEL = "training episodes"
Figures = dict[str, dict[str, Path]]  # env -> kind -> PNG file


@dataclass
class Curve:
    steps: list[int]
    mean: list[float]
    ci: list[float]
    n: int  # seeds with this metric
    note: str | None = None


def seed_curve(runs: list[Run], name: str) -> Curve | None:
    """Mean and 95 % CI half-width over ``runs`` (seeds) of metric ``name`` at each step the
    seeds share; ``None`` if no run logged it."""
    seeds = pd.DataFrame({i: pd.Series(r.metrics[name], dtype=float) for i, r in enumerate(runs) if r.metrics.get(name)})
    if seeds.empty:
        return None
    seeds = seeds.sort_index()  # index: step, one column per seed
    common = seeds.index[seeds.notna().all(axis=1)]
    note = None
    if len(common):
        if len(common) < len(seeds):
            note = (f"{name}: seeds logged different steps; aligned on the {len(common)} steps all "
                    f"{seeds.shape[1]} share (to episode {common[-1]}; {len(seeds) - len(common)} more left out)")
        seeds = seeds.loc[common]
    else:
        note = f"{name}: seeds share no step; each step averages the seeds that logged it"
    ci = seeds.apply(ci95, axis=1)
    return Curve([int(s) for s in seeds.index], seeds.mean(axis=1).tolist(), ci.tolist(), seeds.shape[1], note)


def slice_index(step, total: int, n_bins: int = N_BINS):
    """Slice of step ``step`` (an int or an array of them) in a run of ``total`` episodes: ``k`` for
    steps in ``(k total/n, (k+1) total/n]``, clamped to ``[0, n-1]``."""
    return np.clip(-(-n_bins * np.asarray(step) // total) - 1, 0, n_bins - 1)  # ceil(n step / total) - 1


def bin_tenths(run: Run, name: str, total: int | None = None, n_bins: int = N_BINS) -> list[float]:
    """``run``'s metric ``name`` averaged within each of ``n_bins`` equal slices of its
    ``total`` episodes (default: its configured ``trainer.episodes``, else its last step);
    NaN for a slice without values."""
    series = pd.Series(run.metrics.get(name, {}), dtype=float).dropna()
    total = total or run.episodes or int(series.index.max() if len(series) else 0)
    if series.empty or total <= 0:
        return [math.nan] * n_bins
    means = series.groupby(slice_index(series.index.to_numpy(), total, n_bins)).mean()
    return means.reindex(range(n_bins)).tolist()


def binned_curve(runs: list[Run], name: str, n_bins: int = N_BINS) -> tuple[list[float], list[float], int]:
    """Per slice, the mean over seeds of each seed's slice average, and its 95 % CI; seeds count."""
    per_run = pd.DataFrame([bin_tenths(r, name, n_bins=n_bins) for r in runs if r.metrics.get(name)], columns=range(n_bins))
    return per_run.mean().tolist(), per_run.apply(ci95).tolist(), len(per_run)


# ---------------------------------------------------------------- grouping


def by_env_method(runs: list[Run]) -> dict[str, dict[str, list[Run]]]:
    """``env -> method -> runs``, envs and methods in the paper's order (others after)."""
    groups: dict[str, dict[str, list[Run]]] = defaultdict(lambda: defaultdict(list))
    for r in runs:
        groups[r.env][r.method].append(r)
    return {e: {m: sorted(groups[e][m], key=lambda r: r.seed) for m in method_order(groups[e])} for e in env_order(groups)}


def env_order(envs) -> list[str]:
    return sorted(envs, key=lambda e: (ENVS.index(e) if e in ENVS else len(ENVS), e))


def method_order(methods) -> list[str]:
    """``methods`` once each, in the paper's order (:data:`METHODS`), then the others by name."""
    return sorted(set(methods), key=lambda m: (METHODS.index(m) if m in METHODS else len(METHODS), m))


def _label(method: str, n: int) -> str:
    return f"{label_of(method)} ({n} seed{'s' if n != 1 else ''})"


def _n_agents(groups: dict[str, list[Run]]) -> int:
    ids = [int(m.group(1)) for runs in groups.values() for r in runs for n in r.metrics
           if (m := re.fullmatch(r"(?:eval|train)/return_agent(\d+)", n))]
    return max(ids) + 1 if ids else 0


def reference_level(runs: list[Run], name: str) -> float:
    """The mean of metric ``name`` over every logged step of ``runs`` (NaN if none logged it)."""
    values = pd.Series([v for r in runs for v in r.metrics.get(name, {}).values()], dtype=float).dropna()
    return float(values.mean()) if len(values) else math.nan


def _reference_line(ax, method: str, runs: list[Run], name: str) -> bool:
    """A method without learning as a dashed horizontal line at its mean; False if it has no ``name``.
    Its greedy and its training episodes are the same policy, so a panel of ``train/`` takes its
    ``eval/`` level where it logged only that, and the other way round: the line is in every panel."""
    source, _, quantity = name.partition("/")
    other = f"{'eval' if source == 'train' else 'train'}/{quantity}"
    name = name if not math.isnan(reference_level(runs, name)) else other
    level = reference_level(runs, name)
    if math.isnan(level):
        return False
    n = sum(1 for r in runs if r.metrics.get(name))
    ax.axhline(level, color=colour_of(method), ls="--", lw=1.5, label=f"{_label(method, n)}, mean {level:.3g}")
    return True


def plot_lines(ax, groups: dict[str, list[Run]], name: str, env: str, notes: list[str], legend: bool = True) -> bool:
    """One line + CI band per learning method of ``name``, a reference line per method without
    learning; False if no method has it."""
    drawn = False
    for method, runs in groups.items():
        if not all(r.learns for r in runs) and _reference_line(ax, method, runs, name):
            drawn = True
            continue
        c = seed_curve(runs, name)
        if c is None:
            notes.append(f"{env}/{method}: no {name} in any of its {len(runs)} run(s); left out")
            continue
        if c.note:
            notes.append(f"{env}/{method}: {c.note}")
        lo = [m - h for m, h in zip(c.mean, c.ci)]
        hi = [m + h for m, h in zip(c.mean, c.ci)]
        ax.plot(c.steps, c.mean, color=colour_of(method), label=_label(method, c.n), marker="." if len(c.steps) < 30 else None)
        ax.fill_between(c.steps, lo, hi, color=colour_of(method), alpha=0.2, linewidth=0)
        drawn = True
    if not drawn:
        ax.text(0.5, 0.5, f"no {name} logged", ha="center", va="center", transform=ax.transAxes)
    elif legend:
        legend_beside(ax)
    ax.grid(alpha=0.3)
    return drawn


# ---------------------------------------------------------------- figures


def quantity_figures(runs: list[Run], out_dir: Path, quantities=tuple(QUANTITIES), notes: list[str] | None = None) -> Figures:
    """Per env and quantity, ``<env>_<quantity>.png``: greedy-evaluation and training panels."""
    notes = [] if notes is None else notes
    out: Figures = {}
    for env, groups in by_env_method(runs).items():
        for q in quantities:
            fig = Figure(figsize=FIGSIZE, dpi=DPI, layout="constrained")
            axes = fig.subplots(1, len(SOURCES), sharey=True)
            drawn = False
            for ax, (src, src_label) in zip(axes, SOURCES.items()):
                drawn |= plot_lines(ax, groups, f"{src}/{q}", env, notes)
                ax.set_title(src_label, fontsize=10)
                ax.set_xlabel(X_LABEL)
            axes[0].set_ylabel(SHORT[q] if q in SHORT else q)
            fig.suptitle(f"{ENV_LABELS.get(env, env)}: {QUANTITIES.get(q, q)}; mean and 95 % CI over seeds")
            if drawn:
                out.setdefault(env, {})[q] = save_png(fig, Path(out_dir) / f"{env}_{q}.png")
            else:
                notes.append(f"{env}: no {q} logged by any run; figure skipped")
    return out


def per_agent_figures(runs: list[Run], out_dir: Path, sources=tuple(SOURCES), notes: list[str] | None = None) -> Figures:
    """Per env and source, ``<env>_return_per_agent_<source>.png``: one panel per agent ``b_{m+1}``."""
    notes = [] if notes is None else notes
    out: Figures = {}
    for env, groups in by_env_method(runs).items():
        n = _n_agents(groups)
        if n == 0:
            notes.append(f"{env}: no per-agent return (return_agent*) logged; per-agent figures skipped")
            continue
        for src in sources:
            ncols = math.ceil(math.sqrt(n))
            nrows = math.ceil(n / ncols)
            fig = Figure(figsize=GRID_FIGSIZE, dpi=DPI, layout="constrained")
            axes = fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False).ravel()
            drawn = False
            for m in range(n):
                ax = axes[m]
                drawn |= plot_lines(ax, groups, f"{src}/return_agent{m}", env, notes, legend=m == 0)
                leader = " (Proposed's CommNet leader)" if m == n - 1 else ""
                ax.set_title(f"agent b{m + 1}{leader}", fontsize=10)
                if m % ncols == 0:
                    ax.set_ylabel("episode return of the agent")
                if m + ncols >= n:  # the lowest panel of its column
                    ax.set_xlabel(X_LABEL)
                    ax.xaxis.set_tick_params(labelbottom=True)
            for ax in axes[n:]:
                ax.set_visible(False)
            fig.suptitle(f"{ENV_LABELS.get(env, env)}: each agent's return, {SOURCES[src]}; mean and 95 % CI over seeds")
            if drawn:
                out.setdefault(env, {})[f"return_per_agent_{src}"] = save_png(fig, Path(out_dir) / f"{env}_return_per_agent_{src}.png")
    return out


def binned_figures(runs: list[Run], out_dir: Path, quantities=tuple(QUANTITIES), source: str = "train",
                   notes: list[str] | None = None) -> Figures:
    """Per env and quantity, ``<env>_binned_<quantity>.png``: ``source`` metrics averaged per
    10 % of training, one bar (with 95 % CI) per method and slice."""
    notes = [] if notes is None else notes
    out: Figures = {}
    for env, groups in by_env_method(runs).items():
        for q in quantities:
            name = f"{source}/{q}"
            learners = {m: rs for m, rs in groups.items() if all(r.learns for r in rs)}
            data = {m: binned_curve(rs, name) for m, rs in learners.items()}
            data = {m: d for m, d in data.items() if d[2] > 0}
            fig = Figure(figsize=BAR_FIGSIZE, dpi=DPI, layout="constrained")
            ax = fig.subplots()
            references = [_reference_line(ax, m, rs, name) for m, rs in groups.items() if m not in learners]
            if not data and not any(references):
                notes.append(f"{env}: no {name} logged by any run; binned figure skipped")
                continue
            width = 0.8 / max(len(data), 1)
            blank = []
            for i, (m, (mean, ci, n)) in enumerate(data.items()):
                xs = [k - 0.4 + width * (i + 0.5) for k in range(N_BINS)]
                ax.bar(xs, mean, width, yerr=ci, capsize=2, color=colour_of(m), label=_label(m, n), alpha=0.85)
                if any(math.isnan(v) for v in mean):
                    blank.append(label_of(m))
            if blank:
                notes.append(f"{env}: {name}: some 10 % slices of training hold no logged step for "
                             f"{', '.join(blank)} (left blank: a run of fewer than 10 iterations, or a partial run)")
            ax.set_xticks(range(N_BINS), [f"{10 * k}–{10 * (k + 1)} %" for k in range(N_BINS)], fontsize=8)
            ax.set_xlabel("slice of training (share of trainer.episodes)")
            ax.set_ylabel(SHORT.get(q, q))
            ax.grid(axis="y", alpha=0.3)
            legend_beside(ax)
            ax.set_title(f"{ENV_LABELS.get(env, env)}: {QUANTITIES.get(q, q)}, averaged per 10 % of training\n"
                         f"{SOURCES.get(source, source)}; mean and 95 % CI over seeds", fontsize=10)
            out.setdefault(env, {})[f"binned_{q}"] = save_png(fig, Path(out_dir) / f"{env}_binned_{q}.png")
    return out


def learning_curve_figures(runs: list[Run], out_dir: Path, notes: list[str] | None = None) -> Figures:
    """Every learning-curve figure of ``runs`` into ``out_dir``: quantities, per agent, binned."""
    notes = [] if notes is None else notes
    usable = [r for r in runs if r.metrics]
    for r in runs:
        if not r.metrics:
            notes.append(f"{r.path}: no readable metrics; not in the learning curves")
    for env, groups in by_env_method(usable).items():
        for method, rs in groups.items():
            if len(rs) == 1:
                notes.append(f"{env}/{method}: one seed only, so no confidence band (CI 0)")
    out = quantity_figures(usable, out_dir, notes=notes)
    for part in (per_agent_figures(usable, out_dir, notes=notes), binned_figures(usable, out_dir, notes=notes)):
        for env, figs in part.items():
            out.setdefault(env, {}).update(figs)
    return out
