"""One place that builds a run's worlds and method from its composed config: for training
(:func:`uavmarl.training.train`), for the method as initialised before training
(:func:`untrained_like`) and for the trained method of a checkpoint (:func:`load_trained`)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import torch
from omegaconf import DictConfig

from uavmarl.envs import UAVBSEnv
from uavmarl.methods import Method, build_method
from uavmarl.models.precision import resolve_precision
from uavmarl.training.checkpoint import read_checkpoint

EVAL_SEED_OFFSET = 10_000  # the evaluation worlds' seed: cfg.seed + this


@dataclass
class TrainingSetup:
    env: UAVBSEnv  # cfg.num_envs training worlds
    eval_env: UAVBSEnv  # cfg.trainer.eval_envs worlds of the greedy evaluations
    method: Method
    frames_per_batch: int  # env steps per iteration: one whole episode in each training world
    iterations: int | None  # ceil(trainer.episodes / num_envs); None: no episode budget (trainer.max_minutes alone)


def build_training(cfg: DictConfig, *, device: str | None = None,
                   build: Callable[..., Method] = build_method) -> TrainingSetup:
    """Seed torch's global RNG with ``cfg.seed``, then build the training worlds, the evaluation
    worlds and the method, in this order, so that the method's initial weights depend on the
    config alone. ``device`` overrides ``cfg.device``; ``build`` is the method builder
    (:func:`uavmarl.methods.build_method`), for a caller that wraps the method as built."""
    device = cfg.device if device is None else device
    t = cfg.trainer
    torch.manual_seed(int(cfg.seed))
    env = UAVBSEnv(cfg.env, num_envs=int(cfg.num_envs), device=device, seed=int(cfg.seed))
    eval_env = UAVBSEnv(cfg.env, num_envs=int(t.eval_envs), device=device, seed=int(cfg.seed) + EVAL_SEED_OFFSET)
    frames_per_batch = int(cfg.num_envs) * env.cfg.episode_steps
    episodes = t.get("episodes")  # None: a run with a time budget alone (trainer.max_minutes)
    iterations = None if episodes is None else math.ceil(int(episodes) / int(cfg.num_envs))
    method = build(cfg.method, env, total_frames=None if iterations is None else iterations * frames_per_batch,
                   episodes_per_batch=int(cfg.num_envs), updates_per_batch=int(t.updates_per_batch), compile=bool(t.compile),
                   precision=resolve_precision(t.get("precision", "fp32"), device))
    return TrainingSetup(env, eval_env, method, frames_per_batch, iterations)


def untrained_like(cfg: DictConfig, *, device: str = "cpu") -> Method:
    """The method of ``cfg`` freshly initialised exactly as ``train()`` initialised it (both build
    through :func:`build_training`): the network before any update. The caller's global RNG
    state is left as it was."""
    dev = torch.device(device)
    with torch.random.fork_rng(devices=[dev.index or 0] if dev.type == "cuda" else []):
        return build_training(cfg, device=device).method


def load_trained(path: Path | str, *, device: str = "cpu") -> tuple[DictConfig, Method, dict[str, Any]]:
    """The trained method of a run: ``(cfg, method, checkpoint)``.

    ``path`` is a run directory (its ``checkpoints/last.pt``) or a checkpoint file
    (:mod:`uavmarl.training.checkpoint`); the networks are built on ``device``. ``cfg`` is the
    checkpoint's composed config (``cfg.env`` rebuilds the world), ``method`` carries its weights
    (``method.eval_policy`` is the greedy policy, ``None`` for the random method) and
    ``checkpoint`` is the dict itself (``iteration``, ``episodes``, ...). Raises
    ``FileNotFoundError`` (no such path, no checkpoint in the run directory) or ``ValueError``
    (a truncated, corrupt or foreign file; weights that do not fit), each naming the file."""
    file, state, cfg = read_checkpoint(path)
    method = untrained_like(cfg, device=device)
    try:
        method.load_weights(state["method"])
    except Exception as err:  # missing / mismatched tensors
        raise ValueError(f"{file}: the weights do not fit the method its config describes "
                         f"({cfg.method.name}): {type(err).__name__}: {err}") from err
    return cfg, method, state
