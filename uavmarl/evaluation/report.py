"""The report of results folders, read from what ``collect`` wrote and nothing else:

    python scripts/results.py report results/NAME [results/OTHER ...] [--out DIR] [--reps 1000]

Each run of a results folder holds ``episodes.csv`` (its greedy episodes on the test worlds),
``steps.csv`` (their means per time step), ``metrics.csv``, ``config.yaml`` and
``provenance.yaml``; nothing is played again, and every interval is over seeds
(:mod:`uavmarl.evaluation.views`). ``<out>/report.md`` holds, in order: the commits, the learning
curves, the tables of :mod:`uavmarl.evaluation.tables` (headline, per agent, communication, the
orderings, every run), rliable's aggregates, Table IV and the residual energy; its figures are
under ``<out>/figures/``.
"""
from __future__ import annotations

import datetime
import math
import os
from pathlib import Path

import yaml

from uavmarl.evaluation import aggregates, curves, paper, tables, views
from uavmarl.evaluation.aggregates import Aggregates, Estimate
from uavmarl.evaluation.figures import FIGURE_KINDS, Figures, group_figures
from uavmarl.evaluation.plots_episode import map_grid_times
from uavmarl.evaluation.runs import Run, scan_runs
from uavmarl.evaluation.shown import colour_of, label_of
from uavmarl.evaluation.views import markdown
from uavmarl.run_dir import RunDir, results_files

CURVES = {
    "return": "Total return (paper Fig. 3)",
    "return_per_agent_eval": "Each agent's return, greedy evaluation (paper Fig. 4)",
    "return_per_agent_train": "Each agent's return, training episodes (paper Fig. 4)",
    "support_rate": "Support rate (paper Fig. 5(a))",
    "qos_total": "Total QoS (paper Fig. 5(b))",
    "overlap": "Overlap ratio ω (paper Fig. 8(a))",
    "binned_return": "Return, averaged per 10 % of training",
    "binned_support_rate": "Support rate, averaged per 10 % of training",
    "binned_qos_total": "Total QoS, averaged per 10 % of training",
    "binned_overlap": "Overlap ω, averaged per 10 % of training (paper Fig. 8(b))",
}


def commits(folder: Path, named: bool = False) -> list[str]:
    """One line per distinct (commit, dirty) the runs under ``folder`` were made from, and the runs
    that recorded none; each after the folder's path when ``named``."""
    seen: dict[str, int] = {}
    for run in (p.parent for p in results_files(folder)):
        f = RunDir(run).provenance
        if f.exists():
            p = yaml.safe_load(f.read_text())
            key = f"`{p.get('commit')}`{' (dirty tree)' if p.get('dirty') else ''}"
        else:
            key = "no provenance.yaml (a run made before provenance was recorded)"
        seen[key] = seen.get(key, 0) + 1
    return [f"- {f'{folder}: ' if named else ''}{k}: {n} run(s)" for k, n in seen.items()]


def _image(path: Path, caption: str, out: Path) -> list[str]:
    return [f"![{caption}]({Path(os.path.relpath(path, out)).as_posix()})", "", f"*{caption}.*", ""]


def learning_curves(runs: list[Run], out: Path) -> list[str]:
    notes: list[str] = []
    figs = curves.learning_curve_figures(runs, out / "figures", notes=notes)
    lines = ["## Learning curves", "",
             "From each run's `metrics.csv`: the mean over seeds and its 95 % t-band; left panels the greedy evaluation "
             "on the validation worlds during training, right panels the training episodes themselves.", ""]
    for env, by_kind in figs.items():
        lines += [f"### {curves.ENV_LABELS.get(env, env)}", ""]
        lines += [x for kind, title in CURVES.items() if kind in by_kind for x in _image(by_kind[kind], f"{env}: {title}", out)]
    return lines + [f"- {n}" for n in dict.fromkeys(notes)] + ([""] if notes else [])


