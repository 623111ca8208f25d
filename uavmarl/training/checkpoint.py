"""Checkpoints of a training run, exact enough to continue it as if it had never stopped.

A checkpoint is two things in ``<run dir>/checkpoints/``:

- ``last.pt``: the iteration, the method's state (networks, optimiser, exploration, target
  schedule), every random generator in use and the config; it loads with
  ``torch.load(path, weights_only=True)``;
- ``buffer-<iteration>.pt``: the replay buffer's ``state_dict`` (storage, sampler, writer
  cursor) with its storage packed by :mod:`uavmarl.training.buffer_codec` (each observation
  once, compressed: a quick run's full 100,000-transition buffer is 55–70 MB instead of the
  610 MB of TorchRL's ``dumps``), named by ``last.pt``'s ``"buffer"`` entry; it also loads with ``weights_only=True``.

Both are written atomically and in this order: the buffer file through a temporary file and a
rename, then ``last.pt`` the same way, then the buffer files ``last.pt`` no longer names are
removed. A run killed at any moment therefore leaves a ``last.pt`` whose buffer file is complete
and of the same iteration; leftovers of an interrupted write are removed by the next checkpoint.
A ``buffer-<iteration>/`` directory (TorchRL's ``dumps``, written by earlier versions) still loads.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict
from torch.profiler import record_function
from torchrl.data import TensorDictReplayBuffer

from uavmarl.run_dir import RunDir
from uavmarl.schema.base import has_field
from uavmarl.schema.method import METHODS, ensure_registered
from uavmarl.schema.run import TrainerConfig
from uavmarl.training.buffer_codec import pack, unpack

BUFFER_PREFIX = "buffer-"  # checkpoints/buffer-<iteration>.pt beside last.pt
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
    return f"{BUFFER_PREFIX}{iteration:06d}.pt"


def dump_buffer(buffer: TensorDictReplayBuffer, directory: Path, iteration: int) -> str:
    """The buffer's state, its storage packed, into ``directory/buffer-<iteration>.pt``
    atomically; returns the file's name, for the checkpoint."""
    name = buffer_name(iteration)
    with record_function("checkpoint_buffer"):
        state = buffer.state_dict()
        storage = state["_storage"]
        storage["_storage"] = pack(TensorDict().load_state_dict(storage["_storage"], strict=False), storage["_len"])
        save_checkpoint(state, directory / name)
    return name


def prune_buffers(directory: Path, keep: str | None) -> None:
    """Remove the buffer files (and directories of earlier versions) of ``directory`` other than
    ``keep`` (the one ``last.pt`` names), and temporaries of interrupted writes."""
    if not directory.is_dir():
        return
    for entry in directory.iterdir():
        if entry.name.startswith(BUFFER_PREFIX) and entry.name != keep or entry.name.endswith(TMP_SUFFIX):
            shutil.rmtree(entry, ignore_errors=True) if entry.is_dir() else entry.unlink(missing_ok=True)


def load_buffer(buffer: TensorDictReplayBuffer, directory: Path, name: str) -> None:
    """Fill ``buffer`` from ``directory/name``, the buffer file a checkpoint names."""
    path = directory / name
    if path.is_dir() and (path / "buffer_metadata.json").is_file():  # TorchRL's dumps
        buffer.loads(path)
        return
    if not path.is_file():
        raise FileNotFoundError(f"resume: the checkpoint's replay buffer {path} is missing or incomplete")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        storage = state["_storage"]
        storage["_storage"] = unpack(storage["_storage"], device=buffer.storage.device).state_dict()
    except Exception as err:  # a truncated or foreign file
        raise RuntimeError(f"resume: cannot read the replay buffer {path}: {err}") from err
    buffer.load_state_dict(state)


def seed_from_state(state: torch.Tensor) -> int:
    """A 62-bit seed determined by a generator state: for a generator of another device type
    (a run resumed with another ``device``), which cannot take a saved state as it is."""
    return int.from_bytes(hashlib.sha256(state.cpu().numpy().tobytes()).digest()[:8], "little") >> 2


