"""Per-agent observations of a batch of worlds (SPEC.md section 7).

Layout per agent ``m`` (``offset`` features): own position / (L, L, H_max) (3), own
battery fraction (1); for each other agent then each non-agent: relative position (3),
visible, active (5 each); for each UE: relative position (3), visible, served by anyone,
served by me (6 each); ``t / T`` (1). With ``distance`` features the three offsets become
one 3-D distance / L. Invisible entities have every feature zeroed.
"""
from __future__ import annotations

from types import SimpleNamespace

import torch
from torch import Tensor


def other_uav_index(n_agents: int, n_uavs: int, device: torch.device) -> Tensor:
    """``[M, J-1]`` int64: for agent ``m`` the other UAVs in index order (agents then non-agents)."""
    j = torch.arange(n_uavs, device=device)
    idx = j.expand(n_agents, n_uavs)
    keep = idx != torch.arange(n_agents, device=device).unsqueeze(-1)
    return idx[keep].view(n_agents, n_uavs - 1)


def obs_dim(cfg: SimpleNamespace) -> int:
    """Length ``D`` of one agent's observation vector."""
    pos = 3 if cfg.obs_features == "offset" else 1
    return 3 + 1 + (cfg.n_agents + cfg.n_nonagents - 1) * (pos + 2) + cfg.n_ues * (pos + 3) + int(cfg.obs_time)


def observe(
    cfg: SimpleNamespace,
    uav_pos: Tensor,
    ue_pos: Tensor,
    energy: Tensor,
    active: Tensor,
    serving: Tensor,
    step: Tensor,
    others: Tensor,
) -> Tensor:
    """Observations ``[E, M, D]`` float32.

    ``uav_pos [E,J,3]``, ``ue_pos [E,N,3]``, ``energy [E,M]``, ``active [E,J]`` bool,
    ``serving [E,N]`` int64 (-1 unserved), ``step [E]`` int64, ``others`` from
    :func:`other_uav_index`.
    """
    M = energy.shape[-1]
    scale = uav_pos.new_tensor([cfg.map_size_m, cfg.map_size_m, cfg.max_altitude_m])
    me = uav_pos[:, :M]  # [E, M, 3]
    full = cfg.observability == "full"

    def features(rel: Tensor, flags: list[Tensor]) -> Tensor:
        visible = torch.ones_like(rel[..., 0], dtype=torch.bool) if full else rel[..., :2].norm(dim=-1) <= cfg.obs_radius_m
        pos = rel / scale if cfg.obs_features == "offset" else rel.norm(dim=-1, keepdim=True) / cfg.map_size_m
        out = torch.cat([pos, visible.unsqueeze(-1).float(), *[f.unsqueeze(-1).float() for f in flags]], dim=-1)
        return (out * visible.unsqueeze(-1)).flatten(-2)

    uav_rel = uav_pos[:, others] - me.unsqueeze(-2)  # [E, M, J-1, 3]
    uavs = features(uav_rel, [active[:, others]])
    ue_rel = ue_pos.unsqueeze(1) - me.unsqueeze(-2)  # [E, M, N, 3]
    served_any = (serving >= 0).unsqueeze(1).expand(-1, M, -1)
    served_me = serving.unsqueeze(1) == torch.arange(M, device=serving.device).view(1, M, 1)
    ues = features(ue_rel, [served_any, served_me])
    parts = [me / scale, energy.unsqueeze(-1), uavs, ues]
    if cfg.obs_time:
        parts.append((step.float() / cfg.episode_steps).view(-1, 1, 1).expand(-1, M, 1))
    return torch.cat(parts, dim=-1)
