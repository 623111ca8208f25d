"""Episode metrics from a batch of whole episodes ``[E, T]`` (a collector batch or a rollout):
the one definition that training's log, the evaluation's tables, BenchMARL's task and the
scripts read. It depends on torch and tensordict only, so that BenchMARL's venv writes the same
tables.

Shapes: ``E`` episodes, ``T`` steps, ``M`` agents, ``K`` non-agents, ``N`` UEs. A rollout is a TensorDict
``[E, T]``: the root holds the state *before* step ``t+1`` (index 0: the state after reset) and
``("next", ...)`` the state after it; :func:`states` stacks both into the ``T + 1`` states
``t = 0..T`` of each episode."""
from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDictBase

# the per-episode metrics of a row of the tables (episode_values), beside return_agent{m}, qos_agent{m}
COLUMNS = ("return", "support_rate", "qos_total", "overlap", "energy_mean", "energy_final", "discharged",
           "served_by_agents", "served_by_nonagents")


def served_by(serving, n_agents: int):
    """UE masks ``(served by an agent, served by a non-agent)`` from ``serving_uav`` (``-1``: not
    served; agents are ``0..M-1``, non-agents ``M..``), for torch tensors and numpy arrays alike."""
    return (serving >= 0) & (serving < n_agents), serving >= n_agents


def episode_values(rollout: TensorDictBase, n_agents: int) -> dict[str, torch.Tensor]:
    """Per-episode values ``[E]`` (per agent ``[E, M]``) of a rollout ``[E, T]`` of whole episodes.

    ``return``: reward summed over agents and steps (``return_agent [E, M]`` per agent);
    ``support_rate``, ``overlap``, ``served_by_agents`` / ``served_by_nonagents`` (UEs):
    means over the steps ``t = 1..T``; ``qos_total``: QoS summed over UEs, mean over steps;
    ``energy_mean``: the agents' battery fraction over agents and steps, ``energy_final`` at
    ``t = T``; ``discharged`` agents and ``nonagent_failures`` counted at ``t = T``;
    ``qos_agent [E, M]``: QoS of the UEs served by agent ``m``, summed over UEs and steps.
    """
    info = rollout.get(("next", "info"))
    reward = rollout.get(("next", "agents", "reward")).squeeze(-1)  # [E, T, M]
    serving = info.get("serving_uav")  # [E, T, N]
    energy = info.get("energy")  # [E, T, M]
    qos = info.get("qos")
    by_agent = serving.unsqueeze(-1) == torch.arange(n_agents, device=serving.device)  # [E, T, N, M]
    agents, nonagents = served_by(serving, n_agents)
    return {
        "return": reward.sum((1, 2)),
        "support_rate": info.get("support_rate").squeeze(-1).mean(1),
        "qos_total": qos.sum(-1).mean(1),
        "overlap": info.get("overlap").squeeze(-1).mean(1),
        "served_by_agents": agents.sum(-1).float().mean(1),
        "served_by_nonagents": nonagents.sum(-1).float().mean(1),
        "energy_mean": energy.mean((1, 2)),
        "energy_final": energy[:, -1].mean(-1),
        "discharged": (energy[:, -1] <= 0).sum(-1).float(),
        "nonagent_failures": (~info.get("uav_active")[:, -1, n_agents:]).sum(-1).float(),
        "return_agent": reward.sum(1),
        "qos_agent": (by_agent * qos.unsqueeze(-1)).sum((1, 2)),
    }


def episode_metrics(batch: TensorDictBase, n_agents: int) -> dict[str, float]:
    """Means over the ``E`` episodes of ``batch`` (batch dims ``[E, T]``, each row one whole
    episode) of :func:`episode_values`, with ``return_agent{m}`` per agent."""
    done = batch.get(("next", "done"))
    if not bool(done[:, -1].all()) or int(done.sum()) != done.shape[0]:
        raise ValueError("episode_metrics needs one whole episode per row: batch rows must end with done and hold no other done")
    return episode_means(episode_values(batch, n_agents))


def episode_means(values: dict[str, torch.Tensor]) -> dict[str, float]:
    """Means over episodes of :func:`episode_values`' output: the ``[E]`` values, and the
    ``[E, M]`` returns as ``return_agent{m}`` (``qos_agent`` left out)."""
    out = {k: float(v.float().mean()) for k, v in values.items() if v.dim() == 1}
    out.update({f"return_agent{m}": float(v) for m, v in enumerate(values["return_agent"].float().mean(0))})
    return out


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
    ``qos_agent{m}`` (:func:`episode_values`)."""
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
