"""The benchmarks and the profiler, behind one command; each writes its section of docs/benchmarks.md
(or docs/flops.md) between its markers, with the machine and the command that made it:

    python scripts/bench.py env [--num-envs 1 64 1024 4096] [--baseline-src DIR]   # env steps/s per batch size
    python scripts/bench.py train [--methods ...] [--to-quality 950 1000] [--agents 2 4 --ues 25 50]
                                                        # training frames/s, time to quality, cost as the world grows
    python scripts/bench.py profile [--methods ...] [overrides]  # where an iteration's time goes (torch.profiler)
    python scripts/bench.py overlap [--rows 16 32 256]  # the overlap raster against exact circle geometry
    python scripts/bench.py flops [--output docs/flops.md]       # forward FLOPs per network and method
    python scripts/bench.py critics [--methods ...]     # each critic's parameters, FLOPs and ms per update
    python scripts/bench.py precision [--methods ...]   # bf16 autocast beside fp32: update, acting, the physics

``python scripts/bench.py NAME --help`` lists a benchmark's options; the code is ``uavmarl/benchmarks/NAME.py``
(``profile``: ``profiler.py``).
"""
from __future__ import annotations

import importlib
import sys

MODULES = {"env": "env", "train": "train", "profile": "profiler", "overlap": "overlap", "flops": "flops", "critics": "critics",
           "precision": "precision"}


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in MODULES:
        print(__doc__, file=sys.stderr if argv and argv[0] not in ("-h", "--help") else sys.stdout)
        if argv and argv[0] not in ("-h", "--help"):
            print(f"bench: error: unknown benchmark {argv[0]!r}; one of {', '.join(MODULES)}", file=sys.stderr)
            return 2
        return 0 if argv else 2
    importlib.import_module(f"uavmarl.benchmarks.{MODULES[argv[0]]}").main(argv[1:])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
