"""The greedy episode rollout: one whole episode in every world of an env, the policy acting
deterministically, without gradients. Training's evaluation, the evaluation's records and
runs, and ``scripts/diagnose.py`` all play their episodes through it."""
from __future__ import annotations

from typing import Callable

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type


def greedy_episodes(env: EnvBase, policy: Callable[[TensorDictBase], TensorDictBase]) -> TensorDictBase:
    """One episode of ``env.cfg.episode_steps`` steps in each of ``env``'s ``E`` worlds, from a
    reset, with ``policy`` under ``ExplorationType.DETERMINISTIC`` (argmax for TorchRL's
    actors) and ``torch.no_grad``: the rollout ``[E, T]`` on the env's device."""
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return env.rollout(env.cfg.episode_steps, policy, break_when_any_done=False)
