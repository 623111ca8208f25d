"""The results a doc quotes, kept in the repository and regenerated from it.

    python scripts/results.py collect SWEEP_DIR results/NAME   # evaluate each run on the test worlds, keep its small files
    python scripts/results.py tables results/NAME [results/OTHER ...]  # the headline tables, from those files alone
    python scripts/results.py report results/NAME [...] [--out DIR]    # a report with figures, from those files alone
    python scripts/results.py map results/map_quick_* --figure docs/figures/observability_map.png  # the observability map
    python scripts/results.py budget results/A results/B [--figure F.png]  # side by side at equal frames and wall time
    python scripts/results.py figures                          # every figure of docs/results.md, from results/, into docs/figures/
    python scripts/results.py findings                         # the three findings docs/results.md opens with
    python scripts/results.py episode RUN_DIR [--out DIR]      # the maps and animation of one test world played by a run
    python scripts/results.py studies results/tuning/optuna.db [--only STUDY ...]  # the tuning studies' trials, a table per study
    python scripts/results.py start-study DB METHOD            # a study whose first trial is METHOD's defaults

``collect`` is the one evaluation: it plays every run directory under ``SWEEP_DIR`` (one holding a
``config.yaml`` and a ``metrics.csv``) greedily on the test worlds (``uavmarl.evaluation.records``:
seed 20261218, 200 worlds, never used to choose anything), with the leader-view probe and the
untrained network beside the trained one, and writes ``results/NAME/<run>/`` with its
``config.yaml``, ``metrics.csv``, ``provenance.yaml``, ``episodes.csv`` and ``steps.csv`` (no
checkpoint); a run that has not trained to its end is named and left out. A run without a
checkpoint that already holds those two tables of the same worlds (a BenchMARL run, which plays
them itself in its own venv: ``scripts/run_benchmarl.py``) is kept as it is. Every other command reads
those files: ``tables`` prints the Markdown tables of ``uavmarl.evaluation.tables`` and the commits
the runs were made from (given several folders, their runs together, each named ``NAME/run``);
``report`` writes them with the learning curves, rliable's aggregates, Table IV, the residual energy
and their figures (``uavmarl.evaluation.report``). ``episode`` draws a picture of a policy, no
statistic. ``studies`` prints the trials of every study in an Optuna storage file
(``uavmarl.tuning``).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

import pandas as pd
import torch

from uavmarl import tuning
from uavmarl.envs.rollout import TEST_EPISODES, TEST_SEED
from uavmarl.evaluation import aggregates, budget, doc_figures, findings, observability, tables
from uavmarl.evaluation.figures import episode_figures
from uavmarl.evaluation.records import VIEWS, evaluate
from uavmarl.evaluation.report import commits, write_report
from uavmarl.evaluation.runs import scan_runs
from uavmarl.evaluation.views import select
from uavmarl.notices import one_line_warnings
from uavmarl.run_dir import RunDir
from uavmarl.schema.run import AUTO, check_num_threads
from uavmarl.training.threads import resolve_num_threads


def collect(sweep: Path, dest: Path, *, episodes: int, seed: int, device: str, new_only: bool = False) -> int:
    """Score every finished run under ``sweep`` on ``episodes`` worlds of ``seed`` into ``dest``."""
    found, unreadable = scan_runs(sweep, exclude=dest)
    for path, reason in unreadable:
        print(f"results: {path}: left out ({reason})", file=sys.stderr, flush=True)
    runs = [r for r in found if r.metrics]
    if not runs:
        print(f"results: error: no run directory (with a config.yaml and a metrics.csv) under {sweep}", file=sys.stderr)
        return 2
    dest.mkdir(parents=True, exist_ok=True)
    for i, run in enumerate(runs, 1):
        rel = run.path.relative_to(sweep).as_posix()
        out = dest / (run.path.resolve().name if rel == "." else rel.replace("/", "_"))  # a sweep that is one run
        where = f"results: [{i}/{len(runs)}] {run.path}"
        if run.partial:
            print(f"{where}: not finished, left out", file=sys.stderr, flush=True)
        elif not (new_only and (out / RunDir.EPISODES).exists()):
            tic = time.perf_counter()
            played, why = _score(run, episodes=episodes, seed=seed, device=device)
            if played is None:
                print(f"{where}: left out ({why})", file=sys.stderr, flush=True)
                continue
            real = _keep(run, out, *played)
            print(f"{where}: return {real:.1f} on {episodes} worlds of seed {seed} ({time.perf_counter() - tic:.0f} s) -> {out}",
                  file=sys.stderr, flush=True)
    return 0


def _score(run, *, episodes: int, seed: int, device: str):
    """``((episodes table, steps table), None)`` of ``run`` on the test worlds, or ``(None, why not)``.
    A run without a checkpoint that played them itself (a BenchMARL run) keeps its own tables."""
    own = RunDir(run.path)
    if not own.last_checkpoint.exists() and own.episodes.exists() and own.steps.exists():
        table, steps = pd.read_csv(own.episodes), pd.read_csv(own.steps)
        played = select(table)
        worlds, seeds = played["episode"].nunique(), sorted(set(played["worlds_seed"]))
        if seeds != [seed] or worlds != episodes:
            return None, (f"its own episodes.csv holds {worlds} worlds of seed {', '.join(map(str, seeds))}, "
                          f"not {episodes} of seed {seed}")
        return (table, steps), None
    records = evaluate([run.path], episodes=episodes, seed=seed, views=VIEWS, device=device)
    if len(records.skipped):
        return None, records.skipped["reason"].iloc[0]
    return (records.episodes.drop(columns="run"), records.steps.drop(columns="run")), None  # the folder names the run


def _keep(run, out: Path, table: pd.DataFrame, steps: pd.DataFrame) -> float:
    """``run``'s small files and its two tables into ``out``; its trained return on the real view."""
    out.mkdir(exist_ok=True)
    for name in RunDir.KEPT:
        if (run.path / name).exists():
            shutil.copy2(run.path / name, out / name)
    table.to_csv(out / RunDir.EPISODES, index=False, float_format="%.6g")
    steps.to_csv(out / RunDir.STEPS, index=False, float_format="%.6g")
    return select(table)["return"].mean()


