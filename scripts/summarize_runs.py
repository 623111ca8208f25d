"""Final greedy-evaluation results of a sweep, per env and method, mean ± 95 % CI over seeds:

    python scripts/summarize_runs.py outputs/multirun/2026-12-14/10-00-00

"untrained" is the evaluation of the same network before training (step 0).
"""
from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

from uavmarl.evaluation.runs import find_runs, mean_ci95


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root", type=Path)
    args = p.parse_args()
    groups = defaultdict(list)
    for run in find_runs(args.root):
        groups[(run.env, run.method)].append(run)
    print("| env | method | seeds | eval return | eval support rate | untrained return | untrained support rate |")
    print("|---|---|---|---|---|---|---|")
    for (env, method), runs in sorted(groups.items()):
        cells = []
        for name, step in (("eval/return", None), ("eval/support_rate", None), ("eval/return", 0), ("eval/support_rate", 0)):
            vals = [r.last(name) if step is None else r.at(name, step) for r in runs]
            m, h = mean_ci95(vals)
            cells.append(f"{m:.3f} ± {h:.3f}" if "support" in name else f"{m:.0f} ± {h:.0f}")
        print(f"| {env} | {method} | {len(runs)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
