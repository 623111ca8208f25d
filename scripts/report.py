"""A Markdown report of a training sweep: runs found, learning curves, final greedy results and
the paper's tables and figures side by side (one module per section in ``uavmarl/evaluation/report/``):

    python scripts/report.py outputs/multirun/quick [--episodes 100] [--seed 12345] [--out DIR]
"""
from __future__ import annotations

import sys

from uavmarl.evaluation.report import main

if __name__ == "__main__":
    sys.exit(main())
