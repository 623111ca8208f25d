"""The results a doc quotes, kept in the repository and regenerated from it.

    python scripts/results.py collect SWEEP_DIR results/NAME   # evaluate each run on the test worlds, keep its small files
    python scripts/results.py evaluate RUN_DIR [RUN_DIR ...] [--episodes 100 --seed 12345 --out DIR --probe]
                                                               # a look at runs: the report's tables, figures, the table
    python scripts/results.py tables results/NAME [results/OTHER ...]  # the headline tables, from those files alone
    python scripts/results.py map results/map_quick_* --figure docs/figures/observability_map.png  # the observability map
    python scripts/results.py figures                          # every figure of docs/results.md, from results/, into docs/figures/
    python scripts/results.py studies results/tuning/optuna.db # the tuning studies' trials, a table per method
    python scripts/results.py start-study DB METHOD            # a study whose first trial is METHOD's defaults

``collect`` evaluates every run directory under ``SWEEP_DIR`` (one holding a ``config.yaml`` and a
``metrics.csv``) greedily on the test worlds (``uavmarl.evaluation.records``: seed 20261218, 200
worlds, never used to choose anything), with the leader-view probe, and writes
``results/NAME/<run>/`` with its ``config.yaml``, ``metrics.csv``, ``provenance.yaml`` and
``episodes.csv`` (no checkpoint); a run that has not trained to its end is named and left out.
``evaluate`` plays runs (run directories, checkpoint files or sweep directories) greedily in
``--episodes`` worlds of ``--seed``, untrained networks beside the trained ones, and prints the
report's sections (final results, Table IV, residual energy, per agent; with ``--probe`` "Does
communication matter?"); with ``--out`` the results table (``episodes.csv``, ``steps.csv``) and the
figures go there. ``tables`` prints the Markdown tables of ``uavmarl.evaluation.tables`` and the commits the runs
were made from; given several folders, it takes their runs together (each run named
``NAME/run``), so that sweeps made from different commits can be compared while the commits
stay named. ``studies`` prints the trials of every study in an Optuna storage file
(``uavmarl.evaluation.studies``).
"""
from __future__ import annotations

import argparse
import logging
import shutil
import sys
import time
from pathlib import Path

import torch
import yaml

from uavmarl.evaluation import doc_figures, observability, studies, tables
from uavmarl.evaluation.figures import write_figures
from uavmarl.evaluation.records import TEST_EPISODES, TEST_SEED, VIEWS, evaluate
from uavmarl.evaluation.report import communication, energy, final_results, per_agent, table_iv
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import Paths
from uavmarl.evaluation.runs import scan_runs
from uavmarl.run_dir import RunDir
from uavmarl.run_dir import find as find_run_dirs


def collect(sweep: Path, dest: Path, *, episodes: int, seed: int, device: str, new_only: bool = False) -> int:
    found, unreadable = scan_runs(sweep, exclude=dest)
    for path, reason in unreadable:
        print(f"results: {path}: left out ({reason})", file=sys.stderr, flush=True)
    runs = [r for r in found if r.metrics]
    if not runs:
        print(f"results: error: no run directory (with a config.yaml and a metrics.csv) under {sweep}", file=sys.stderr)
        return 2
    dest.mkdir(parents=True, exist_ok=True)
    for i, run in enumerate(runs, 1):
        out = dest / run.path.relative_to(sweep).as_posix().replace("/", "_")
        if run.partial:
            print(f"results: [{i}/{len(runs)}] {run.path}: not finished, left out", file=sys.stderr, flush=True)
            continue
        if new_only and (out / RunDir.EPISODES).exists():
            continue
        tic = time.perf_counter()
        records = evaluate([run.path], episodes=episodes, seed=seed, views=VIEWS, untrained=False, device=device)
        if len(records.skipped):
            print(f"results: [{i}/{len(runs)}] {run.path}: left out ({records.skipped['reason'].iloc[0]})", file=sys.stderr, flush=True)
            continue
        table = records.episodes.drop(columns="run")  # the folder names the run
        out.mkdir(exist_ok=True)
        for name in RunDir.KEPT:
            if (run.path / name).exists():
                shutil.copy2(run.path / name, out / name)
        table.to_csv(out / RunDir.EPISODES, index=False, float_format="%.6g")
        real = table[table["view"] == "real"]["return"].mean()
        print(f"results: [{i}/{len(runs)}] {run.path}: return {real:.1f} on {episodes} worlds of seed {seed} "
              f"({time.perf_counter() - tic:.0f} s) -> {out}", file=sys.stderr, flush=True)
    return 0


