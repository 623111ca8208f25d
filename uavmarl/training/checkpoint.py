"""Checkpoints of a training run, exact enough to continue it as if it had never stopped.

A checkpoint is two things in ``<run dir>/checkpoints/``:

- ``last.pt``: the iteration, the method's state (networks, optimiser, exploration, target
  schedule), every random generator in use and the config; it loads with
  ``torch.load(path, weights_only=True)``;
- ``buffer-<iteration>/``: the replay buffer as TorchRL writes it
  (``TensorDictReplayBuffer.dumps``: storage, sampler, writer cursor), named by ``last.pt``'s
  ``"buffer"`` entry.

Both are written atomically and in this order: the buffer into ``buffer-<iteration>.tmp/``,
renamed to ``buffer-<iteration>/`` once complete, then ``last.pt`` through a temporary file and
a rename, then the buffer directories ``last.pt`` no longer names are removed. A run killed at
any moment therefore leaves a ``last.pt`` whose buffer directory is complete and of the same
iteration; leftovers of an interrupted write are removed by the next checkpoint.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import torch
from torch.profiler import record_function

BUFFER_PREFIX = "buffer-"
TMP_SUFFIX = ".tmp"


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def save_checkpoint(state: dict, path: Path) -> None:
    """Write ``state`` to ``path`` through a temporary file and an atomic rename, so a killed
    run leaves either the previous checkpoint or the new one, never a partial file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + TMP_SUFFIX)
    with record_function("checkpoint"), open(tmp, "wb") as f:
        torch.save(state, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def buffer_name(iteration: int) -> str:
    return f"{BUFFER_PREFIX}{iteration:06d}"


def dump_buffer(buffer, directory: Path, iteration: int) -> str:
    """``buffer.dumps`` into ``directory/buffer-<iteration>/`` atomically (a temporary directory,
    every file synced, then a rename); returns the directory's name, for the checkpoint."""
    directory.mkdir(parents=True, exist_ok=True)
    name = buffer_name(iteration)
    final, tmp = directory / name, directory / (name + TMP_SUFFIX)
    with record_function("checkpoint_buffer"):
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            buffer.dumps(tmp)
            for root, _, files in os.walk(tmp):
                for file in files:
                    with open(os.path.join(root, file), "rb") as f:
                        os.fsync(f.fileno())
                _fsync_dir(Path(root))
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)  # a full disk leaves nothing half-written behind
            raise
        # a directory of this iteration is a leftover of a run killed before its last.pt was
        # written (the current last.pt names an earlier iteration): replace it
        shutil.rmtree(final, ignore_errors=True)
        os.rename(tmp, final)
        _fsync_dir(directory)
    return name


def prune_buffers(directory: Path, keep: str | None) -> None:
    """Remove the buffer directories of ``directory`` other than ``keep`` (the one ``last.pt``
    names), and temporaries of interrupted writes."""
    if not directory.is_dir():
        return
    for entry in directory.iterdir():
        if entry.name.startswith(BUFFER_PREFIX) and entry.name != keep:
            shutil.rmtree(entry, ignore_errors=True)
        elif entry.name.endswith(TMP_SUFFIX) and entry.is_file():
            entry.unlink(missing_ok=True)


def load_buffer(buffer, directory: Path, name: str) -> None:
    """``buffer.loads`` from ``directory/name``, the buffer directory a checkpoint names."""
    path = directory / name
    if not (path / "buffer_metadata.json").is_file():
        raise FileNotFoundError(f"resume: the checkpoint's replay buffer {path} is missing or incomplete")
    buffer.loads(path)


def seed_from_state(state: torch.Tensor) -> int:
    """A 62-bit seed determined by a generator state: for a generator of another device type
    (a run resumed with another ``device``), which cannot take a saved state as it is."""
    return int.from_bytes(hashlib.sha256(state.cpu().numpy().tobytes()).digest()[:8], "little") >> 2


def resolve_checkpoint(resume: str) -> Path:
    """``resume`` is a run directory (its ``checkpoints/last.pt``) or a checkpoint file."""
    path = Path(resume).expanduser()
    if path.is_dir():
        path = path / "checkpoints" / "last.pt"
    if not path.is_file():
        raise FileNotFoundError(f"resume: no checkpoint at {path} (give a run directory with checkpoints/last.pt or a .pt file)")
    return path


def run_dir_of(checkpoint: Path) -> Path:
    """The run directory a checkpoint file belongs to (``.../run/checkpoints/last.pt`` -> ``.../run``)."""
    return checkpoint.parent.parent if checkpoint.parent.name == "checkpoints" else checkpoint.parent


def load_checkpoint(path: Path) -> dict:
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated or foreign file
        raise RuntimeError(f"resume: cannot read checkpoint {path}: {err}") from err
