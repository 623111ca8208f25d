"""Scalars to TensorBoard and to a long-format CSV (``step,name,value``) in the run directory.

On resume both are cut back to the checkpoint's step, so no step is logged twice.
"""
from __future__ import annotations

import csv
from pathlib import Path

from torch.utils.tensorboard import SummaryWriter


class RunLogger:
    def __init__(self, run_dir: Path, *, resume_step: int | None = None):
        self.csv_path = run_dir / "metrics.csv"
        if resume_step is not None and self.csv_path.exists():
            with open(self.csv_path, newline="") as f:
                rows = [r for r in csv.reader(f)]
            kept = [rows[0]] + [r for r in rows[1:] if len(r) == 3 and int(r[0]) <= resume_step]
            with open(self.csv_path, "w", newline="") as f:
                csv.writer(f).writerows(kept)
        new = not self.csv_path.exists()
        self._csv = open(self.csv_path, "a", newline="")
        self._writer = csv.writer(self._csv)
        if new:
            self._writer.writerow(["step", "name", "value"])
        purge = None if resume_step is None else resume_step + 1
        self.tb = SummaryWriter(log_dir=str(run_dir / "tb"), purge_step=purge)

    def log(self, metrics: dict[str, float], step: int) -> None:
        for name, value in metrics.items():
            self.tb.add_scalar(name, value, step)
            self._writer.writerow([step, name, f"{value:.6g}"])
        self._csv.flush()

    def close(self) -> None:
        self.tb.close()
        self._csv.close()