def _interval(e: Estimate, fmt: str = ".1f") -> str:
    return f"{e.value:{fmt}} [{e.low:{fmt}}, {e.high:{fmt}}]"


def _improvement(agg: Aggregates, x: str, y: str) -> str:
    """P(x > y) from the pair stored in either order (P(y > x) = 1 - P(x > y))."""
    if x == y:
        return "—"
    if (x, y) in agg.improvement:
        return _interval(agg.improvement[(x, y)], ".2f")
    e = agg.improvement[(y, x)]
    return _interval(Estimate(1 - e.value, 1 - e.high, 1 - e.low), ".2f")


def over_seeds(df, out: Path, reps: int, seed: int) -> list[str]:
    """rliable's aggregates of each run's mean test return, per env."""
    lines = ["## Aggregates over seeds (rliable)", "",
             "A run's score is its mean return on the test worlds; per env, rliable's mean and interquartile mean "
             f"(IQM) with 95 % stratified-bootstrap CIs ({reps} resamples, seed {seed}), the performance profile and the "
             "probability of improvement P(row > column) over pairs of runs.", ""]
    runs = views.per_run(df)
    for env, by_env in runs.groupby("env", sort=True):
        scores = {m: by_env[by_env["method"] == m]["return"].tolist() for m in curves.method_order(by_env["method"])}
        agg = aggregates.aggregate(scores, reps=reps, seed=seed)
        labels = {m: label_of(m) for m in scores}
        lines += [f"### {env}", ""] + markdown(["method", "runs", "mean", "IQM"], [
            [labels[m], str(len(v)), _interval(agg.mean[m]), _interval(agg.iqm[m])] for m, v in scores.items()]) + [""]
        if agg.improvement:
            lines += markdown(["P(row > column)", *labels.values()],
                              [[labels[x]] + [_improvement(agg, x, y) for y in scores] for x in scores]) + [""]
        kw = dict(labels=labels, colors={m: colour_of(m) for m in scores}, title=f"{env}: return per run",
                  score="return per episode")
        lines += _image(aggregates.interval_figure(agg, out / "figures" / f"{env}_iqm.png", **kw), f"{env}: IQM and mean", out)
        lines += _image(aggregates.profile_figure(agg, out / "figures" / f"{env}_profile.png", **kw), f"{env}: performance profile", out)
        if agg.improvement:
            lines += _image(aggregates.improvement_figure(agg, out / "figures" / f"{env}_improvement.png", labels=labels,
                                                          title=kw["title"]), f"{env}: probability of improvement", out)
    return lines


def _cell(agents: float, nonagents: float) -> str:
    return "—" if math.isnan(agents) or math.isnan(nonagents) else f"{agents:.1f} + {nonagents:.1f} = {agents + nonagents:.1f}"


def table_iv(steps, figures: Figures, out: Path) -> list[str]:
    """UEs served per time step by the agents and the non-agents (mean over runs), beside the paper's."""
    lines = ["## Table IV: UEs served per time step", "",
             "Each cell `agents + non-agents = total`, the mean over runs of each run's mean over the test worlds; "
             "\"Total\" sums the listed steps as the paper's last row does. Paper: its Table IV (one episode, POMDP).", ""]
    served = views.served(steps)
    for env, by_env in served.groupby(level="env", sort=True):
        methods = curves.method_order(by_env.index.get_level_values("method"))
        ts = map_grid_times(int(by_env.index.get_level_values("t").max()))
        header, rows = ["t"], [[str(t)] for t in ts] + [["Total"]]
        for method in methods:
            at = by_env.loc[(env, method)]
            header.append(label_of(method))
            for t, row in zip(ts, rows):
                row.append(_cell(at.at[t, "agents"], at.at[t, "nonagents"]) if t in at.index else "—")
            listed = at.loc[[t for t in ts if t in at.index]]
            rows[-1].append(_cell(listed["agents"].sum(), listed["nonagents"].sum()))
            if env == "pomdp" and method in paper.TABLE_IV and ts == paper.TABLE_IV_T:
                p = paper.TABLE_IV[method]
                header.append(f"{label_of(method)} (paper)")
                for j, row in enumerate(rows[:-1]):
                    row.append(f"{p['agents'][j]} + {p['nonagents'][j]} = {p['total'][j]}")
                rows[-1].append(f"{p['sum_agents']} + {p['sum_nonagents']} = {p['sum_total']}")
        lines += [f"### {env}", ""] + markdown(header, rows) + [""]
    return lines + _group_images(figures, "served", out)


