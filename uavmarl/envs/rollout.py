"""The greedy episode rollout: one whole episode in every world of an env, the policy acting
deterministically, without gradients. Training's evaluation, the evaluation's records and
runs, and ``scripts/diagnose.py`` all play their episodes through it; the test worlds the
reported tables are played in (by ``scripts/results.py collect`` and BenchMARL's runs); and the
uniform random policy of a method without one."""
from __future__ import annotations

from typing import Any, Callable

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from uavmarl.envs.world import N_ACTIONS

RANDOM_SEED_OFFSET = 7919  # the random policy's own generator: seed + this
TEST_SEED = 20261218  # the test worlds: reported, never tuned on
TEST_EPISODES = 200


def greedy_episodes(env: EnvBase, policy: Callable[[TensorDictBase], TensorDictBase]) -> TensorDictBase:
    """One episode of ``env.cfg.episode_steps`` steps in each of ``env``'s ``E`` worlds, from a
    reset, with ``policy`` under ``ExplorationType.DETERMINISTIC`` (argmax for TorchRL's
    actors) and ``torch.no_grad``: the rollout ``[E, T]`` on the env's device."""
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return env.rollout(env.cfg.episode_steps, policy, break_when_any_done=False)


class UniformRandomPolicy:
    """Uniform random actions ``[E, M]`` in ``0..6`` from its own seeded generator."""

    def __init__(self, n_agents: int, *, seed: int, device: Any = "cpu"):
        self.n_agents = n_agents
        self.gen = torch.Generator(device=device)
        self.gen.manual_seed(int(seed))
        self.device = device

    def __call__(self, td: TensorDictBase) -> TensorDictBase:
        shape = (*td.batch_size, self.n_agents)
        td.set(("agents", "action"), torch.randint(0, N_ACTIONS, shape, generator=self.gen, device=self.device))
        return td
