"""Greedy evaluation of trained runs (paper Section V): metrics with 95 % CIs, Table IV (UEs
served per time step), residual energy against the untrained network, per-agent return and
QoS, optionally the leader-view probe, and the episode figures:

    python scripts/evaluate.py RUN_DIR [RUN_DIR ...] --episodes 100 --seed 12345 --out DIR [--probe]

A RUN_DIR is a training run directory (its checkpoints/last.pt is evaluated), a checkpoint
file, or a sweep directory (every run below it). A random-method run evaluates uniform random
actions. Every run is evaluated in the same --episodes worlds (--seed). The tables are the
report's sections (scripts/report.py), views of one results table. With --out, that table
(episodes.csv: one row per episode; steps.csv: one row per episode and state) and the figures
(PNG, GIF) are written there, and the episode frames are logged to each group's first run's tb/
under eval/episode_frames.
"""
from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import torch

from uavmarl.evaluation.figures import write_figures
from uavmarl.evaluation.records import VIEWS, evaluate
from uavmarl.evaluation.report import communication, energy, final_results, per_agent, table_iv
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import Paths


def expand(paths: list[Path]) -> list[Path]:
    """Run directories and checkpoint files as given; a directory that is not itself a run
    (no config.yaml, no checkpoints/) but holds runs below it is replaced by those runs."""
    out = []
    for p in paths:
        if p.is_dir() and not (p / "config.yaml").exists() and not (p / "checkpoints").exists():
            below = sorted(c.parent for c in p.rglob("config.yaml") if (c.parent / "metrics.csv").exists())
            if below:
                out.extend(below)
                continue
        out.append(p)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[1:]))
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="run directories, checkpoint files or sweep directories")
    ap.add_argument("--episodes", type=int, default=100, help="greedy evaluation episodes per run (default 100)")
    ap.add_argument("--seed", type=int, default=12345, help="seed of the evaluation worlds (default 12345)")
    ap.add_argument("--out", type=Path, default=None, help="write episodes.csv, steps.csv and the figures here (default: print only)")
    ap.add_argument("--probe", action="store_true", help="also the leader-view probe (\"Does communication matter?\")")
    ap.add_argument("--device", default="cpu", help="torch device (default cpu)")
    ap.add_argument("--threads", type=int, default=None, help="torch intra-op threads (default: torch's choice)")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error("--episodes must be at least 1")
    if args.probe and args.episodes < 2:
        ap.error("--probe needs --episodes 2 or more (the shuffled view takes the others' rows from another world)")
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
        records.episodes.to_csv(args.out / "episodes.csv", index=False, float_format="%.6g")
        records.steps.to_csv(args.out / "steps.csv", index=False, float_format="%.6g")
        kinds = [(group, kind, path) for group, fig in figures.items() for kind, path in fig.items()]
        print(f"\nwrote episodes.csv, steps.csv and {len(kinds)} figure(s) in {args.out} in {time.perf_counter() - tic:.0f} s")
        for (env, method), kind, path in kinds:
            print(f"  {env}/{method} {kind}: {path}")
    return 0 if records.groups else 1


if __name__ == "__main__":
    sys.exit(main())
