"""Forward FLOPs and parameter counts of the DNN and CommNet actors and the methods (paper Table V).

    python scripts/bench.py flops                       # env defaults: 25 UEs, 4 agents, 3 non-agents
    python scripts/bench.py flops --n-agents 2 --output docs/flops.md
"""
from __future__ import annotations

import argparse
from pathlib import Path

import torch

from uavmarl.benchmarks import common as bench
from uavmarl.envs.config import load_env_config
from uavmarl.evaluation.flops import format_table, measure, render_doc


def main(argv: list[str]) -> None:
    env = load_env_config()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-ues", type=int, default=env.n_ues)
    parser.add_argument("--n-agents", type=int, default=env.n_agents)
    parser.add_argument("--n-nonagents", type=int, default=env.n_nonagents)
    parser.add_argument("--output", type=Path, default=None, help="also write the Markdown report here (e.g. docs/flops.md)")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    report = measure(args.n_ues, args.n_agents, args.n_nonagents)
    print(f"M={report.n_agents} K={report.n_nonagents} N={report.n_ues} obs_dim={report.obs_dim} "
          f"(forward FLOPs, batch size 1, matmuls only at 2 per multiply-add; paper column: the paper's own setting)")
    print(format_table(report))
    if args.output is not None:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(render_doc(report, bench.command("flops", argv)))
        print(f"wrote {args.output}")

