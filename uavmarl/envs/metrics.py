"""Episode metrics from a batch of whole episodes ``[E, T]`` (a collector batch or a rollout):
the one definition that training's log, the evaluation's records, BenchMARL's task and the
scripts read. It depends on torch and tensordict only."""
from __future__ import annotations

import torch
from tensordict import TensorDictBase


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
