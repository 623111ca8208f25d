"""A Markdown report of a sweep: runs found, learning curves, final greedy results against the
paper, Table IV, residual energy, per-agent return and QoS, episode figures and FLOPs.

    python scripts/report.py outputs/multirun/quick [--episodes 100] [--seed 12345] [--out DIR]

``SWEEP_DIR`` is a Hydra multirun directory or any directory holding run directories (one
``config.yaml`` + ``metrics.csv`` + ``checkpoints/last.pt`` each). Writes ``<out>/report.md``,
its learning curves under ``<out>/figures/`` and the evaluation's figures under
``<out>/evaluation/`` (default ``<out>`` = ``SWEEP_DIR/report``). A run with a missing,
partial or corrupt file is named, with the file, on stderr and in "Runs found"; the report
covers whatever is readable. Exit status 2 when ``SWEEP_DIR`` does not exist or holds no run
directory, 1 when none of its runs can be read, else 0.
"""
from __future__ import annotations

import argparse
import datetime
import logging
import math
import os
import sys
from collections import defaultdict
from pathlib import Path

import torch

from uavmarl.evaluation import aggregates, curves, paper
from uavmarl.evaluation.curves import ENV_LABELS, METHOD_LABELS, by_env_method
from uavmarl.evaluation.runs import Run, mean_ci95, scan_runs

REPO = Path(__file__).resolve().parents[2]
FLOPS_DOC = REPO / "docs" / "flops.md"
CHECKPOINT = Path("checkpoints") / "last.pt"

SECTIONS = (
    "## Runs found",
    "## Learning curves",
    "## Final results",
    "## Aggregates over seeds (rliable)",
    "## Table IV: UEs served per time step",
    "## Residual energy: trained vs untrained",
    "## Per-agent return and QoS",
    "## Episode figures",
    "## Computational cost (Table V)",
)

# metric -> (label, format)
FINAL_METRICS = {
    "return": ("return per episode", ".1f"),
    "support_rate": ("support rate τ", ".3f"),
    "qos_total": ("total QoS per step", ".2f"),
    "overlap": ("overlap ω", ".3f"),
    "energy_mean": ("residual energy, episode mean (battery fraction)", ".3f"),
    "energy_final": ("residual energy at the end (battery fraction)", ".3f"),
    "discharged": ("agents discharged at the end", ".2f"),
}
PAPER_FINAL = {"return": paper.RETURN, "support_rate": paper.SUPPORT_RATE, "qos_total": paper.QOS_TOTAL,
               "overlap": paper.OVERLAP}


