"""What is measured on greedy evaluation episodes (played by :func:`uavmarl.evaluation.records.play`),
and the uniform random policy of a method without one.

Shapes: ``E`` episodes, ``T`` steps, ``M`` agents, ``K`` non-agents, ``N`` UEs. A rollout is a
TensorDict ``[E, T]``: the root holds the state *before* step ``t+1`` (index 0: the state
after reset) and ``("next", ...)`` the state after it. :func:`states` stacks both into the
``T + 1`` states ``t = 0..T`` of each episode.
"""
from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDictBase

from uavmarl.envs.world import N_ACTIONS

RANDOM_SEED_OFFSET = 7919  # the random policy's own generator: seed + this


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


def states(rollout: TensorDictBase) -> TensorDictBase:
    """The ``info`` of the ``T + 1`` states ``t = 0..T`` of each episode, ``[E, T + 1]``:
    ``t = 0`` is the rollout's root ``info`` at index 0 (after reset, before any move),
    ``t = k >= 1`` is ``("next", "info")`` at index ``k - 1``."""
    first = rollout.get("info")[:, :1]
    return torch.cat([first, rollout.get(("next", "info"))], dim=1)


def served_counts(rollout: TensorDictBase, n_agents: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """UEs served at each state ``t = 0..T``: ``(by agents [E, T+1], by non-agents [E, T+1],
    by each agent [E, T+1, M])`` as float counts, from ``serving_uav`` (agents are ``< M``)."""
    serving = states(rollout).get("serving_uav")  # [E, T+1, N]
    per_agent = (serving.unsqueeze(-1) == torch.arange(n_agents)).sum(-2).float()
    return per_agent.sum(-1), (serving >= n_agents).sum(-1).float(), per_agent


def energy_curves(rollout: TensorDictBase) -> torch.Tensor:
    """Agents' mean residual battery fraction at each state ``t = 0..T``, ``[E, T + 1]``."""
    return states(rollout).get("energy").mean(-1)


def episode_record(rollout: TensorDictBase, index: int = 0) -> dict[str, Any]:
    """One episode's states ``t = 0..T`` as numpy arrays for plotting: ``ue_pos [T+1, N, 3]``,
    ``uav_pos [T+1, M+K, 3]``, ``uav_active [T+1, M+K]``, ``energy [T+1, M]``,
    ``serving_uav [T+1, N]``, ``support_rate [T+1]``."""
    s = states(rollout)[index]
    out = {k: s.get(k).numpy() for k in ("ue_pos", "uav_pos", "uav_active", "energy", "serving_uav")}
    out["support_rate"] = s.get("support_rate").squeeze(-1).numpy()
    return out


__all__ = ["UniformRandomPolicy", "energy_curves", "episode_record", "served_counts", "states"]
