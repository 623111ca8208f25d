"""Learners side by side at equal frames and at equal wall time (docs/results.md): this project's
trainer and BenchMARL's algorithms, from results folders (each run's ``episodes.csv``,
``metrics.csv`` and ``config.yaml``).

Per run: the frames it trained (``trainer.episodes`` × ``env.episode_steps``), its training
seconds (the last ``time/train_s``; for a run logged before that metric, the sum over iterations
of frames / ``time/fps``), frames per second (their ratio), its test return (the mean over the
test worlds) and its greedy-evaluation curve ``eval/return`` (on the worlds its trainer evaluates
on, not the test worlds) against frames and against training seconds. The seed is the unit:
means ± 95 % t-CI over seeds. "At equal wall time" is each run's last ``eval/return`` logged at or
before the shortest method's median training time. Runs must share a machine and threads for
the minutes to compare (docs/benchmarks.md says which).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from uavmarl.evaluation.curves import colour_of, label_of, method_order
from uavmarl.evaluation.plots_episode import DPI, save_png
from uavmarl.evaluation.runs import Run, load_run, mean_ci95
from uavmarl.evaluation.views import markdown, mean_pm, per_run

GRID = 60  # points of a mean curve


def clock(run: Run, steps_per_episode: int) -> dict[int, float]:
    """Training seconds at each logged step (episodes) of ``run``: ``time/train_s``, else the running
    sum of each iteration's frames over its ``time/fps``."""
    if run.metrics.get("time/train_s"):
        return dict(sorted(run.metrics["time/train_s"].items()))
    out, total, last = {}, 0.0, 0
    for step, fps in sorted(run.metrics.get("time/fps", {}).items()):
        total += (step - last) * steps_per_episode / fps
        out[step], last = total, step
    return out


def runs_table(folders: tuple[Path, ...], episodes: pd.DataFrame) -> pd.DataFrame:
    """One row per run of a learning method in ``episodes`` (``tables.load`` of ``folders``; the
    references, which do not train, left out): ``method``, ``seed``, ``run``, ``frames``, ``seconds``,
    ``fps``, ``test`` (return) and ``curve`` (``[(frames, seconds, eval return)]``)."""
    tests = per_run(episodes).set_index("run")
    rows = []
    for folder in map(Path, folders):
        for run_dir in sorted(p.parent for p in folder.glob("*/episodes.csv")):
            name = f"{folder.name}/{run_dir.name}" if len(folders) > 1 else run_dir.name  # tables.load's run names
            if name not in tests.index:
                continue
            run, cfg = load_run(run_dir, require_metrics=False), OmegaConf.load(run_dir / "config.yaml")
            if not run.learns:
                continue
            T = int(cfg.env.episode_steps)
            time_at = clock(run, T)
            seconds = max(time_at.values(), default=math.nan)
            # step 0: the untrained policy, before any training second
            curve = [(s * T, time_at.get(s, 0.0 if s == 0 else math.nan), r)
                     for s, r in sorted(run.metrics.get("eval/return", {}).items())]
            frames = int(cfg.trainer.episodes) * T
            rows.append(dict(method=tests.loc[name, "method"], seed=int(tests.loc[name, "seed"]), run=name, frames=frames,
                             seconds=seconds, fps=frames / seconds if seconds > 0 else math.nan,
                             test=float(tests.loc[name, "return"]), curve=curve))
    return pd.DataFrame(rows, columns=["method", "seed", "run", "frames", "seconds", "fps", "test", "curve"])


def at_time(curve: list[tuple], seconds: float) -> float:
    """The last evaluation return of ``curve`` logged at or before ``seconds`` of training (NaN if none)."""
    before = [r for _, s, r in curve if s <= seconds]
    return before[-1] if before else math.nan


def render(runs: pd.DataFrame) -> str:
    """The side-by-side table as Markdown: per method, seeds, frames, training minutes, frames/s,
    the test return, and the evaluation return at the shortest method's median training time."""
    if runs.empty:
        return "(no run with a results table: nothing to compare)\n"
    methods = method_order(runs["method"])
    equal = min(runs[runs["method"] == m]["seconds"].median() for m in methods)
    rows = []
    for m in methods:
        r = runs[runs["method"] == m]
        minutes = r["seconds"] / 60
        rows.append([label_of(m), str(len(r)), f"{r['frames'].median():,.0f}",
                     f"{minutes.median():.1f} ({minutes.min():.1f}–{minutes.max():.1f})", f"{r['fps'].median():,.0f}",
                     mean_pm(r["test"]), mean_pm([at_time(c, equal) for c in r["curve"]])])
    head = ["method", "seeds", "frames", "training minutes, median (range)", "frames/s", "return on the test worlds",
            f"evaluation return at {equal / 60:.1f} min"]
    return "\n".join(markdown(head, rows)) + "\n"


def _mean_curve(curves: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeds' curves ``[(x, y)]`` interpolated on a common grid up to the shortest: x, mean, 95 % half-width."""
    end = min(c[-1, 0] for c in curves)
    x = np.linspace(min(c[0, 0] for c in curves), end, GRID)
    ys = np.stack([np.interp(x, c[:, 0], c[:, 1]) for c in curves])
    stats = np.array([mean_ci95(col.tolist()) for col in ys.T])
    return x, stats[:, 0], stats[:, 1]


def figure(runs: pd.DataFrame, path: Path) -> Path:
    """Two panels, the evaluation return against frames (millions) and against training minutes:
    per method the mean over seeds with its 95 % band, and its test return (mean ± CI) at the end."""
    fig = Figure(figsize=(11.0, 4.5), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    for m in method_order(runs["method"]):
        r = runs[runs["method"] == m]
        for ax, col, scale in ((axes[0], 0, 1e6), (axes[1], 1, 60.0)):
            curves = [np.array([(p[col] / scale, p[2]) for p in c if p[col] == p[col]]) for c in r["curve"]]
            curves = [c for c in curves if len(c) > 1]
            if not curves:
                continue
            x, mean, half = _mean_curve(curves)
            ax.plot(x, mean, color=colour_of(m), label=f"{label_of(m)} ({len(curves)} seeds)")
            ax.fill_between(x, mean - np.nan_to_num(half), mean + np.nan_to_num(half), color=colour_of(m), alpha=0.2, lw=0)
            end = (r["frames"] if col == 0 else r["seconds"]).median() / scale
            test = r["test"].tolist()
            at_end, half_end = mean_ci95(test)
            ax.errorbar([end], [at_end], yerr=[np.nan_to_num(half_end)], fmt="o", color=colour_of(m), capsize=3)
    axes[0].set_xlabel("frames (millions)")
    axes[1].set_xlabel("training minutes (evaluations left out)")
    axes[0].set_ylabel("greedy team return")
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Evaluation return during training (lines, 95 % band over seeds); return on the test worlds at the end (dots)")
    return save_png(fig, path)

