"""The scalars of a run: always a long-format ``metrics.csv`` (``step,name,value``, step = training
episodes so far) in the run directory, the copy the report reads whatever else ran, and one
TorchRL logger (``torchrl.record.loggers``) chosen by the ``logger`` config group:

- ``tensorboard`` (the default): ``TensorboardLogger``, events in ``<run dir>/tb``;
- ``csv``: ``CSVLogger``, one ``step,value`` file per scalar in ``<run dir>/csv/scalars/<name>.csv``;
- ``wandb``: ``WandbLogger`` (``pip install wandb``), offline by default, in ``<run dir>/wandb``;
- ``mlflow``: ``MLFlowLogger`` (``pip install mlflow``), a local SQLite store ``<run dir>/mlflow.db``
  unless ``tracking_uri`` names another.

On resume everything after the checkpoint's step is dropped where the logger allows it, so no
step is logged twice: ``metrics.csv`` and the CSV logger's files are cut back, TensorBoard purges
the later events (``purge_step``). W&B and MLflow cannot remove logged points: a resumed run logs
there as a new run, from the step after the checkpoint.
"""
from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

from torchrl.record.loggers import CSVLogger, Logger, MLFlowLogger, TensorboardLogger, WandbLogger

from uavmarl.run_dir import RunDir

BACKENDS = ("tensorboard", "csv", "wandb", "mlflow")


class PurgingTensorboardLogger(TensorboardLogger):
    """TorchRL's TensorboardLogger whose writer drops the events at or after ``purge_step``
    (``SummaryWriter(purge_step=...)``), for a resumed run."""

    def __init__(self, exp_name: str, log_dir: str, purge_step: int | None = None):
        self.purge_step = purge_step
        super().__init__(exp_name=exp_name, log_dir=log_dir)

    def _create_experiment(self):
        from torch.utils.tensorboard import SummaryWriter

        return SummaryWriter(log_dir=os.path.join(self.log_dir, self.exp_name), purge_step=self.purge_step)


class EndingMLFlowLogger(MLFlowLogger):
    """TorchRL's MLFlowLogger whose ``close`` also ends its MLflow run (that run stays the
    process's active run otherwise, and the next ``start_run`` fails)."""

    def shutdown(self, timeout: float | None = None) -> None:
        import mlflow

        super().shutdown(timeout)
        mlflow.end_run()


def cut_csv(path: Path, last_step: int, step_column: int = 0) -> None:
    """Keep the rows of the CSV file ``path`` whose ``step_column`` is at most ``last_step`` (and a
    header row, whose step is not a number); rows cut short by a crash are dropped."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    width = max(map(len, rows), default=0)
    kept = [r for i, r in enumerate(rows) if len(r) == width and (
            (i == 0 and not r[step_column].isdigit()) or (r[step_column].isdigit() and int(r[step_column]) <= last_step))]
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(kept)


def build_logger(cfg: Any, run_dir: Path, *, resume_step: int | None = None) -> Logger:
    """The TorchRL logger of the ``logger`` config node ``cfg`` (``backend`` and its options;
    ``None``: tensorboard), writing into ``run_dir``. ``ValueError`` names an unknown backend."""
    cfg = {} if cfg is None else cfg
    backend = cfg.get("backend", "tensorboard")
    if backend == "tensorboard":
        return PurgingTensorboardLogger("tb", str(run_dir), purge_step=None if resume_step is None else resume_step + 1)
    if backend == "csv":
        scalars = run_dir / "csv" / "scalars"
        for path in sorted(scalars.rglob("*.csv")) if resume_step is not None else ():
            cut_csv(path, resume_step)
        return CSVLogger("csv", log_dir=str(run_dir))
    if backend == "wandb":
        return WandbLogger(run_dir.name, offline=bool(cfg.get("offline", True)), save_dir=str(run_dir),
                           project=cfg.get("project"), log_env_packages=False)
    if backend == "mlflow":
        uri = cfg.get("tracking_uri") or f"sqlite:///{(run_dir / 'mlflow.db').resolve()}"
        return EndingMLFlowLogger(str(cfg.get("experiment", "uavmarl")), uri, tags={"run_dir": str(run_dir)},
                            artifact_location=(run_dir / "mlartifacts").resolve().as_uri())
    raise ValueError(f"logger.backend must be one of {list(BACKENDS)}, got {backend!r}")


class RunLogger:
    """``metrics.csv`` and the configured TorchRL logger of a run; ``resume_step``: the step of the
    checkpoint a resumed run continues from (``None`` for a new run)."""

    def __init__(self, run_dir: Path, cfg: Any = None, *, resume_step: int | None = None):
        self.csv_path = RunDir(run_dir).metrics
        if resume_step is not None and self.csv_path.exists():
            cut_csv(self.csv_path, resume_step)
        self.backend = build_logger(cfg, run_dir, resume_step=resume_step)
        new = not self.csv_path.exists() or self.csv_path.stat().st_size == 0
        self._csv = open(self.csv_path, "a", newline="")
        self._writer = csv.writer(self._csv)
        if new:
            self._writer.writerow(["step", "name", "value"])

    def log(self, metrics: dict[str, float], step: int) -> None:
        self.backend.log_metrics(metrics, step=step)
        self._writer.writerows([step, name, f"{value:.6g}"] for name, value in metrics.items())
        self._csv.flush()

    def close(self) -> None:
        self.backend.close()
        self._csv.close()
