"""The figures of docs/results.md, each drawn from folders of ``results/`` by one command,
``python scripts/results.py figures`` (into ``docs/figures/``), with the points it draws beside it
as a CSV that ``tests/test_doc_figures.py`` checks against ``results/`` of today.

- ``observability_map``: :func:`uavmarl.evaluation.observability.figure` over ``results/map_quick_*``;
- ``heard_map``: the same over ``results/map_heard_quick_*``, the map under the heard critic;
- ``headline_paper``: the paper-scale methods on the test worlds (``results/headline_paper_*``,
  ``comp1_dueling_paper_pomdp``, ``ctde_dnn_paper_pomdp``): the team return per method and world,
  and each agent's return in the POMDP beside the paper's Fig. 4. The seed is the unit: a bar is the
  mean over seeds, its line the 95 % Student-t CI, the dots the seeds;
- ``budget_quick``: :func:`uavmarl.evaluation.budget.figure`, the paper's methods beside BenchMARL's
  algorithms at equal tuning (``results/final_quick_*`` of :data:`BUDGET`): the evaluation return
  against frames and against training minutes, the test return at the end.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from uavmarl.evaluation import budget, observability, tables
from uavmarl.evaluation.shown import colour_of, label_of
from uavmarl.evaluation.stats import mean_ci95
from uavmarl.evaluation.style import legend_beside
from uavmarl.evaluation.views import agent_columns, per_run

HEADLINE = ("headline_paper_pomdp", "headline_paper_fomdp", "comp1_dueling_paper_pomdp", "ctde_dnn_paper_pomdp")
# one commit's runs at equal tuning: the paper's methods, then BenchMARL's algorithms
BUDGET = ("final_quick_paper", *(f"final_quick_{a}" for a in ("mappo", "ippo", "masac", "qmix", "vdn", "iql")))
LEARNERS = ("proposed", "comp1", "comp1_dueling", "comp2", "ctde_dnn")  # the references are lines, not bars


def headline_points(df: pd.DataFrame) -> pd.DataFrame:
    """What :func:`headline_figure` draws, one row per bar: ``panel`` (``return`` per env, or
    ``agent`` in the POMDP), ``env``, ``series`` (the method), ``x`` (``team`` or ``b1`` … ``bM``),
    ``mean``, ``half`` (95 % t half-width over seeds) and ``seeds``."""
    seeds, rows = per_run(df), []
    learners = [m for m in LEARNERS if m in set(seeds["method"])]
    for env, by_env in seeds.groupby("env", sort=True):
        for method in learners + sorted(set(by_env["method"]) - set(LEARNERS)):
            r = by_env[by_env["method"] == method]
            if len(r):
                rows.append(("return", env, method, "team", *mean_ci95(r["return"].tolist()), len(r)))
    pomdp = seeds[(seeds["env"] == "pomdp") & seeds["method"].isin(learners)]
    for method in learners:
        r = pomdp[pomdp["method"] == method]
        for i, col in enumerate(agent_columns(r) if len(r) else []):
            rows.append(("agent", "pomdp", method, f"b{i + 1}", *mean_ci95(r[col].dropna().tolist()), len(r)))
    return pd.DataFrame(rows, columns=["panel", "env", "series", "x", "mean", "half", "seeds"])


def headline_figure(df: pd.DataFrame, path: Path) -> Path:
    """Two panels: the team return per learning method in each world (bars, CIs, seed dots; the
    references as dashed lines), and each agent's return in the POMDP beside the paper's Fig. 4
    (b1–b3 about 200, the leader b4 400–450); written to ``path`` (PNG) with its points (``.csv``)."""
    points = headline_points(df)
    fig = draw_headline(points, per_run(df))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    points.to_csv(path.with_suffix(".csv"), index=False, float_format="%.6g")
    return path


def draw_headline(points: pd.DataFrame, seeds: pd.DataFrame) -> Figure:
    """The figure of :func:`headline_figure` from its points and the seeds' returns."""
    fig = Figure(figsize=(13.0, 4.8), dpi=110, layout="constrained")
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.1, 1]})
    team = points[points["panel"] == "return"]
    envs = sorted(set(team["env"]))
    learners = [m for m in dict.fromkeys(team["series"]) if m in LEARNERS]
    width = 0.8 / max(1, len(learners))
    for j, method in enumerate(learners):
        colour = colour_of(method) or f"C{j}"
        labelled = False  # the legend entry on the first world the method has a bar in
        for i, env in enumerate(envs):
            p = team[(team["env"] == env) & (team["series"] == method)]
            if p.empty:
                continue
            x = i + (j - (len(learners) - 1) / 2) * width
            left.bar(x, p["mean"].iloc[0], width * 0.9, color=colour, alpha=0.6, label=None if labelled else label_of(method))
            labelled = True
            left.errorbar(x, p["mean"].iloc[0], yerr=p["half"].iloc[0], color="black", capsize=3)
            dots = seeds[(seeds["env"] == env) & (seeds["method"] == method)]["return"]
            left.scatter(np.full(len(dots), x), dots, s=9, color="black", zorder=3)
    refs = team[~team["series"].isin(LEARNERS)]
    for k, method in enumerate(dict.fromkeys(refs["series"])):
        for n, (_, ref) in enumerate(refs[refs["series"] == method].iterrows()):
            i = envs.index(ref["env"])
            left.hlines(ref["mean"], i - 0.45, i + 0.45, colors=colour_of(method) or f"C{k + 5}", linestyles=("dashed", "dotted", "dashdot")[k % 3],
                        label=label_of(method) if n == 0 else None)
    left.set_xticks(range(len(envs)), [e.upper() for e in envs])
    left.set_ylabel("team return, test worlds (mean over seeds, 95 % CI)")
    legend_beside(left, fontsize=7)
    left.grid(alpha=0.3, axis="y")
    agents = points[points["panel"] == "agent"]
    slots = list(dict.fromkeys(agents["x"]))
    methods = list(dict.fromkeys(agents["series"]))
    width = 0.8 / max(1, len(methods))
    for j, method in enumerate(methods):
        p = agents[agents["series"] == method].set_index("x").reindex(slots)
        xs = np.arange(len(slots)) + (j - (len(methods) - 1) / 2) * width
        right.bar(xs, p["mean"], width * 0.9, yerr=p["half"], capsize=2, color=colour_of(method) or f"C{j}", alpha=0.7,
                  label=label_of(method))
    if slots:
        right.hlines(200, -0.5, len(slots) - 1.5, colors="black", linestyles="dotted", label="paper, Fig. 4: b1–b3 ≈ 200")
        right.fill_between([len(slots) - 1.45, len(slots) - 0.55], 400, 450, color="grey", alpha=0.3,
                           label="paper, Fig. 4: leader 400–450")
    right.set_xticks(range(len(slots)), [s + (" (leader)" if s == slots[-1] else "") for s in slots])
    right.set_ylabel("agent's return, POMDP test worlds")
    legend_beside(right, fontsize=7)
    right.grid(alpha=0.3, axis="y")
    return fig