def log(msg: str) -> None:
    print(f"report: {msg}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------- formatting


def _mean(v):
    """The mean of a value given as a number or as ``(mean, ci)``."""
    if isinstance(v, (tuple, list)):
        return float(v[0]) if v else math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _pm(v, fmt: str = ".3g") -> str:
    """``mean ± ci`` from ``(mean, ci)`` or a plain number; an em dash for NaN / missing."""
    if v is None:
        return "—"
    if isinstance(v, (tuple, list)) and len(v) == 2:
        m, h = float(v[0]), float(v[1])
        if math.isnan(m):
            return "—"
        return f"{m:{fmt}}" if math.isnan(h) else f"{m:{fmt}} ± {h:{fmt}}"
    m = _mean(v)
    return "—" if math.isnan(m) else f"{m:{fmt}}"


def _num(v, fmt: str = ".1f") -> str:
    m = _mean(v)
    return "—" if math.isnan(m) else f"{m:{fmt}}"


def _pct(v) -> str:
    m = _mean(v)
    return "—" if math.isnan(m) else f"{m:+.1f} %"


def _mlabel(method: str) -> str:
    return METHOD_LABELS.get(method, method)


def _table(header: list[str], rows: list[list[str]], align: str | None = None) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(align or "---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


class _Paths:
    """Relative links from the report's folder; the sweep's own prefix dropped from messages."""

    def __init__(self, sweep: Path, out: Path):
        self.sweep, self.out = sweep, out

    def link(self, path: Path) -> str:
        return Path(os.path.relpath(Path(path).resolve(), self.out.resolve())).as_posix()

    def short(self, text: str) -> str:
        for prefix in (str(self.sweep.resolve()), str(self.sweep)):
            text = text.replace(prefix + os.sep, "").replace(prefix, ".")
        return text


# ---------------------------------------------------------------- checking runs


def check_checkpoint(run_dir: Path) -> str | None:
    """``None`` if ``run_dir``'s checkpoint loads as a training checkpoint, else the reason
    (naming the file)."""
    path = run_dir / CHECKPOINT
    if not path.is_file():
        return f"{path}: missing; run not evaluated"
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # truncated, garbage, not a torch file
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        return f"{path}: unreadable checkpoint, truncated or corrupt (torch.load: {first[:200]}); run not evaluated"
    if not isinstance(state, dict) or not {"method", "config"} <= set(state):
        return f"{path}: not a uavmarl training checkpoint (no method/config entries); run not evaluated"
    return None


def inspect_runs(runs: list[Run]) -> tuple[list[Run], dict[Path, list[str]]]:
    """Runs whose checkpoint loads (to evaluate), and each run's problems (naming the file)."""
    problems: dict[Path, list[str]] = defaultdict(list)
    evaluable = []
    for r in runs:
        problems[r.path] += r.problems
        if r.metrics and r.episodes and r.trained < r.episodes:
            problems[r.path].append(f"{r.path / 'metrics.csv'}: partial run, trained {r.trained} of {r.episodes} episodes")
        reason = check_checkpoint(r.path)
        if reason:
            problems[r.path].append(reason)
        else:
            evaluable.append(r)
    seen = defaultdict(list)
    for r in runs:
        seen[(r.env, r.method, r.seed)].append(r.path)
    for (env, method, seed), paths in seen.items():
        if len(paths) > 1:
            for p in paths:
                problems[p].append(f"{p}: {env}/{method} seed {seed} appears {len(paths)} times in the sweep (all kept)")
    return evaluable, {p: v for p, v in problems.items() if v}


# ---------------------------------------------------------------- evaluation


def run_evaluation(run_dirs: list[Path], *, episodes: int, seed: int, device: str, out_dir: Path,
                   notes: list[str]) -> dict:
    """:func:`uavmarl.evaluation.evaluate.evaluate_runs`, or an empty result (with a note) when it
    is missing or fails, so that the rest of the report is still written."""
    if not run_dirs:
        notes.append("no run has a readable checkpoint: nothing was evaluated")
        return {"groups": {}, "figures": {}}
    try:
        from uavmarl.evaluation.evaluate import evaluate_runs
    except ImportError as err:
        notes.append(f"evaluation skipped: uavmarl.evaluation.evaluate is not available ({err})")
        log(notes[-1])
        return {"groups": {}, "figures": {}}
    log(f"evaluating {len(run_dirs)} run(s): {episodes} greedy episodes each (seed {seed}, {device}) ...")
    try:
        result = evaluate_runs(run_dirs, episodes=episodes, seed=seed, device=device, out_dir=out_dir)
    except Exception as err:  # keep the learning curves and the run list
        notes.append(f"evaluation failed: {type(err).__name__}: {err}")
        log(notes[-1])
        return {"groups": {}, "figures": {}}
    log("evaluation done")
    return {"groups": dict(result.get("groups") or {}), "figures": dict(result.get("figures") or {})}


def _groups_in_order(groups: dict, evaluated_only: bool = True) -> list[tuple[str, list[tuple[str, dict]]]]:
    """``[(env, [(method, group), ...]), ...]`` in the paper's env and method order; only the
    groups with an evaluated run unless ``evaluated_only`` is false."""
    per_env: dict[str, dict[str, dict]] = defaultdict(dict)
    for key, g in groups.items():
        if evaluated_only and not g.get("runs"):
            continue
        env, _, method = key.partition("/")
        per_env[g.get("env", env)][g.get("method", method)] = g
    envs = sorted(per_env, key=lambda e: (curves.ENVS.index(e) if e in curves.ENVS else 9, e))
    return [(e, [(m, per_env[e][m]) for m in curves._method_order(per_env[e])]) for e in envs]


# ---------------------------------------------------------------- sections


def section_runs(by_group, unreadable, problems, eval_groups, paths: _Paths) -> list[str]:
    lines = [SECTIONS[0], ""]
    evaluated = {}
    for env, methods in _groups_in_order(eval_groups):
        for m, g in methods:
            evaluated[(env, m)] = len(g.get("runs") or [])
    rows = []
    for env, methods in by_group.items():
        for m, rs in methods.items():
            trained = [str(r.trained) if r.metrics else "?" for r in rs]  # "?": no readable metrics.csv
            configured = sorted({r.episodes for r in rs if r.episodes})
            tr = trained[0] if len(set(trained)) == 1 else ", ".join(trained)
            cf = ", ".join(map(str, configured)) or "?"
            rows.append([env, _mlabel(m), ", ".join(str(r.seed) for r in rs), f"{tr} (of {cf})",
                         str(evaluated.get((env, m), 0))])
    if rows:
        lines += _table(["env", "method", "seeds", "episodes trained (configured)", "runs evaluated"], rows)
    else:
        lines.append("No readable run.")
    lines += ["", "### Skipped or partial runs", ""]
    items = [(p, [r]) for p, r in unreadable] + sorted(problems.items())
    for _, g in _groups_in_order(eval_groups, evaluated_only=False):
        for _, grp in g:
            for p, reason in grp.get("skipped") or []:
                items.append((Path(p), [f"evaluation skipped {p}: {reason}"]))
    if not items:
        lines.append("None: every run is complete and readable.")
    seen = set()
    for p, reasons in items:
        for reason in reasons:
            reason = " ".join(paths.short(reason).split())  # one line per item (YAML errors span several)
            where, sep, why = reason.partition(": ")
            if not sep or not where.startswith(paths.short(str(p))):  # the reason does not start with the file
                where, why = paths.short(str(p)), reason
            text = f"- `{where}`: {why}"
            if text not in seen:
                seen.add(text)
                lines.append(text)
    return lines + [""]


def section_curves(figs: dict[str, Path], notes: list[str], paths: _Paths) -> list[str]:
    lines = [SECTIONS[1], "",
             "From each run's `metrics.csv`: mean over seeds (line) and 95 % Student-t confidence band, "
             "at the steps all seeds logged. Left panels: greedy evaluation in `trainer.eval_envs` fresh "
             "worlds every `trainer.eval_every` iterations (step 0 = the untrained policy); right panels: "
             "the training episodes themselves, with exploration. \"Averaged per 10 % of training\": each "
             "run's training episodes averaged within ten equal slices of its `trainer.episodes`, then "
             "mean ± 95 % CI over seeds (the paper's Fig. 8(b) uses slices of 10k of 50k epochs).", ""]
    titles = [("return", "Total return (paper Fig. 3)"), ("return_per_agent_eval", "Each agent's return, greedy evaluation (paper Fig. 4)"),
              ("return_per_agent_train", "Each agent's return, training episodes (paper Fig. 4)"),
              ("support_rate", "Support rate (paper Fig. 5(a))"), ("qos_total", "Total QoS (paper Fig. 5(b))"),
              ("overlap", "Overlap ratio ω (paper Fig. 8(a))"), ("binned_return", "Return, averaged per 10 % of training"),
              ("binned_support_rate", "Support rate, averaged per 10 % of training"),
              ("binned_qos_total", "Total QoS, averaged per 10 % of training"),
              ("binned_overlap", "Overlap ω, averaged per 10 % of training (paper Fig. 8(b))")]
    envs = sorted({k.split("/")[0] for k in figs}, key=lambda e: (curves.ENVS.index(e) if e in curves.ENVS else 9, e))
    for env in envs:
        lines += [f"### {ENV_LABELS.get(env, env)}", ""]
        for key, title in titles:
            path = figs.get(f"{env}/{key}")
            if path is not None and Path(path).is_file():
                lines += [f"![{env}: {title}]({paths.link(path)})", "", f"*{title}.*", ""]
    if not figs:
        lines += ["No learning curve: no run has readable metrics.", ""]
    if notes:
        lines += ["Notes:", ""] + [f"- {paths.short(n)}" for n in dict.fromkeys(notes)] + [""]
    return lines


def section_final(eval_groups: dict, by_group, episodes: int, seed: int, eval_notes: list[str]) -> list[str]:
    lines = [SECTIONS[2], ""]
    lines += [f"Greedy evaluation of each run's final checkpoint in {episodes} fresh episodes "
              f"(evaluation seed {seed}, the same worlds for every run and method): mean ± 95 % CI over the "
              "evaluation episodes of all seeds pooled (`uavmarl.evaluation.evaluate.evaluate_runs`). "
              "\"paper\": the values the paper's Section V reads off its figures (training-phase curves, "
              "POMDP unless stated; `uavmarl/evaluation/paper.py`); — where it gives none.", ""]
    for n in eval_notes:
        lines += [f"- {n}"]
    if eval_notes:
        lines.append("")
    for env, methods in _groups_in_order(eval_groups):
        lines += [f"### {ENV_LABELS.get(env, env)}", ""]
        header = ["metric"]
        for m, _ in methods:
            header += [_mlabel(m), "paper"]
        rows = []
        for name, (label, fmt) in FINAL_METRICS.items():
            row = [label]
            for m, g in methods:
                row.append(_pm((g.get("metrics") or {}).get(name), fmt))
                row.append(PAPER_FINAL.get(name, {}).get(env, {}).get(m) or "—")
            rows.append(row)
        lines += _table(header, rows) + [""]
    # the runs' own last greedy evaluation, from metrics.csv (present even without checkpoints)
    lines += ["### Last greedy evaluation logged during training", "",
              "From `metrics.csv`: the last `eval/` values of each run (`trainer.eval_envs` worlds) and "
              "the untrained policy's (step 0), mean ± 95 % CI over seeds.", ""]
    for env, methods in by_group.items():
        header = ["metric"]
        for m in methods:
            header += [f"{_mlabel(m)} end", f"{_mlabel(m)} untrained"]
        rows = []
        for name in ("return", "support_rate", "qos_total", "overlap", "energy_final"):
            label, fmt = FINAL_METRICS[name]
            row = [label]
            for rs in methods.values():
                row.append(_pm(mean_ci95([r.last(f"eval/{name}") for r in rs]), fmt))
                row.append(_pm(mean_ci95([r.at(f"eval/{name}", 0) for r in rs]), fmt))
            rows.append(row)
        lines += [f"**{ENV_LABELS.get(env, env)}**", ""] + _table(header, rows) + [""]
    return lines


def section_aggregates(eval_groups: dict, episodes: int, fig_dir: Path, paths: _Paths, *, reps: int,
                       seed: int) -> list[str]:
    lines = [SECTIONS[3], "",
             f"A run's score is its mean greedy return over the {episodes} evaluation episodes above; per env, over "
             "the runs (seeds) of each method: the mean with its 95 % Student-t CI (`scipy.stats.t`), and rliable's "
             "aggregates (Agarwal et al., 2021): the mean and the interquartile mean (IQM, the mean of the middle 50 % "
             f"of runs) with 95 % stratified-bootstrap CIs ({reps} resamples, seed {seed}), the performance profile "
             "(the fraction of runs scoring above τ) and the probability of improvement P(X > Y) that a run of X "
             "scores above a run of Y (Mann-Whitney U / (n_X n_Y); ties count one half).", ""]
    envs = _groups_in_order(eval_groups)
    for env, methods in envs:
        scores = {m: g["per_run"]["return"] for m, g in methods}
        agg = aggregates.aggregate(scores, reps=reps, seed=seed)
        labels = {m: _mlabel(m) for m in scores}
        rows = [[labels[m], str(len(v)), _pm(mean_ci95(v), ".1f"), _interval(agg.mean[m], ".1f"),
                 _interval(agg.iqm[m], ".1f")] for m, v in scores.items()]
        lines += [f"### {ENV_LABELS.get(env, env)}", ""]
        lines += _table(["method", "runs", "mean ± 95 % t-CI", "mean [95 % bootstrap CI]", "IQM [95 % bootstrap CI]"], rows)
        if agg.improvement:
            lines += ["", "P(row > column), 95 % bootstrap CI:", ""]
            rows = [[labels[x]] + [_improvement(agg, x, y) for y in scores] for x in scores]
            lines += _table(["X \\ Y", *labels.values()], rows)
        lines.append("")
        what = f"{ENV_LABELS.get(env, env)}: greedy return per run"
        kw = dict(labels=labels, colors=curves.COLORS, score="return per episode")
        figs = [(aggregates.interval_figure(agg, fig_dir / f"{env}_iqm.png", title=what, **kw), "IQM and mean"),
                (aggregates.profile_figure(agg, fig_dir / f"{env}_profile.png", title=what, **kw), "performance profile")]
        if agg.improvement:
            figs.append((aggregates.improvement_figure(agg, fig_dir / f"{env}_improvement.png", labels=labels, title=what),
                         "probability of improvement"))
        for path, caption in figs:
            lines += [f"![{env}: {caption}]({paths.link(path)})", "", f"*{ENV_LABELS.get(env, env)}: {caption} (rliable).*", ""]
    if not envs:
        lines += ["No evaluation result.", ""]
    return lines


def _interval(e: aggregates.Estimate, fmt: str) -> str:
    return f"{e.value:{fmt}} [{e.low:{fmt}}, {e.high:{fmt}}]"


def _improvement(agg: aggregates.Aggregates, x: str, y: str) -> str:
    """P(x > y) from the pair stored in either order (P(y > x) = 1 - P(x > y), ties counting one half)."""
    if x == y:
        return "—"
    if (x, y) in agg.improvement:
        return _interval(agg.improvement[(x, y)], ".2f")
    e = agg.improvement[(y, x)]
    return _interval(aggregates.Estimate(1 - e.value, 1 - e.high, 1 - e.low), ".2f")


def section_table_iv(eval_groups: dict, figs: dict[str, Path], paths: _Paths, used: set[str]) -> list[str]:
    lines = [SECTIONS[4], "",
             "UEs served per time step by the agent UAV-BSs and by the non-agent UAV-BSs in the evaluation "
             "episodes (mean over the evaluation episodes of all seeds), each cell `agents + non-agents = total`; "
             "\"Total\" sums the listed steps, as the paper's last row does; the last row is the mean over "
             "every step t = 0..T. Paper: its Table IV (one inference episode, "
             "POMDP, no Random column), shown beside the POMDP results.", ""]
    any_table = False
    for env, methods in _groups_in_order(eval_groups):
        tabs = {m: g.get("table_iv") for m, g in methods if g.get("table_iv")}
        if not tabs:
            continue
        any_table = True
        ts = list(next(iter(tabs.values())).get("t") or [])
        header = ["t"]
        for m in tabs:
            header.append(_mlabel(m))
            if env == "pomdp" and m in paper.TABLE_IV:
                header.append(f"{_mlabel(m)} (paper)")
        rows = []

        def cell(a, n):
            a, n = _mean(a), _mean(n)
            return "—" if math.isnan(a) or math.isnan(n) else f"{a:.1f} + {n:.1f} = {a + n:.1f}"

        for i, t in enumerate(ts):
            row = [str(t)]
            for m, tab in tabs.items():
                ag, na = list(tab.get("agents") or []), list(tab.get("nonagents") or [])
                row.append(cell(ag[i], na[i]) if i < len(ag) and i < len(na) else "—")
                if env == "pomdp" and m in paper.TABLE_IV:
                    p = paper.TABLE_IV[m]
                    if t in paper.TABLE_IV_T:
                        j = paper.TABLE_IV_T.index(t)
                        row.append(f"{p['agents'][j]} + {p['nonagents'][j]} = {p['total'][j]}")
                    else:
                        row.append("—")
            rows.append(row)
        row = ["Total"]  # the paper's last row: the sum of the listed steps
        for m, tab in tabs.items():
            ag, na = [_mean(v) for v in tab.get("agents") or []], [_mean(v) for v in tab.get("nonagents") or []]
            row.append(cell(sum(ag), sum(na)) if ag and na else "—")
            if env == "pomdp" and m in paper.TABLE_IV:
                p = paper.TABLE_IV[m]
                same = ts == paper.TABLE_IV_T
                row.append(f"{p['sum_agents']} + {p['sum_nonagents']} = {p['sum_total']}" if same else "—")
        rows.append(row)
        row = ["mean per step, all t"]
        for m, tab in tabs.items():
            row.append(cell(tab.get("total_agents"), tab.get("total_nonagents")))
            if env == "pomdp" and m in paper.TABLE_IV:
                row.append("—")
        rows.append(row)
        lines += [f"### {ENV_LABELS.get(env, env)}", ""] + _table(header, rows) + [""]
    if not any_table:
        lines += ["No evaluation result (see the notes under Final results).", ""]
    lines += _figure_lines(figs, ("served", "numues"), paths, used)
    return lines


def section_energy(eval_groups: dict, figs: dict[str, Path], paths: _Paths, used: set[str]) -> list[str]:
    lines = [SECTIONS[5], "",
             "Agents' residual battery fraction with the trained policy and with the same network before "
             "training (untrained), in the same evaluation worlds; gain = trained / untrained − 1. "
             f"Paper (Proposed, Fig. 9): **+{paper.ENERGY_GAIN_FINAL_PCT} %** at the end of the episode, "
             f"**+{paper.ENERGY_GAIN_MEAN_PCT} %** on average over the episode.", ""]
    rows = []
    for env, methods in _groups_in_order(eval_groups):
        for m, g in methods:
            e = g.get("energy")
            if not e:
                rows.append([env, _mlabel(m)] + ["—"] * 6 + ["—"])
                continue
            is_p = m == "proposed"
            rows.append([env, _mlabel(m), _num(e.get("trained_final"), ".3f"), _num(e.get("untrained_final"), ".3f"),
                         _pct(e.get("gain_final_pct")), _num(e.get("trained_mean"), ".3f"),
                         _num(e.get("untrained_mean"), ".3f"), _pct(e.get("gain_mean_pct")),
                         f"+{paper.ENERGY_GAIN_FINAL_PCT} % / +{paper.ENERGY_GAIN_MEAN_PCT} %" if is_p else "—"])
    if rows:
        lines += _table(["env", "method", "trained, end", "untrained, end", "gain, end", "trained, mean",
                         "untrained, mean", "gain, mean", "paper gain end / mean"], rows) + [""]
    else:
        lines += ["No evaluation result.", ""]
    lines += _figure_lines(figs, ("energy",), paths, used)
    return lines


def section_per_agent(eval_groups: dict, figs: dict[str, Path], paths: _Paths, used: set[str]) -> list[str]:
    lines = [SECTIONS[6], "",
             "Each agent's return per episode and the QoS it serves, summed over UEs and steps (mean ± 95 % CI "
             "over the evaluation episodes of all seeds); agent `b4` (the last) is the Proposed leader. Paper: Fig. 4 (POMDP, "
             "training; the QoS per agent of Fig. 7 has no numbers).", ""]
    for env, methods in _groups_in_order(eval_groups):
        pa = {m: g.get("per_agent") or {} for m, g in methods}
        n = max((len(v.get("return") or []) for v in pa.values()), default=0)
        if n == 0:
            continue
        header = ["agent"]
        for m in pa:
            header += [f"{_mlabel(m)} return", f"{_mlabel(m)} QoS"] + (["paper return"] if env == "pomdp" and m in paper.PER_AGENT_RETURN and m != "random" else [])
        rows = []
        for i in range(n):
            row = [f"b{i + 1}"]
            for m, v in pa.items():
                ret, qos = list(v.get("return") or []), list(v.get("qos") or [])
                row += [_pm(ret[i], ".1f") if i < len(ret) else "—", _pm(qos[i], ".2f") if i < len(qos) else "—"]
                if env == "pomdp" and m in paper.PER_AGENT_RETURN and m != "random":
                    pv = paper.PER_AGENT_RETURN[m]
                    row.append((pv[i] if n == len(pv) else None) or "—")
            rows.append(row)
        lines += [f"### {ENV_LABELS.get(env, env)}", ""] + _table(header, rows) + [""]
    lines += _figure_lines(figs, ("per_agent", "bars"), paths, used)
    return lines


def section_episode(figs: dict[str, Path], paths: _Paths, used: set[str]) -> list[str]:
    lines = [SECTIONS[7], "",
             "One evaluation episode of the trained policy: positions and coverage at t = 0, 5, …, 40 "
             "(paper Fig. 10), altitudes over time (Fig. 11), and an animation.", ""]
    rest = {k: v for k, v in figs.items() if k not in used}
    lines += _figure_lines(rest, None, paths, used)
    if not rest:
        lines += ["No episode figure (no evaluation result).", ""]
    return lines


FIGURE_KINDS = {
    "served": "UEs served per time step by each agent and by the non-agents (paper Fig. 6)",
    "energy": "agents' residual energy over the episode, trained vs untrained (paper Fig. 9)",
    "per_agent": "each agent's return and served QoS (paper Figs. 4 and 7)",
    "map": "UAV-BS positions and coverage at t = 0, 5, … (paper Fig. 10)",
    "altitude": "agents' altitude over time (paper Fig. 11)",
    "episode_gif": "animation of the same episode (GIF)",
}


def _fig_key(name: str):
    """Evaluation figures (``<env>/<method>/<kind>``) in env, method, then kind order."""
    env, method, kind = (name.split("/") + ["", "", ""])[:3]
    kinds = list(FIGURE_KINDS)
    return (curves.ENVS.index(env) if env in curves.ENVS else 9, env,
            curves.METHODS.index(method) if method in curves.METHODS else 9, method,
            kinds.index(kind) if kind in kinds else 99, name)


def _caption(name: str) -> str:
    parts = name.split("/")
    if len(parts) != 3:
        return name
    env, method, kind = parts
    return f"{_mlabel(method)}, {env.upper()}: {FIGURE_KINDS.get(kind, kind)}"


def _figure_lines(figs: dict[str, Path], keys, paths: _Paths, used: set[str]) -> list[str]:
    """Image lines for the figures whose name holds one of ``keys`` (all with ``None``) and are
    not in ``used`` (then added to it); a GIF is linked; a missing file is named, not linked."""
    lines = []
    for name in sorted(figs, key=_fig_key):
        path = Path(figs[name])
        if name in used or (keys is not None and not any(k in name.lower() for k in keys)):
            continue
        used.add(name)
        if not path.is_file():
            lines += [f"- {name}: listed by the evaluation but not found at `{path}`", ""]
            continue
        if path.suffix.lower() == ".gif":
            lines += [f"- [{_caption(name)}]({paths.link(path)})", ""]
        else:
            lines += [f"![{name}]({paths.link(path)})", "", f"*{_caption(name)}.*", ""]
    return lines


def section_flops(paths: _Paths) -> list[str]:
    lines = [SECTIONS[8], ""]
    if FLOPS_DOC.is_file():
        text = FLOPS_DOC.read_text().splitlines()
        tables, cur = [], []
        for line in text + [""]:
            if line.startswith("|"):
                cur.append(line)
            elif cur:
                tables.append(cur)
                cur = []
        if tables:
            lines += [f"Forward FLOPs per batch element and parameters of the actors, from "
                      f"[docs/flops.md]({paths.link(FLOPS_DOC)}) (`python scripts/flops.py --output docs/flops.md`), "
                      "with the paper's Table V:", ""]
            for t in tables:
                lines += t + [""]
            return lines
    lines += ["`docs/flops.md` is missing; make it with `python scripts/flops.py --output docs/flops.md`. "
              "The paper's Table V (FLOPs):", ""]
    lines += _table(["net / method", "paper"], [[k, f"{v:,}"] for k, v in paper.TABLE_V_FLOPS.items()]) + [""]
    return lines


# ---------------------------------------------------------------- driver


def write_report(sweep: Path, out: Path, *, episodes: int = 100, seed: int = 12345, device: str = "cpu",
                 reps: int = aggregates.REPS) -> tuple[Path, int]:
    """Write ``out/report.md`` for the runs under ``sweep``; ``(path, number of readable runs)``.
    Raises ``FileNotFoundError`` when ``sweep`` does not exist or holds no run directory."""
    sweep, out = Path(sweep), Path(out)
    if not sweep.is_dir():
        raise FileNotFoundError(f"{sweep}: no such directory")
    runs, unreadable = scan_runs(sweep, exclude=out)
    if not runs and not unreadable:
        raise FileNotFoundError(f"{sweep}: no run directory found (none holds a config.yaml, metrics.csv, "
                                "checkpoints/ or .hydra/)")
    log(f"{len(runs) + len(unreadable)} run director{'y' if len(runs) + len(unreadable) == 1 else 'ies'} under {sweep}: {len(runs)} readable")
    for path, reason in unreadable:
        log(f"skipped {path}: {reason}")
    evaluable, problems = inspect_runs(runs)
    for path, reasons in sorted(problems.items()):
        for reason in reasons:
            log(f"{path}: {reason}" if str(path) not in reason else reason)
    out.mkdir(parents=True, exist_ok=True)
    paths = _Paths(sweep, out)

    log("learning curves ...")
    curve_notes: list[str] = []
    figs = curves.learning_curve_figures(runs, out / "figures", notes=curve_notes)
    log(f"{len(figs)} learning-curve figure(s) in {out / 'figures'}")

    eval_notes: list[str] = []
    result = run_evaluation([r.path for r in evaluable], episodes=episodes, seed=seed, device=device,
                            out_dir=out / "evaluation", notes=eval_notes)
    for env, methods in _groups_in_order(result["groups"], evaluated_only=False):
        for m, g in methods:
            for p, reason in g.get("skipped") or []:
                log(f"evaluation skipped {p}: {reason}")
    eval_figs = {str(k): Path(v) for k, v in result["figures"].items()}

    by_group = by_env_method(runs)
    now = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    lines = [f"# Evaluation report: `{sweep}`", "",
             f"Written {now} by `python scripts/report.py {sweep} --episodes {episodes} --seed {seed} --reps {reps}`. "
             "Paper values: `uavmarl/evaluation/paper.py` (transcribed from the paper's Section V).", ""]
    lines += section_runs(by_group, unreadable, problems, result["groups"], paths)
    lines += section_curves(figs, curve_notes, paths)
    lines += section_final(result["groups"], by_group, episodes, seed, eval_notes)
    log(f"rliable aggregates ({reps} bootstrap resamples) ...")
    lines += section_aggregates(result["groups"], episodes, out / "figures", paths, reps=reps, seed=seed)
    used: set[str] = set()
    lines += section_table_iv(result["groups"], eval_figs, paths, used)
    lines += section_energy(result["groups"], eval_figs, paths, used)
    lines += section_per_agent(result["groups"], eval_figs, paths, used)
    lines += section_episode(eval_figs, paths, used)
    lines += section_flops(paths)
    report = out / "report.md"
    report.write_text("\n".join(lines).rstrip() + "\n")
    return report, len(runs)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="report.py", description=__doc__.splitlines()[0])
    p.add_argument("sweep", type=Path, metavar="SWEEP_DIR", help="a Hydra multirun directory or any directory of run directories")
    p.add_argument("--episodes", type=int, default=100, help="greedy evaluation episodes per run (default 100)")
    p.add_argument("--seed", type=int, default=12345, help="seed of the evaluation worlds (default 12345)")
    p.add_argument("--reps", type=int, default=aggregates.REPS,
                   help=f"bootstrap resamples of the rliable aggregates (default {aggregates.REPS})")
    p.add_argument("--device", default="cpu")
    p.add_argument("--out", type=Path, default=None, help="output folder (default SWEEP_DIR/report)")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    if args.reps < 1:
        p.error("--reps must be at least 1")
    out = args.out if args.out is not None else args.sweep / "report"
    progress = logging.getLogger("uavmarl.evaluation")  # evaluate_runs logs one line per run
    if not progress.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("report: evaluate %(message)s"))
        progress.addHandler(handler)
        progress.setLevel(logging.INFO)
    try:
        report, n = write_report(args.sweep, out, episodes=args.episodes, seed=args.seed, device=args.device,
                                 reps=args.reps)
    except FileNotFoundError as err:
        log(f"error: {err}")
        return 2
    if n == 0:
        log(f"error: no readable run under {args.sweep}; {report} lists why")
        return 1
    log(f"wrote {report}")
    print(report)
    return 0