def expand(paths: list[Path]) -> list[Path]:
    """Run directories and checkpoint files as given; a directory that is not itself a run
    (no config.yaml, no checkpoints/) but holds runs below it is replaced by those runs."""
    out = []
    for p in paths:
        run = RunDir(p)
        below = find_run_dirs(p) if p.is_dir() and not run.config.exists() and not run.checkpoints.exists() else []
        out.extend(below or [p])
    return out


def look(args: argparse.Namespace) -> int:
    """``evaluate``: the report's sections for ``args.runs`` (module docstring); 1 if none was evaluated."""
    if args.threads:
        torch.set_num_threads(args.threads)
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    logging.getLogger("uavmarl.evaluation.records").setLevel(logging.INFO)
    runs = expand(args.runs)
    print(f"evaluating {len(runs)} run(s), {args.episodes} greedy episodes each (worlds seed {args.seed})", flush=True)
    tic = time.perf_counter()
    records = evaluate(runs, episodes=args.episodes, seed=args.seed, views=VIEWS if args.probe else ("real",), device=args.device)
    figures = write_figures(records, args.out) if args.out is not None else {}
    out = args.out if args.out is not None else Path.cwd()
    ctx = Context(Paths(out, out), args.episodes, args.seed, 0, records, figures)
    sections = [final_results.evaluated, table_iv.lines, energy.lines, per_agent.lines] + ([communication.lines] if args.probe else [])
    print("\n" + "\n".join(line for section in sections for line in section(ctx)).rstrip())
    if len(records.skipped):
        print("\n## Skipped runs\n")
        for row in records.skipped.itertuples():
            print(f"- {row.run} ({row.env}/{row.method}): {row.reason}")
    if args.out is not None:
        records.episodes.to_csv(RunDir(args.out).episodes, index=False, float_format="%.6g")
        records.steps.to_csv(args.out / "steps.csv", index=False, float_format="%.6g")
        kinds = [(group, kind, path) for group, fig in figures.items() for kind, path in fig.items()]
        print(f"\nwrote episodes.csv, steps.csv and {len(kinds)} figure(s) in {args.out} in {time.perf_counter() - tic:.0f} s")
        for (env, method), kind, path in kinds:
            print(f"  {env}/{method} {kind}: {path}")
    return 0 if records.groups else 1