def episodes(folders: list[Path]) -> pd.DataFrame:
    """The results table of ``folders`` (:func:`uavmarl.evaluation.tables.load`)."""
    return tables.load(*folders)


# name -> (what it reads from its folders, its points, its drawing, the results folders: names or glob patterns)
DOC_FIGURES = {
    "observability_map": (episodes, observability.figure_points, observability.figure, ("map_quick_*",)),
    "heard_map": (episodes, observability.figure_points, observability.figure, ("map_heard_quick_*",)),
    "headline_paper": (episodes, headline_points, headline_figure, HEADLINE),
    "budget_quick": (budget.runs_table, budget.figure_points, budget.figure, BUDGET),
}


def folders(results: Path, patterns) -> list[Path]:
    """The results folders of ``patterns`` under ``results``, sorted; ``FileNotFoundError`` naming
    the first pattern that matches none."""
    out = []
    for pattern in patterns:
        found = sorted(p for p in Path(results).glob(pattern) if p.is_dir())
        if not found:
            raise FileNotFoundError(f"{Path(results) / pattern}: no such results folder")
        out += found
    return out


def draw(results: Path, out: Path, names=tuple(DOC_FIGURES)) -> list[Path]:
    """Each figure of ``names`` drawn from ``results`` into ``out/<name>.png`` (and ``.csv``)."""
    unknown = sorted(set(names) - set(DOC_FIGURES))
    if unknown:
        raise ValueError(f"no doc figure {unknown[0]!r}; one of {', '.join(DOC_FIGURES)}")
    drawn = []
    for n in names:
        read, _, drawing, patterns = DOC_FIGURES[n]
        drawn.append(drawing(read(folders(results, patterns)), Path(out) / f"{n}.png"))
    return drawn