def checkpoint_file(path: Path | str) -> Path:
    """The checkpoint file of ``path``: a run directory (its ``checkpoints/last.pt``) or a file.
    Raises ``FileNotFoundError`` naming what is missing."""
    path = Path(path).expanduser()
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such run directory or checkpoint file")
    if path.is_dir():
        file = RunDir(path).last_checkpoint
        if not file.is_file():
            raise FileNotFoundError(f"{file}: missing (the run directory {path} has no checkpoint; "
                                    "was it trained with trainer.checkpoint_every reached?)")
        return file
    return path


def resolve_checkpoint(resume: str) -> Path:
    """:func:`checkpoint_file` of ``resume=``, its error prefixed ``resume:``."""
    try:
        return checkpoint_file(resume)
    except FileNotFoundError as err:
        raise FileNotFoundError(f"resume: {err}") from None


# fields added since older checkpoints were written, with the value those runs had in effect; a
# field is added where the run's schema has it (method.dueling to Comp1's node, not Proposed's); and
# fields removed since (read by nothing then either)
ADDED_FIELDS = {"method.actor.share_params": False, "method.critic.advantage": "own", "method.double_dqn": False,
                "method.dueling": False, "method.n_step": 1, "method.crossq": False, "method.critic.batch_renorm": False,
                "method.reset_every": 0, "trainer.priority_alpha": 0.0, "trainer.priority_beta": 0.4,
                "trainer.precision": "fp32", "trainer.max_minutes": None}
REMOVED_FIELDS = ("env.interferer_boresight",)


def upgrade_config(cfg: DictConfig) -> DictConfig:
    """An older checkpoint's config in today's schema: each of :data:`ADDED_FIELDS` that its schema
    has and its node has not got set to the old value, each of :data:`REMOVED_FIELDS` dropped; in place."""
    ensure_registered(cfg.method)  # the method's schema is its algorithm's, which a module may register
    schemas = {"method": METHODS.get(OmegaConf.select(cfg, "method.algorithm")), "trainer": TrainerConfig}
    for key, value in ADDED_FIELDS.items():
        root, _, rest = key.partition(".")
        parent, _, leaf = key.rpartition(".")
        node = OmegaConf.select(cfg, parent)
        if isinstance(node, DictConfig) and leaf not in node and has_field(schemas.get(root), rest):
            node[leaf] = value
    for key in REMOVED_FIELDS:
        parent, _, leaf = key.rpartition(".")
        node = OmegaConf.select(cfg, parent)
        if isinstance(node, DictConfig) and leaf in node:
            del node[leaf]
    return cfg


REQUIRED = ("method", "config")  # the entries of last.pt that every reader needs


def read_checkpoint(path: Path | str) -> tuple[Path, dict, DictConfig]:
    """``(file, checkpoint dict, its config in today's schema)`` of :func:`checkpoint_file` of
    ``path``; ``ValueError`` naming the file when it is truncated, corrupt, not a torch file, or
    not a uavmarl training checkpoint."""
    file = checkpoint_file(path)
    try:
        state = torch.load(file, map_location="cpu", weights_only=True)
    except Exception as err:  # truncated zip, foreign pickle, text file, ...
        raise ValueError(f"{file}: unreadable checkpoint, truncated or corrupt ({file.stat().st_size} bytes): "
                         f"{type(err).__name__}{': ' + str(err) if str(err) else ''}") from err
    if not isinstance(state, dict) or any(k not in state for k in REQUIRED):
        raise ValueError(f"{file}: not a uavmarl training checkpoint (expected a dict with keys {list(REQUIRED)})")
    try:
        cfg = upgrade_config(OmegaConf.create(state["config"]))
        cfg.env.name, cfg.method.name, cfg.method.algorithm, int(cfg.seed)  # noqa: B018 - the fields we need
    except Exception as err:
        raise ValueError(f"{file}: the checkpoint's config is unreadable ({type(err).__name__}: {err})") from err
    if not isinstance(cfg, DictConfig):
        raise ValueError(f"{file}: the checkpoint's config is not a mapping")
    return file, state, cfg
