"""Reading finished runs (``config.yaml`` + ``metrics.csv``) and summarising them over seeds."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from omegaconf import OmegaConf

from uavmarl.evaluation import shown
from uavmarl.evaluation.stats import mean_ci95
from uavmarl.run_dir import RunDir
from uavmarl.run_dir import find as find_run_dirs


@dataclass(frozen=True)
class Stat:
    """A mean and the half-width of its 95 % Student-t CI (0 for one value, NaN for none)."""

    mean: float
    ci: float

    @classmethod
    def of(cls, values) -> Stat:
        return cls(*mean_ci95([float(v) for v in values]))


@dataclass
class Run:
    path: Path
    method: str
    env: str
    seed: int
    metrics: dict[str, dict[int, float]]  # name -> step -> value
    episodes: int = 0  # trainer.episodes of its config (0: unknown)
    problems: list[str] = field(default_factory=list)  # what was wrong with its files, naming the file
    algorithm: str | None = None  # method.algorithm of its config (None: not given)

    @property
    def learns(self) -> bool:
        """False for a method without learning (``Method.learns`` of its ``method.algorithm``:
        random, spread, planner); True for the others and when the algorithm is unknown."""
        from uavmarl.methods import method_class  # here, so that reading runs needs no torchrl
        from uavmarl.schema import METHODS

        return True if self.algorithm not in METHODS else method_class(self.algorithm).learns

    @property
    def trained(self) -> int:
        """Training episodes logged so far (the last ``train/`` step; 0 if none)."""
        steps = [s for n, series in self.metrics.items() if n.startswith("train/") for s in series]
        return max(steps, default=0)

    @property
    def partial(self) -> bool:
        """Whether the run stopped before its ``trainer.episodes`` (killed, or still going)."""
        return bool(self.metrics) and self.episodes > 0 and self.trained < self.episodes

    def last(self, name: str) -> float:
        series = self.metrics.get(name, {})
        return series[max(series)] if series else math.nan

    def at(self, name: str, step: int) -> float:
        return self.metrics.get(name, {}).get(step, math.nan)


def load_run(run_dir: Path, *, require_metrics: bool = True) -> Run:
    """A run directory written by :func:`uavmarl.training.train`; errors name the bad file.

    Rows of ``metrics.csv`` that cannot be read (a line cut short by a crash, garbage) are
    skipped and described, naming the file and line, in ``Run.problems``; with
    ``require_metrics=False`` a missing ``metrics.csv`` is such a problem instead of an error."""
    run = RunDir(run_dir)
    cfg_path, csv_path = run.config, run.metrics
    for path in (cfg_path, csv_path) if require_metrics else (cfg_path,):
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (not a finished or started training run)")
    try:
        cfg = OmegaConf.load(cfg_path)
        method, env, seed = str(cfg.method.name), str(cfg.env.name), int(cfg.seed)
    except Exception as err:
        raise ValueError(f"{cfg_path}: unreadable run config ({err})") from err
    shown.remember(cfg, run_dir)
    try:
        episodes = int(OmegaConf.select(cfg, "trainer.episodes", default=0) or 0)
    except (TypeError, ValueError):
        episodes = 0
    algorithm = OmegaConf.select(cfg, "method.algorithm", default=None)
    algorithm = None if algorithm is None else str(algorithm)
    metrics: dict[str, dict[int, float]] = {}
    bad: list[int] = []
    if not csv_path.is_file():
        return Run(run_dir, method, env, seed, metrics, episodes, [f"{csv_path}: missing (no learning curves)"], algorithm)
    try:
        with open(csv_path, newline="", errors="replace") as f:
            for i, row in enumerate(csv.reader(f)):
                if i == 0 and row == ["step", "name", "value"]:
                    continue
                try:
                    if len(row) != 3 or not row[1]:
                        raise ValueError
                    step, value = int(row[0]), float(row[2])
                except ValueError:
                    bad.append(i + 1)  # a line cut short by a crash, or garbage
                    continue
                metrics.setdefault(row[1], {})[step] = value
    except (OSError, csv.Error) as err:
        raise ValueError(f"{csv_path}: unreadable ({err})") from err
    problems = []
    if bad:
        lines = ", ".join(map(str, bad[:5])) + (", ..." if len(bad) > 5 else "")
        problems.append(f"{csv_path}: {len(bad)} unreadable row(s) skipped (line {lines}; truncated or garbage)")
    if not metrics:
        problems.append(f"{csv_path}: no readable metrics")
    return Run(run_dir, method, env, seed, metrics, episodes, problems, algorithm)


def scan_runs(root: Path, exclude: Path | None = None) -> tuple[list[Run], list[tuple[Path, str]]]:
    """Every readable run under ``root`` (or ``root`` itself; a directory holding a ``config.yaml``, a
    ``metrics.csv``, a ``checkpoints/`` folder or a Hydra job's ``.hydra/``) and ``(run_dir, reason)``
    for each that is not, the reason naming the bad file; directories under ``exclude`` are left out."""
    runs, unreadable = [], []
    for d in find_run_dirs(root, started=True):
        if exclude is not None and Path(exclude).resolve() in (d.resolve(), *d.resolve().parents):
            continue
        try:
            runs.append(load_run(d, require_metrics=False))
        except (OSError, ValueError) as err:
            unreadable.append((d, str(err)))
    return runs, unreadable
