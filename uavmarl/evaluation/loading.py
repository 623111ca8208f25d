"""Rebuilding a trained method from its checkpoint, and the same network before training.

A checkpoint (``<run dir>/checkpoints/last.pt``, written by :func:`uavmarl.training.train`)
is a dict with ``iteration``, ``episodes``, ``method`` (the method's ``state_dict()``),
the RNG states and ``config`` (the composed config as a YAML string). It loads with
``torch.load(path, weights_only=True)``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from uavmarl.methods import Method
from uavmarl.training.checkpoint import checkpoint_file, upgrade_config
from uavmarl.training.factory import build_training

_REQUIRED = ("method", "config")
def read_checkpoint(path: Path | str) -> tuple[Path, dict[str, Any], DictConfig]:
    """``(file, checkpoint dict, config)``; ``ValueError`` naming the file when it is truncated,
    corrupt, not a torch file, or not a uavmarl training checkpoint."""
    file = checkpoint_file(path)
    try:
        state = torch.load(file, map_location="cpu", weights_only=True)
    except Exception as err:  # truncated zip, foreign pickle, text file, ...
        size = file.stat().st_size
        raise ValueError(f"{file}: unreadable checkpoint, truncated or corrupt ({size} bytes): "
                         f"{type(err).__name__}{': ' + str(err) if str(err) else ''}") from err
    if not isinstance(state, dict) or any(k not in state for k in _REQUIRED):
        raise ValueError(f"{file}: not a uavmarl training checkpoint (expected a dict with keys {list(_REQUIRED)})")
    try:
        cfg = upgrade_config(OmegaConf.create(state["config"]))
        cfg.env.name, cfg.method.name, cfg.method.algorithm, int(cfg.seed)  # noqa: B018 - the fields we need
    except Exception as err:
        raise ValueError(f"{file}: the checkpoint's config is unreadable ({type(err).__name__}: {err})") from err
    if not isinstance(cfg, DictConfig):
        raise ValueError(f"{file}: the checkpoint's config is not a mapping")
    return file, state, cfg


def untrained_like(cfg: DictConfig, *, device: str = "cpu") -> Method:
    """The method of ``cfg`` freshly initialised exactly as ``train()`` initialised it (both build
    through :func:`uavmarl.training.factory.build_training`): the network before any update.
    The caller's global RNG state is left as it was."""
    dev = torch.device(device)
    with torch.random.fork_rng(devices=[dev.index or 0] if dev.type == "cuda" else []):
        return build_training(cfg, device=device).method


def load_trained_checkpoint(path: Path | str, *, device: str = "cpu") -> tuple[DictConfig, Method, dict[str, Any]]:
    """:func:`load_trained` that also returns the checkpoint dict (``iteration``, ``episodes``, ...)."""
    file, state, cfg = read_checkpoint(path)
    method = untrained_like(cfg, device=device)
    try:
        method.load_weights(state["method"])
    except Exception as err:  # missing / mismatched tensors
        raise ValueError(f"{file}: the weights do not fit the method its config describes "
                         f"({cfg.method.name}): {type(err).__name__}: {err}") from err
    return cfg, method, state


def load_trained(path: Path | str, *, device: str = "cpu") -> tuple[DictConfig, Method]:
    """The config and the trained method of a run.

    Args:
        path: a run directory (its ``checkpoints/last.pt`` is used) or a checkpoint ``.pt`` file.
        device: where the networks are built.

    Returns ``(cfg, method)``: the checkpoint's composed config (``cfg.env`` rebuilds the
    world) and the method with the checkpoint's weights; ``method.eval_policy`` is the greedy
    policy (``None`` for the random method).

    Raises ``FileNotFoundError`` (no such path, no checkpoint in the run directory) or
    ``ValueError`` (truncated, corrupt or foreign file; weights that do not fit), each
    naming the file.
    """
    cfg, method, _ = load_trained_checkpoint(path, device=device)
    return cfg, method
