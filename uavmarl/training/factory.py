"""One place that builds a run's worlds and method from its composed config, for training
(:func:`uavmarl.training.train`) and for rebuilding the method as initialised before training
(:func:`uavmarl.evaluation.loading.untrained_like`)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import torch
from omegaconf import DictConfig

from uavmarl.envs import UAVBSEnv
from uavmarl.methods import Method, build_method

EVAL_SEED_OFFSET = 10_000  # the evaluation worlds' seed: cfg.seed + this


@dataclass
class TrainingSetup:
    env: UAVBSEnv  # cfg.num_envs training worlds
    eval_env: UAVBSEnv  # cfg.trainer.eval_envs worlds of the greedy evaluations
    method: Method
    frames_per_batch: int  # env steps per iteration: one whole episode in each training world
    iterations: int  # ceil(trainer.episodes / num_envs)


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
    iterations = math.ceil(int(t.episodes) / int(cfg.num_envs))
    method = build(cfg.method, env, total_frames=iterations * frames_per_batch, episodes_per_batch=int(cfg.num_envs),
                   updates_per_batch=int(t.updates_per_batch), compile=bool(t.compile))
    return TrainingSetup(env, eval_env, method, frames_per_batch, iterations)
