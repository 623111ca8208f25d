"""Episode metrics from a batch of whole episodes ``[E, T]`` (a collector batch or a rollout)."""
from __future__ import annotations

import torch
from tensordict import TensorDictBase


def episode_metrics(batch: TensorDictBase, n_agents: int) -> dict[str, float]:
    """Means over the ``E`` episodes of ``batch`` (batch dims ``[E, T]``, each row one whole episode).

    ``return`` is the episode's summed reward over agents and steps; ``return_agent{m}`` per
    agent; ``support_rate``, ``qos_total`` (summed over UEs), ``overlap``,
    ``served_by_agents`` / ``served_by_nonagents`` (UEs) are means over the episode's steps;
    ``energy_mean`` / ``energy_final`` the agents' battery fraction over / at the end of the
    episode; ``discharged`` agents and ``nonagent_failures`` counted at the episode's end.
    """
    nxt = batch.get("next")
    done = nxt.get("done")
    if not bool(done[:, -1].all()) or int(done.sum()) != done.shape[0]:
        raise ValueError("episode_metrics needs one whole episode per row: batch rows must end with done and hold no other done")
    info = nxt.get("info")
    reward = nxt.get(("agents", "reward")).squeeze(-1)  # [E, T, M]
    serving = info.get("serving_uav")  # [E, T, N]
    energy = info.get("energy")  # [E, T, M]
    active = info.get("uav_active")
    per_agent = reward.sum(1).mean(0)
    out = {
        "return": float(reward.sum((1, 2)).mean()),
        "support_rate": float(info.get("support_rate").mean()),
        "qos_total": float(info.get("qos").sum(-1).mean()),
        "overlap": float(info.get("overlap").mean()),
        "served_by_agents": float(((serving >= 0) & (serving < n_agents)).sum(-1).float().mean()),
        "served_by_nonagents": float((serving >= n_agents).sum(-1).float().mean()),
        "energy_mean": float(energy.mean()),
        "energy_final": float(energy[:, -1].mean()),
        "discharged": float((energy[:, -1] <= 0).sum(-1).float().mean()),
        "nonagent_failures": float((~active[:, -1, n_agents:]).sum(-1).float().mean()),
    }
    out.update({f"return_agent{m}": float(v) for m, v in enumerate(per_agent)})
    return out