def commits(folder: Path, named: bool = False) -> list[str]:
    """One line per distinct (commit, dirty) the runs under ``folder`` were made from, and the runs
    that recorded none; each after the folder's path when ``named``."""
    seen: dict[str, int] = {}
    for run in sorted(p.parent for p in Path(folder).glob(f"*/{RunDir.EPISODES}")):
        f = RunDir(run).provenance
        if f.exists():
            p = yaml.safe_load(f.read_text())
            key = f"`{p.get('commit')}`{' (dirty tree)' if p.get('dirty') else ''}"
        else:
            key = "no provenance.yaml (a run made before provenance was recorded)"
        seen[key] = seen.get(key, 0) + 1
    return [f"- {f'{folder}: ' if named else ''}{k}: {n} run(s)" for k, n in seen.items()]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="results.py", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect", help="evaluate a sweep's runs on the test worlds and keep their small files")
    c.add_argument("sweep", type=Path)
    c.add_argument("dest", type=Path)
    c.add_argument("--episodes", type=int, default=TEST_EPISODES)
    c.add_argument("--seed", type=int, default=TEST_SEED)
    c.add_argument("--device", default="cpu")
    c.add_argument("--new-only", action="store_true", help="leave the runs already collected into DEST as they are")
    e = sub.add_parser("evaluate", help="play runs greedily and print the report's tables (a look, not the results table)")
    e.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="run directories, checkpoint files or sweep directories")
    e.add_argument("--episodes", type=int, default=100, help="greedy evaluation episodes per run (default 100)")
    e.add_argument("--seed", type=int, default=12345, help="seed of the evaluation worlds (default 12345)")
    e.add_argument("--out", type=Path, default=None, help="write episodes.csv, steps.csv and the figures here (default: print only)")
    e.add_argument("--probe", action="store_true", help="also the leader-view probe (\"Does communication matter?\")")
    e.add_argument("--device", default="cpu", help="torch device (default cpu)")
    e.add_argument("--threads", type=int, default=None, help="torch intra-op threads (default: torch's choice)")
    t = sub.add_parser("tables", help="print the headline tables of one results folder, or of several together")
    t.add_argument("folders", type=Path, nargs="+")
    t.add_argument("--only", nargs="+", default=(), choices=[view.__name__ for _, view in tables.SECTIONS],
                   help="print these sections alone")
    m = sub.add_parser("map", help="the observability map: return, communication gains and listening per radius "
                       "(one results folder per scenario)")
    m.add_argument("folders", type=Path, nargs="+")
    m.add_argument("--figure", type=Path, help="also draw the map's figure here (PNG)")
    f = sub.add_parser("figures", help="draw the figures of docs/results.md from results/ into docs/figures/ (PNG and its points, CSV)")
    f.add_argument("names", nargs="*", default=list(doc_figures.DOC_FIGURES), help=f"default: all ({', '.join(doc_figures.DOC_FIGURES)})")
    f.add_argument("--results", type=Path, default=Path("results"))
    f.add_argument("--out", type=Path, default=Path("docs") / "figures")
    s = sub.add_parser("studies", help="print the trials of the tuning studies in an Optuna storage file")
    s.add_argument("db", type=Path)
    st = sub.add_parser("start-study", help="create METHOD's study in DB, its first trial the shipped defaults; "
                        "then run it with: scripts/train.py -m method=METHOD +hparams=METHOD hydra.sweeper.storage=sqlite:///DB")
    st.add_argument("db", type=Path)
    st.add_argument("method")
    st.add_argument("--hparams", help="the search space in configs/hparams/ (default: METHOD)")
    args = p.parse_args(argv)
    if args.command == "start-study":
        try:
            defaults = studies.start(args.db, args.method, args.hparams)
        except ValueError as err:
            print(f"results: error: {err}", file=sys.stderr)
            return 2
        print(f"{args.db}: study {args.method}, first trial: " + " ".join(f"{k}={v}" for k, v in defaults.items()))
        return 0
    if args.command == "evaluate":
        if args.episodes < 1:
            p.error("--episodes must be at least 1")
        if args.probe and args.episodes < 2:
            p.error("--probe needs --episodes 2 or more (the shuffled view takes the others' rows from another world)")
        return look(args)
    if args.command == "collect":
        if args.episodes < 2:
            p.error("--episodes must be at least 2 (the shuffled view takes the others' rows from another world)")
        if not args.sweep.is_dir():
            p.error(f"{args.sweep}: no such directory")
        return collect(args.sweep, args.dest, episodes=args.episodes, seed=args.seed, device=args.device, new_only=args.new_only)
    try:
        if args.command == "figures":
            for path in doc_figures.draw(args.results, args.out, args.names):
                print(f"{path} (points: {path.with_suffix('.csv')})")
            return 0
        if args.command == "studies":
            print(studies.render(args.db), end="")
            return 0
        if args.command == "map":
            df = tables.load(*args.folders)
            print(observability.render(df), end="")
            if args.figure:
                print(f"\nfigure: {observability.figure(df, args.figure)}")
        else:
            print(tables.render(tuple(args.folders), tuple(args.only)), end="")
    except (FileNotFoundError, ValueError) as err:
        print(f"results: error: {err}", file=sys.stderr)
        return 2
    print("\nMade from:\n" + "\n".join(line for folder in args.folders for line in commits(folder, len(args.folders) > 1)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
