"""Greedy evaluation of trained runs (paper Section V): metrics with 95 % CIs, Table IV (UEs
served per time step), residual energy against the untrained network, per-agent return and
QoS, and the episode figures:

    python scripts/evaluate.py RUN_DIR [RUN_DIR ...] --episodes 100 --seed 12345 --out DIR

A RUN_DIR is a training run directory (its checkpoints/last.pt is evaluated), a checkpoint
file, or a sweep directory (every run below it). A random-method run evaluates uniform random
actions. Every run is evaluated in the same --episodes worlds (--seed). With --out, the
figures (PNG, GIF) and evaluation.json (the evaluation's records) are written there, and the episode
frames are logged to each group's first run's tb/ under eval/episode_frames.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from pathlib import Path

import torch

from uavmarl.evaluation import paper
from uavmarl.evaluation.evaluate import METRICS, evaluate_runs
from uavmarl.evaluation.results import Evaluation, Stat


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


DIGITS = {"support_rate": 3, "overlap": 3, "energy_mean": 3, "energy_final": 3, "discharged": 2}


def _ci(v: Stat, digits: int = 1) -> str:
    return "n/a" if math.isnan(v.mean) else f"{v.mean:.{digits}f} ± {v.ci:.{digits}f}"


def _num(v, fmt: str = "{:.1f}") -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def print_report(result: Evaluation, *, episodes: int, seed: int, file=sys.stdout) -> None:
    p = lambda *a: print(*a, file=file)  # noqa: E731
    done = result.evaluated
    p(f"\n## Metrics (greedy; mean ± 95 % CI over {episodes} episodes × runs; worlds seed {seed})\n")
    p("| group | runs | " + " | ".join(METRICS) + " |")
    p("|---|---|" + "---|" * len(METRICS))
    for g in done:
        p(f"| {g.key} | {len(g.runs)} | " + " | ".join(_ci(g.metrics[n], DIGITS.get(n, 1)) for n in METRICS) + " |")

    if done:
        p("\n## Table IV: UEs served per time step (mean over episodes; t = 0 is after reset)\n")
        p("| t | " + " | ".join(f"{g.key} agents | {g.key} non-agents" for g in done) + " |")
        p("|---|" + "---|---|" * len(done))
        times = max((g.table_iv.t for g in done), key=len)
        for i, t in enumerate(times):
            cells = []
            for g in done:
                tab = g.table_iv
                cells += [_num(tab.agents[i]), _num(tab.nonagents[i])] if i < len(tab.t) else ["", ""]
            p(f"| {t} | " + " | ".join(cells) + " |")
        p("| total: mean over all steps | " + " | ".join(
            f"{_num(g.table_iv.total_agents)} | {_num(g.table_iv.total_nonagents)}" for g in done) + " |")
        p("| total: sum of the rows above (paper's Total) | " + " | ".join(
            f"{sum(g.table_iv.agents):.1f} | {sum(g.table_iv.nonagents):.1f}" for g in done) + " |")
        in_paper = [m for m in dict.fromkeys(g.method for g in done) if m in paper.TABLE_IV]
        if in_paper:
            p("\npaper's Table IV (a single episode), agents / non-agents at t = 0, 5, ..., 40 and the sum:")
            for name in in_paper:
                tab = paper.TABLE_IV[name]
                p(f"  {name}: " + ", ".join(f"{a}/{n}" for a, n in zip(tab["agents"], tab["nonagents"]))
                  + f"; total {tab['sum_agents']}/{tab['sum_nonagents']}")

        p(f"\n## Residual energy of the agents: trained vs untrained network (paper, Proposed: "
          f"+{paper.ENERGY_GAIN_FINAL_PCT} % at the episode end, +{paper.ENERGY_GAIN_MEAN_PCT} % averaged over the episode)\n")
        p("| group | final: trained | final: untrained | final: gain | mean: trained | mean: untrained | mean: gain |")
        p("|---|---|---|---|---|---|---|")
        for g in done:
            e = g.energy
            if e is None:
                p(f"| {g.key} | {100 * g.metrics['energy_final'].mean:.1f} % (no learning) | n/a | n/a | "
                  f"{100 * g.metrics['energy_mean'].mean:.1f} % | n/a | n/a |")
                continue
            p(f"| {g.key} | {100 * e.trained_final:.1f} % | {100 * e.untrained_final:.1f} % | "
              f"{_num(e.gain_final_pct, '{:+.1f} %')} | {100 * e.trained_mean:.1f} % | "
              f"{100 * e.untrained_mean:.1f} % | {_num(e.gain_mean_pct, '{:+.2f} %')} |")

        p("\n## Per-agent return and served QoS (summed over the episode; mean ± 95 % CI)\n")
        p("| group | agent | return | QoS |")
        p("|---|---|---|---|")
        for g in done:
            n = len(g.per_agent_return)
            for m, (r, q) in enumerate(zip(g.per_agent_return, g.per_agent_qos)):
                lead = " (leader)" if g.method == "proposed" and m == n - 1 else ""
                p(f"| {g.key} | b{m + 1}{lead} | {_ci(r)} | {_ci(q)} |")

    skipped = [(g.key, s) for g in result.groups for s in g.skipped]
    if skipped:
        p("\n## Skipped runs\n")
        for key, (path, reason) in skipped:
            p(f"- {path} ({key}): {reason}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[1:]))
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="run directories, checkpoint files or sweep directories")
    ap.add_argument("--episodes", type=int, default=100, help="greedy evaluation episodes per run (default 100)")
    ap.add_argument("--seed", type=int, default=12345, help="seed of the evaluation worlds (default 12345)")
    ap.add_argument("--out", type=Path, default=None, help="write figures and evaluation.json here (default: print only)")
    ap.add_argument("--device", default="cpu", help="torch device (default cpu)")
    ap.add_argument("--threads", type=int, default=None, help="torch intra-op threads (default: torch's choice)")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error("--episodes must be at least 1")
    if args.threads:
        torch.set_num_threads(args.threads)
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    progress = logging.getLogger("uavmarl.evaluation.evaluate")
    progress.setLevel(logging.INFO)
    runs = expand(args.runs)
    print(f"evaluating {len(runs)} run(s), {args.episodes} greedy episodes each (worlds seed {args.seed})", flush=True)
    tic = time.perf_counter()
    result = evaluate_runs(runs, episodes=args.episodes, seed=args.seed, device=args.device, out_dir=args.out)
    print_report(result, episodes=args.episodes, seed=args.seed)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        json_path = args.out / "evaluation.json"
        json_path.write_text(json.dumps(result.to_json(), indent=1, allow_nan=False))
        figures = [(g.key, kind, path) for g in result.groups for kind, path in g.figures.items()]
        print(f"\nwrote {len(figures)} figure(s) and {json_path} in {time.perf_counter() - tic:.0f} s")
        for key, kind, path in figures:
            print(f"  {key} {kind}: {path}")
    return 0 if result.evaluated else 1


if __name__ == "__main__":
    sys.exit(main())
