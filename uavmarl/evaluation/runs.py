"""Reading finished runs (``config.yaml`` + ``metrics.csv``) and summarising them over seeds."""
from __future__ import annotations

import csv
import math
import statistics
from dataclasses import dataclass
from pathlib import Path

from omegaconf import OmegaConf

# two-sided 95 % quantiles of Student's t for 1..30 degrees of freedom
_T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


def mean_ci95(values: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95 % Student-t confidence interval (0 for one value);
    NaNs (missing values) are left out."""
    values = [v for v in values if not math.isnan(v)]
    n = len(values)
    if n == 0:
        return math.nan, math.nan
    mean = statistics.fmean(values)
    if n == 1:
        return mean, 0.0
    t = _T95[n - 2] if n - 1 <= len(_T95) else 1.96
    return mean, t * statistics.stdev(values) / math.sqrt(n)


@dataclass
class Run:
    path: Path
    method: str
    env: str
    seed: int
    metrics: dict[str, dict[int, float]]  # name -> step -> value

    def last(self, name: str) -> float:
        series = self.metrics.get(name, {})
        return series[max(series)] if series else math.nan

    def at(self, name: str, step: int) -> float:
        return self.metrics.get(name, {}).get(step, math.nan)


def load_run(run_dir: Path) -> Run:
    """A run directory written by :func:`uavmarl.training.train`; errors name the bad file."""
    cfg_path, csv_path = run_dir / "config.yaml", run_dir / "metrics.csv"
    for path in (cfg_path, csv_path):
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (not a finished or started training run)")
    try:
        cfg = OmegaConf.load(cfg_path)
        method, env, seed = str(cfg.method.name), str(cfg.env.name), int(cfg.seed)
    except Exception as err:
        raise ValueError(f"{cfg_path}: unreadable run config ({err})") from err
    metrics: dict[str, dict[int, float]] = {}
    with open(csv_path, newline="") as f:
        for i, row in enumerate(csv.reader(f)):
            if i == 0 or len(row) != 3:
                continue  # header, or a line cut short by a crash
            try:
                metrics.setdefault(row[1], {})[int(row[0])] = float(row[2])
            except ValueError:
                continue
    return Run(run_dir, method, env, seed, metrics)


def find_runs(root: Path) -> list[Run]:
    """Every run under ``root`` (a run directory or a sweep directory)."""
    return [load_run(p.parent) for p in sorted(Path(root).rglob("metrics.csv"))]
