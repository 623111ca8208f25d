"""Atomic checkpoints that load with ``torch.load(path, weights_only=True)``."""
from __future__ import annotations

import os
from pathlib import Path

import torch
from torch.profiler import record_function


def save_checkpoint(state: dict, path: Path) -> None:
    """Write ``state`` to ``path`` through a temporary file and an atomic rename, so a killed
    run leaves either the previous checkpoint or the new one, never a partial file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with record_function("checkpoint"), open(tmp, "wb") as f:
        torch.save(state, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def resolve_checkpoint(resume: str) -> Path:
    """``resume`` is a run directory (its ``checkpoints/last.pt``) or a checkpoint file."""
    path = Path(resume).expanduser()
    if path.is_dir():
        path = path / "checkpoints" / "last.pt"
    if not path.is_file():
        raise FileNotFoundError(f"resume: no checkpoint at {path} (give a run directory with checkpoints/last.pt or a .pt file)")
    return path


def load_checkpoint(path: Path) -> dict:
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated or foreign file
        raise RuntimeError(f"resume: cannot read checkpoint {path}: {err}") from err
