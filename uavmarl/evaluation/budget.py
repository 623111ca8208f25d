"""Learners side by side at equal frames and at equal wall time (docs/results.md): this project's
trainer and BenchMARL's algorithms, from results folders (each run's ``episodes.csv``,
``metrics.csv`` and ``config.yaml``).

Per run: the frames it trained (``trainer.episodes`` × ``env.episode_steps``; for a run with a time
budget alone, the episodes it logged), its training seconds (the last ``time/train_s``; for a run
logged before that metric, the sum over iterations of frames / ``time/fps``), frames per second
(their ratio), its test return (the mean over the test worlds) and its greedy-evaluation curve
``eval/return`` (on the worlds its trainer evaluates on, not the test worlds) against frames and
against training seconds. The seed is the unit: means ± 95 % t-CI over seeds. "At equal wall time" is each run's last ``eval/return`` logged at or
before the shortest method's median training time, and at :data:`REFERENCE`'s. Every other method
is set against :data:`REFERENCE` by the difference of the seeds' means with its Welch 95 % interval
(seeds of different methods are not paired). Runs must share a machine and threads for the
minutes to compare (docs/benchmarks.md says which).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from uavmarl.evaluation import tables
from uavmarl.evaluation.claims import judge
from uavmarl.evaluation.curves import method_order
from uavmarl.evaluation.paper import Claim
from uavmarl.evaluation.plots_episode import DPI, save_png
from uavmarl.evaluation.runs import Run, load_run
from uavmarl.evaluation.shown import colour_of, label_of
from uavmarl.evaluation.stats import columns_ci95, mean_ci95
from uavmarl.evaluation.style import legend_beside
from uavmarl.evaluation.views import markdown, mean_pm, per_run
from uavmarl.run_dir import results_files

GRID = 60  # points of a mean curve
REFERENCE = tables.REFERENCE  # the method the others are set against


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


def runs_table(folders) -> pd.DataFrame:
    """One row per run of a learning method in the results ``folders`` (their results table,
    :func:`uavmarl.evaluation.tables.load`; the references, which do not train, left out): ``method``,
    ``seed``, ``run``, ``frames``, ``seconds``, ``fps``, ``precision`` (``trainer.precision``; fp32 for
    a run made before it, and for BenchMARL's, which run in float32), ``test`` (return) and ``curve``
    (``[(frames, seconds, eval return)]``)."""
    folders = [Path(f) for f in folders]
    tests = per_run(tables.load(*folders)).set_index("run")
    rows = []
    for folder in folders:
        for run_dir in (p.parent for p in results_files(folder)):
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
            episodes = cfg.trainer.get("episodes")  # None: a run with a time budget alone, as long as it trained
            frames = (run.trained if episodes is None else int(episodes)) * T
            rows.append(dict(method=tests.loc[name, "method"], seed=int(tests.loc[name, "seed"]), run=name, frames=frames,
                             seconds=seconds, fps=frames / seconds if seconds > 0 else math.nan,
                             precision=str(cfg.trainer.get("precision") or "fp32"),
                             test=float(tests.loc[name, "return"]), curve=curve))
    return pd.DataFrame(rows, columns=["method", "seed", "run", "frames", "seconds", "fps", "precision", "test", "curve"])


def at_time(curve: list[tuple], seconds: float) -> float:
    """The last evaluation return of ``curve`` logged at or before ``seconds`` of training (NaN if none)."""
    before = [r for _, s, r in curve if s <= seconds]
    return before[-1] if before else math.nan


def _equal_times(runs: pd.DataFrame, reference: str) -> list[float]:
    """The training seconds the table compares at: the shortest method's median, and ``reference``'s."""
    medians = runs.groupby("method")["seconds"].median()
    return list(dict.fromkeys([float(medians.min())] + ([float(medians[reference])] if reference in medians else [])))


def render(runs: pd.DataFrame, reference: str = REFERENCE) -> str:
    """The side-by-side table as Markdown: per method, seeds, frames, training minutes, frames/s, the
    test return, and the evaluation return at the shortest method's median training time and at
    ``reference``'s; then each method against ``reference`` (:func:`differences`)."""
    if runs.empty:
        return "(no run with a results table: nothing to compare)\n"
    times = _equal_times(runs, reference)
    rows = []
    for m in method_order(runs["method"]):
        r = runs[runs["method"] == m]
        minutes = r["seconds"] / 60
        rows.append([label_of(m), str(len(r)), ", ".join(sorted(set(r["precision"]))), f"{r['frames'].median():,.0f}",
                     f"{minutes.median():.1f} ({minutes.min():.1f}–{minutes.max():.1f})", f"{r['fps'].median():,.0f}",
                     mean_pm(r["test"])] + [mean_pm([at_time(c, t) for c in r["curve"]]) for t in times])
    head = ["method", "seeds", "precision", "frames", "training minutes, median (range)", "frames/s", "return on the test worlds"]
    head += [f"evaluation return at {t / 60:.1f} min" for t in times]
    return "\n".join(markdown(head, rows) + [""] + differences(runs, reference)) + "\n"


def samples(ref: pd.DataFrame, other: pd.DataFrame, seconds: float) -> tuple[tuple[list, list], tuple[list, list]]:
    """Two methods' seeds (rows of :func:`runs_table`) as the samples the comparisons use: the test
    returns (equal frames), then the evaluation returns at ``seconds`` of training (equal wall time)."""
    return ((list(ref["test"]), list(other["test"])),
            ([at_time(c, seconds) for c in ref["curve"]], [at_time(c, seconds) for c in other["curve"]]))


def differences(runs: pd.DataFrame, reference: str = REFERENCE) -> list[str]:
    """Each other method against ``reference`` as Markdown lines: the difference ``reference`` − method
    of the test return (equal frames) and of the evaluation return at ``reference``'s median training
    time (equal wall time), each with its Welch 95 % interval over seeds and the verdict of
    :func:`uavmarl.evaluation.claims.judge` on it; nothing without ``reference``."""
    if reference not in set(runs["method"]):
        return []
    seconds = runs[runs["method"] == reference]["seconds"].median()
    ref = runs[runs["method"] == reference]
    rows = []
    for m in method_order(runs["method"]):
        if m == reference:
            continue
        r = runs[runs["method"] == m]
        cells = [label_of(m), f"{len(ref)} / {len(r)}"]
        for a, b in samples(ref, r, seconds):
            v = judge(Claim("return", "", reference, m, ">", ""), a, b)
            verdict = {"shown": f"{label_of(reference)} ahead", "reversed": f"{label_of(m)} ahead"}.get(v.outcome, v.outcome)
            cells += [f"{v.diff.mean:+.0f}" + ("" if math.isnan(v.diff.ci) else f" ± {v.diff.ci:.0f}"), verdict]
        rows.append(cells)
    head = ["method", "seeds", f"test return, {label_of(reference)} − method (Welch 95 %)", "verdict",
            f"evaluation return at {seconds / 60:.1f} min, {label_of(reference)} − method", "verdict"]
    return markdown(head, rows)


def _mean_curve(curves: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seeds' curves ``[(x, y)]`` interpolated on a common grid up to the shortest: x, mean, 95 % half-width."""
    end = min(c[-1, 0] for c in curves)
    x = np.linspace(min(c[0, 0] for c in curves), end, GRID)
    ys = np.stack([np.interp(x, c[:, 0], c[:, 1]) for c in curves])
    mean, half = columns_ci95(ys)
    return x, mean, half


PANELS = {"frames": (0, 1e6, "frames (millions)"), "minutes": (1, 60.0, "training minutes (evaluations left out)")}


def figure_points(runs: pd.DataFrame) -> pd.DataFrame:
    """What :func:`figure` draws, one row per point: ``panel`` (``frames``: x in millions of frames;
    ``minutes``: x in training minutes), ``series`` (the method), ``kind`` (``curve``: the mean over
    seeds of the evaluation return on :data:`GRID` points up to the shortest seed; ``test``: the return
    on the test worlds at the median end), ``x``, ``mean``, ``half`` (95 % t half-width over seeds)
    and ``seeds``."""
    rows = []
    for m in method_order(runs["method"]):
        r = runs[runs["method"] == m]
        for panel, (col, scale, _) in PANELS.items():
            curves = [np.array([(p[col] / scale, p[2]) for p in c if p[col] == p[col]]) for c in r["curve"]]
            curves = [c for c in curves if len(c) > 1]
            if curves:
                x, mean, half = _mean_curve(curves)
                rows += [(panel, m, "curve", *p, len(curves)) for p in zip(x, mean, half)]
            end = (r["frames"] if col == 0 else r["seconds"]).median() / scale
            rows.append((panel, m, "test", end, *mean_ci95(r["test"].tolist()), len(r)))
    return pd.DataFrame(rows, columns=["panel", "series", "kind", "x", "mean", "half", "seeds"])


def figure(runs: pd.DataFrame, path: Path) -> Path:
    """Two panels, the evaluation return against frames (millions) and against training minutes:
    per method the mean over seeds with its 95 % band, and its test return (mean ± CI) at the end;
    written to ``path`` (PNG) with its points (:func:`figure_points`, ``.csv``)."""
    points = figure_points(runs)
    save_png(draw_figure(points), Path(path))
    points.to_csv(Path(path).with_suffix(".csv"), index=False, float_format="%.6g")
    return Path(path)


def draw_figure(points: pd.DataFrame) -> Figure:
    """The figure of :func:`figure` from its points."""
    fig = Figure(figsize=(11.0, 4.5), dpi=DPI, layout="constrained")
    axes = dict(zip(PANELS, fig.subplots(1, 2, sharey=True)))
    colours = {m: colour_of(m) or f"C{i}" for i, m in enumerate(dict.fromkeys(points["series"]))}
    for (panel, m), p in points.groupby(["panel", "series"], sort=False):
        ax, curve, test = axes[panel], p[p["kind"] == "curve"], p[p["kind"] == "test"]
        if len(curve):
            half = np.nan_to_num(curve["half"].to_numpy())
            ax.plot(curve["x"], curve["mean"], color=colours[m], label=f"{label_of(m)} ({curve['seeds'].iloc[0]} seeds)")
            ax.fill_between(curve["x"], curve["mean"] - half, curve["mean"] + half, color=colours[m], alpha=0.2, lw=0)
        ax.errorbar(test["x"], test["mean"], yerr=np.nan_to_num(test["half"].to_numpy()), fmt="o", color=colours[m], capsize=3)
    for panel, ax in axes.items():
        ax.set_xlabel(PANELS[panel][2])
        ax.grid(alpha=0.3)
    axes["frames"].set_ylabel("greedy team return")
    legend_beside(axes["minutes"])
    fig.suptitle("Evaluation return during training (lines, 95 % band over seeds); return on the test worlds at the end (dots)")
    return fig
