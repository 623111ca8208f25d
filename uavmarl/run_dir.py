"""A run directory: the one place that spells its layout, and the one way runs are found.

Training writes ``config.yaml`` (the composed config), ``metrics.csv`` (``step,name,value``),
``provenance.yaml`` (commit, dirty tree, versions), ``tb/`` (TensorBoard) and
``checkpoints/last.pt`` with its replay buffer beside it (``uavmarl.training.checkpoint``); a results
folder keeps ``config.yaml``, ``metrics.csv``, ``provenance.yaml``, ``episodes.csv`` (the run's
greedy episodes on the test worlds) and ``steps.csv`` (their means per time step) per run. Standard library only, so that reading runs needs no
torch.
"""
from __future__ import annotations

import contextlib
import shutil
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class RunDir:
    """The files of the run at ``path``."""

    path: Path

    CONFIG = "config.yaml"
    METRICS = "metrics.csv"
    PROVENANCE = "provenance.yaml"
    EPISODES = "episodes.csv"
    STEPS = "steps.csv"
    CHECKPOINTS = "checkpoints"
    LAST = "last.pt"
    KEPT = (CONFIG, METRICS, PROVENANCE)  # what a results folder keeps of a run, beside its episodes

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))

    @classmethod
    def of(cls, path: Path) -> RunDir:
        """The run a directory is, or a checkpoint file belongs to (``.../run/checkpoints/last.pt`` -> ``.../run``)."""
        path = Path(path)
        if path.is_dir() or path.suffix != ".pt":
            return cls(path)
        return cls(path.parent.parent if path.parent.name == cls.CHECKPOINTS else path.parent)

    config = property(lambda self: self.path / self.CONFIG)
    metrics = property(lambda self: self.path / self.METRICS)
    provenance = property(lambda self: self.path / self.PROVENANCE)
    episodes = property(lambda self: self.path / self.EPISODES)
    steps = property(lambda self: self.path / self.STEPS)
    checkpoints = property(lambda self: self.path / self.CHECKPOINTS)
    last_checkpoint = property(lambda self: self.path / self.CHECKPOINTS / self.LAST)
    tb = property(lambda self: self.path / "tb")


def find(root: Path, *, started: bool = False) -> list[Path]:
    """The run directories under ``root`` (or ``root`` itself), sorted: those holding a ``config.yaml``
    and a ``metrics.csv``; with ``started``, also any holding one of them, a ``checkpoints/`` folder or
    a Hydra job's ``.hydra/`` (a run that crashed early, to be named as such)."""
    root = Path(root)
    if not started:
        return sorted(p.parent for p in root.rglob(RunDir.CONFIG) if (p.parent / RunDir.METRICS).is_file())
    found = set()
    for pattern in (RunDir.CONFIG, RunDir.METRICS, RunDir.CHECKPOINTS, ".hydra"):
        found.update(p.parent for p in root.rglob(pattern) if ".hydra" not in p.parent.parts)
    return sorted(found)


def results_files(folder: Path, name: str = RunDir.EPISODES) -> list[Path]:
    """The ``name`` files (``episodes.csv``, ``steps.csv``) of a results folder's runs, or of one
    run folder given alone; ``FileNotFoundError`` telling a missing folder from one with no run."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such folder")
    if (folder / name).is_file():
        return [folder / name]
    files = sorted(folder.glob(f"*/{name}"))
    if not files:
        raise FileNotFoundError(f"{folder}: no run in this folder holds {name} (made by scripts/results.py collect)")
    return files


HYDRA_ONLY = {".hydra", "train.log"}  # what Hydra writes into a job's folder before the job runs


def remove_if_bare(path: Path) -> bool:
    """Remove ``path`` if it holds nothing but what Hydra made for a job (``.hydra/``, an empty
    ``train.log``): the folder of a run that failed before any work, or of a ``resume=`` job that
    continued another run's folder; then the parents it leaves empty, up to two (``outputs/DATE/``)
    and never the working directory. Whether it was removed."""
    path = Path(path)
    if not path.is_dir():
        return False
    entries = {p.name for p in path.iterdir()}
    log = path / "train.log"
    if not entries <= HYDRA_ONLY or (log.is_file() and log.stat().st_size > 0):
        return False
    shutil.rmtree(path)
    for parent in path.resolve().parents[:2]:
        if parent == Path.cwd().resolve() or any(parent.iterdir()):
            break
        with contextlib.suppress(OSError):
            parent.rmdir()
    return True
