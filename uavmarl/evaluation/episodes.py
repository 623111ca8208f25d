"""What is measured on greedy evaluation episodes (played by :func:`uavmarl.evaluation.records.play`,
or by a BenchMARL policy in :mod:`uavmarl.integrations.benchmarl`), the test worlds they are
played in, and the uniform random policy of a method without one. Torch only, so that BenchMARL's
venv writes the same tables.

Shapes: ``E`` episodes, ``T`` steps, ``M`` agents, ``K`` non-agents, ``N`` UEs. A rollout is a
TensorDict ``[E, T]``: the root holds the state *before* step ``t+1`` (index 0: the state
after reset) and ``("next", ...)`` the state after it. :func:`states` stacks both into the
``T + 1`` states ``t = 0..T`` of each episode.
"""
from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDictBase

from uavmarl.envs.metrics import episode_values
from uavmarl.envs.world import N_ACTIONS

RANDOM_SEED_OFFSET = 7919  # the random policy's own generator: seed + this
TEST_SEED = 20261218  # the test worlds: reported, never tuned on
TEST_EPISODES = 200
# the per-episode metrics of a row (uavmarl.envs.metrics.episode_values), beside return_agent{m}, qos_agent{m}
COLUMNS = ("return", "support_rate", "qos_total", "overlap", "energy_mean", "energy_final", "discharged",
           "served_by_agents", "served_by_nonagents")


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


def episode_columns(rollout: TensorDictBase, n_agents: int) -> dict[str, list[float]]:
    """One value per episode of ``rollout [E, T]``: :data:`COLUMNS`, then ``return_agent{m}`` and
    ``qos_agent{m}`` (:func:`uavmarl.envs.metrics.episode_values`)."""
    values = episode_values(rollout, n_agents)
    out = {k: values[k].cpu().tolist() for k in COLUMNS}
    for name in ("return_agent", "qos_agent"):
        out.update({f"{name}{m}": col.cpu().tolist() for m, col in enumerate(values[name].T)})
    return out


def step_columns(rollout: TensorDictBase, n_agents: int) -> dict[str, list[float]]:
    """One value per state ``t = 0..T`` (``t = 0``: after reset), the mean over the episodes of
    ``rollout``: ``t``, ``served_by_agents``, ``served_by_nonagents``, ``served_agent{m}`` (UEs) and
    ``energy`` (the agents' mean battery fraction)."""
    by_agents, by_nonagents, per_agent = served_counts(rollout, n_agents)
    out = {"t": list(range(by_agents.shape[1])), "served_by_agents": by_agents.mean(0).tolist(),
           "served_by_nonagents": by_nonagents.mean(0).tolist()}
    out.update({f"served_agent{m}": per_agent[..., m].mean(0).tolist() for m in range(n_agents)})
    out["energy"] = energy_curves(rollout).mean(0).tolist()
    return out