def energy(df, figures: Figures, out: Path) -> list[str]:
    """The agents' residual battery, trained against the same network before training."""
    lines = ["## Residual energy: trained vs untrained", "",
             "The agents' mean battery fraction at the end and over the episode, with the trained policy and with the same "
             "network as initialised (mean over runs, the same test worlds); gain = trained / untrained − 1. Paper "
             f"(Proposed, Fig. 9): +{paper.ENERGY_GAIN_FINAL_PCT} % at the end, +{paper.ENERGY_GAIN_MEAN_PCT} % over the episode.", ""]
    rows = []
    for (env, method), e in views.energy(df).iterrows():
        if math.isnan(e["untrained_final"]):
            continue  # no learning, or collected before the untrained network was kept
        rows.append([env, label_of(method), f"{e['trained_final']:.3f}", f"{e['untrained_final']:.3f}",
                     f"{e['gain_final_pct']:+.1f} %", f"{e['trained_mean']:.3f}", f"{e['untrained_mean']:.3f}",
                     f"{e['gain_mean_pct']:+.1f} %"])
    lines += markdown(["env", "method", "trained, end", "untrained, end", "gain, end", "trained, mean", "untrained, mean",
                       "gain, mean"], rows) if rows else ["No run holds the untrained network's episodes."]
    return lines + [""] + _group_images(figures, "energy", out)


def _group_images(figures: Figures, kind: str, out: Path) -> list[str]:
    return [x for (env, method), by_kind in figures.items()
            for x in _image(by_kind[kind], f"{label_of(method)}, {env}: {FIGURE_KINDS[kind]}", out)]


def write_report(folders: list[Path], out: Path, *, reps: int = aggregates.REPS, seed: int = 0) -> Path:
    """``out/report.md`` for the results ``folders`` taken together (module docstring);
    ``FileNotFoundError`` when a folder holds no collected run."""
    folders, out = [Path(f) for f in folders], Path(out)
    df = tables.load(*folders)
    runs = [r for f in folders for r in scan_runs(f)[0]]
    try:  # a folder collected before steps.csv was kept has none
        steps = tables.load(*folders, name=RunDir.STEPS)
    except FileNotFoundError:
        steps = None
    figures = group_figures(df, steps, out / "figures") if steps is not None else {}
    now = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    lines = [f"# Report: {', '.join(f'`{f}`' for f in folders)}", "",
             f"Written {now} by `python scripts/results.py report {' '.join(map(str, folders))} --reps {reps}`, from the "
             "folders' files alone. Paper values: `uavmarl/evaluation/paper.py`. Made from:", ""]
    lines += [x for f in folders for x in commits(f, len(folders) > 1)] + [""]
    lines += learning_curves(runs, out)
    lines += tables.sections(df).replace("#### ", "## ").splitlines() + [""]
    lines += over_seeds(df, out, reps, seed)
    if steps is None:
        lines += ["## Table IV and residual energy", "", "A folder holds no `steps.csv` (collected before it was kept): "
                  "collect its sweep again for Table IV and the group figures.", ""]
    else:
        lines += table_iv(steps, figures, out) + energy(df, figures, out)
        lines += ["## Per-agent figures", ""] + _group_images(figures, "per_agent", out)
    out.mkdir(parents=True, exist_ok=True)
    report = out / "report.md"
    report.write_text("\n".join(lines).rstrip() + "\n")
    return report