def _threads(text: str) -> int | str:
    """``--threads``: ``auto`` or an int >= 1, the rule of ``trainer.num_threads`` (``check_num_threads``)."""
    value = int(text) if text.lstrip("-").isdigit() else text
    try:
        check_num_threads(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be '{AUTO}' or an integer >= 1, got {text!r}") from None
    return value


THREADS_HELP = (f"torch threads (default {AUTO}: as trainer.num_threads=auto, one thread where other work holds "
                "the cores; several threads on busy cores make scoring many times slower)")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="results.py", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect", help="evaluate a sweep's runs on the test worlds and keep their small files")
    c.add_argument("sweep", type=Path, help="a folder of runs, or one run folder")
    c.add_argument("dest", type=Path)
    c.add_argument("--episodes", type=int, default=TEST_EPISODES)
    c.add_argument("--seed", type=int, default=TEST_SEED)
    c.add_argument("--device", default="cpu")
    c.add_argument("--new-only", action="store_true", help="leave the runs already collected into DEST as they are")
    c.add_argument("--threads", type=_threads, default=AUTO, help=THREADS_HELP)
    r = sub.add_parser("report", help="a Markdown report with figures of results folders, from their files alone")
    r.add_argument("folders", type=Path, nargs="+")
    r.add_argument("--out", type=Path, default=None, help="output folder (default: outputs/report/<first folder's name>)")
    r.add_argument("--reps", type=int, default=aggregates.REPS, help=f"bootstrap resamples of rliable (default {aggregates.REPS})")
    ep = sub.add_parser("episode", help="the maps, altitude and animation of one test world played by a run's last checkpoint")
    ep.add_argument("run", type=Path, metavar="RUN_DIR")
    ep.add_argument("--out", type=Path, default=Path("outputs") / "episode")
    ep.add_argument("--seed", type=int, default=TEST_SEED, help="seed of the worlds (default: the test worlds)")
    ep.add_argument("--device", default="cpu")
    ep.add_argument("--threads", type=_threads, default=AUTO, help=THREADS_HELP)
    t = sub.add_parser("tables", help="print the headline tables of one results folder, or of several together")
    t.add_argument("folders", type=Path, nargs="+")
    t.add_argument("--only", nargs="+", default=(), choices=[view.__name__ for _, view in tables.SECTIONS],
                   help="print these sections alone")
    m = sub.add_parser("map", help="the observability map: return, communication gains and listening per radius "
                       "(one results folder per scenario)")
    m.add_argument("folders", type=Path, nargs="+")
    m.add_argument("--figure", type=Path, help="also draw the map's figure here (PNG)")
    b = sub.add_parser("budget", help="learners side by side at equal frames and equal wall time: frames, training minutes, "
                       "frames/s, test return, curves")
    b.add_argument("folders", type=Path, nargs="+")
    b.add_argument("--figure", type=Path, help="also draw the return against frames and against minutes here (PNG)")
    fi = sub.add_parser("findings", help="the three findings docs/results.md opens with, each with its interval")
    fi.add_argument("--results", type=Path, default=Path("results"))
    f = sub.add_parser("figures", help="draw the figures of docs/results.md from results/ into docs/figures/ (PNG and its points, CSV)")
    f.add_argument("names", nargs="*", default=list(doc_figures.DOC_FIGURES), help=f"default: all ({', '.join(doc_figures.DOC_FIGURES)})")
    f.add_argument("--results", type=Path, default=Path("results"))
    f.add_argument("--out", type=Path, default=Path("docs") / "figures")
    s = sub.add_parser("studies", help="print the trials of the tuning studies in an Optuna storage file")
    s.add_argument("db", type=Path)
    s.add_argument("--only", nargs="+", metavar="STUDY", help="these studies only (default: every study in DB)")
    st = sub.add_parser("start-study", help="create METHOD's study in DB, its first trial the shipped defaults; "
                        "then run it with: scripts/train.py -m method=METHOD +hparams=METHOD hydra.sweeper.storage=sqlite:///DB")
    st.add_argument("db", type=Path)
    st.add_argument("method")
    st.add_argument("--hparams", help="the search space in configs/hparams/ (default: METHOD)")
    return p


def _collect(args, p) -> int:
    if args.episodes < 2:
        p.error("--episodes must be at least 2 (the shuffled view takes the others' rows from another world)")
    if not args.sweep.is_dir():
        p.error(f"{args.sweep}: no such directory")
    return collect(args.sweep, args.dest, episodes=args.episodes, seed=args.seed, device=args.device, new_only=args.new_only)


def _start_study(args, p) -> int:
    defaults = tuning.start(args.db, args.method, args.hparams)
    print(f"{args.db}: study {args.method}, first trial: " + " ".join(f"{k}={v}" for k, v in defaults.items()))
    return 0


def _episode(args, p) -> int:
    for kind, path in episode_figures(args.run, args.out, seed=args.seed, device=args.device).items():
        print(f"{kind}: {path}")
    return 0


def _figures(args, p) -> int:
    for path in doc_figures.draw(args.results, args.out, args.names):
        print(f"{path} (points: {path.with_suffix('.csv')})")
    return 0


def _report(args, p) -> int:
    if args.reps < 1:
        p.error("--reps must be at least 1")
    print(write_report(args.folders, args.out or Path("outputs") / "report" / args.folders[0].resolve().name, reps=args.reps))
    return 0


def _made_from(folders) -> None:
    print("\nMade from:\n" + "\n".join(line for folder in folders for line in commits(folder, len(folders) > 1)))


def _view(load, render, draw):
    """A command that prints a view of its folders (and draws its figure with ``--figure``), then their commits."""
    def run(args, p) -> int:
        data = load(args.folders)
        print(render(data), end="")
        if args.figure:
            print(f"\nfigure: {draw(data, args.figure)}")
        _made_from(args.folders)
        return 0
    return run


def _studies(args, p) -> int:
    print(tuning.render(args.db, args.only), end="")
    return 0


def _tables(args, p) -> int:
    print(tables.render(tuple(args.folders), tuple(args.only)), end="")
    _made_from(args.folders)
    return 0


def _findings(args, p) -> int:
    print(findings.render(args.results), end="")
    return 0


COMMANDS = {
    "collect": _collect, "start-study": _start_study, "episode": _episode, "figures": _figures, "report": _report,
    "studies": _studies,
    "budget": _view(budget.runs_table, budget.render, budget.figure),
    "map": _view(lambda folders: tables.load(*folders), observability.render, observability.figure),
    "tables": _tables, "findings": _findings,
}


def main(argv: list[str] | None = None) -> int:
    p = parser()
    args = p.parse_args(argv)
    if args.command in ("collect", "episode"):  # the commands that play policies
        torch.set_num_threads(resolve_num_threads(args.threads))
    try:
        return COMMANDS[args.command](args, p)
    except (FileNotFoundError, ValueError) as err:
        print(f"results: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    one_line_warnings()
    sys.exit(main())
