"""A Markdown report of a sweep (``scripts/report.py``), one module per section (``SECTION_MODULES``).

``<out>/report.md`` links the learning curves and statistics under ``<out>/figures/`` and the
evaluation's figures under ``<out>/evaluation/``. A run with a missing, partial or corrupt file is
named, with the file, on stderr and in "Runs found"; the report covers whatever is readable. Exit
status 2 when ``SWEEP_DIR`` does not exist or holds no run directory, 1 when none of its runs can be
read, else 0.
"""
from __future__ import annotations

import argparse
import datetime
import logging
import sys
from pathlib import Path

from uavmarl.evaluation import aggregates, curves
from uavmarl.evaluation.figures import Figures, write_figures
from uavmarl.evaluation.records import VIEWS, Records, evaluate
from uavmarl.evaluation.report import (
    communication,
    energy,
    episode,
    final_results,
    flops_table,
    learning_curves,
    over_seeds,
    paper_claims,
    per_agent,
    runs_found,
    table_iv,
)
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import Paths
from uavmarl.evaluation.runs import scan_runs

SECTION_MODULES = (runs_found, learning_curves, final_results, over_seeds, paper_claims, communication, table_iv, energy,
                   per_agent, episode, flops_table)
SECTIONS = tuple(m.TITLE for m in SECTION_MODULES)


def log(msg: str) -> None:
    print(f"report: {msg}", file=sys.stderr, flush=True)


def run_evaluation(run_dirs: list[Path], *, episodes: int, seed: int, device: str, out_dir: Path,
                   notes: list[str]) -> tuple[Records, Figures]:
    """:func:`uavmarl.evaluation.records.evaluate` of ``run_dirs`` (every view of the leader-view probe
    with two or more episodes, and the untrained networks) and its figures in ``out_dir``; an empty
    table (with a note) when it fails, so that the rest of the report is still written."""
    if run_dirs:
        log(f"evaluating {len(run_dirs)} run(s): {episodes} greedy episodes each (seed {seed}, {device}) ...")
        try:
            records = evaluate(run_dirs, episodes=episodes, seed=seed, views=VIEWS if episodes >= 2 else ("real",),
                               device=device)
            figures = write_figures(records, out_dir)
            log("evaluation done")
            for path, reason in zip(records.skipped["run"], records.skipped["reason"]):
                log(f"evaluation skipped {path}: {reason}")
            return records, figures
        except Exception as err:  # keep the learning curves and the run list
            notes.append(f"evaluation failed: {type(err).__name__}: {err}")
            log(notes[-1])
    else:
        notes.append("no run has a readable checkpoint: nothing was evaluated")
    return evaluate([]), {}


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
    n = len(runs) + len(unreadable)
    log(f"{n} run director{'y' if n == 1 else 'ies'} under {sweep}: {len(runs)} readable")
    for path, reason in unreadable:
        log(f"skipped {path}: {reason}")
    evaluable, problems = runs_found.inspect_runs(runs)
    for path, reasons in sorted(problems.items()):
        for reason in reasons:
            log(f"{path}: {reason}" if str(path) not in reason else reason)
    out.mkdir(parents=True, exist_ok=True)

    log("learning curves ...")
    curve_notes: list[str] = []
    figs = curves.learning_curve_figures(runs, out / "figures", notes=curve_notes)
    log(f"{sum(map(len, figs.values()))} learning-curve figure(s) in {out / 'figures'}")
    eval_notes: list[str] = []
    records, figures = run_evaluation([r.path for r in evaluable], episodes=episodes, seed=seed, device=device,
                                      out_dir=out / "evaluation", notes=eval_notes)
    ctx = Context(Paths(sweep, out), episodes, seed, reps, records, figures, curves.by_env_method(runs), unreadable, problems,
                  figs, curve_notes, eval_notes)
    now = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    lines = [f"# Evaluation report: `{sweep}`", "",
             f"Written {now} by `python scripts/report.py {sweep} --episodes {episodes} --seed {seed} --reps {reps}`. "
             "Paper values: `uavmarl/evaluation/paper.py` (transcribed from the paper's Section V).", ""]
    for module in SECTION_MODULES:
        if module is over_seeds:
            log(f"rliable aggregates ({reps} bootstrap resamples) ...")
        lines += module.lines(ctx)
    report = out / "report.md"
    report.write_text("\n".join(lines).rstrip() + "\n")
    return report, len(runs)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="report.py", description="A Markdown report of a training sweep.")
    p.add_argument("sweep", type=Path, metavar="SWEEP_DIR", help="a Hydra multirun directory or any directory of run directories")
    p.add_argument("--episodes", type=int, default=100, help="greedy evaluation episodes per run (default 100)")
    p.add_argument("--seed", type=int, default=12345, help="seed of the evaluation worlds and the bootstrap (default 12345)")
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
    progress = logging.getLogger("uavmarl.evaluation")  # evaluate() logs one line per run
    if not progress.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("report: evaluate %(message)s"))
        progress.addHandler(handler)
        progress.setLevel(logging.INFO)
    try:
        report, n = write_report(args.sweep, out, episodes=args.episodes, seed=args.seed, device=args.device, reps=args.reps)
    except FileNotFoundError as err:
        log(f"error: {err}")
        return 2
    if n == 0:
        log(f"error: no readable run under {args.sweep}; {report} lists why")
        return 1
    log(f"wrote {report}")
    print(report)
    return 0
