"""Per-agent observations of a batch of worlds (docs/model.md §2.9).

Layout per agent ``m`` (``offset`` features): own position / (L, L, H_max) (3), own
battery fraction (1); for each other agent then each non-agent: relative position (3),
visible, active (5 each); for each UE: relative position (3), visible, served by anyone,
served by me (6 each); ``t / T`` (1). With ``distance`` features the three offsets become
one 3-D distance / L. Invisible entities have every feature zeroed. With ``obs_ue_order:
nearest`` (default) the UE entries are sorted per agent by horizontal distance, visible first.
"""
from __future__ import annotations

import torch
from torch import Tensor

from uavmarl.schema import EnvConfig


def other_uav_index(n_agents: int, n_uavs: int, device: torch.device) -> Tensor:
    """``[M, J-1]`` int64: for agent ``m`` the other UAVs in index order (agents then non-agents)."""
    j = torch.arange(n_uavs, device=device)
    idx = j.expand(n_agents, n_uavs)
    keep = idx != torch.arange(n_agents, device=device).unsqueeze(-1)
    return idx[keep].view(n_agents, n_uavs - 1)


def obs_dim(cfg: EnvConfig) -> int:
    """Length ``D`` of one agent's observation vector."""
    pos = 3 if cfg.obs_features == "offset" else 1
    return 3 + 1 + (cfg.n_agents + cfg.n_nonagents - 1) * (pos + 2) + cfg.n_ues * (pos + 3) + int(cfg.obs_time)


def observe(
    cfg: EnvConfig,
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
    E, M = energy.shape
    N, J1 = ue_pos.shape[-2], others.shape[-1]
    P = 3 if cfg.obs_features == "offset" else 1
    scale = uav_pos.new_tensor([cfg.map_size_m, cfg.map_size_m, cfg.max_altitude_m])
    out = uav_pos.new_empty(E, M, obs_dim(cfg))
    me = uav_pos[:, :M]  # [E, M, 3]
    torch.div(me, scale, out=out[..., :3])
    out[..., 3] = energy
    a, b = 4, 4 + J1 * (P + 2)
    c = b + N * (P + 3)
    me_t = me.transpose(1, 2).unsqueeze(-1)  # [E, 3, M, 1]
    flat = others.flatten()
    others_t = uav_pos.transpose(1, 2).index_select(2, flat).view(E, 3, M, J1)  # the other UAVs of each agent
    _entities(cfg, out[..., a:b].view(E, M, J1, P + 2), others_t, me_t, [active.index_select(1, flat).view(E, M, J1)], scale)
    served_any = (serving >= 0).unsqueeze(1)  # [E, 1, N]
    served_me = serving.unsqueeze(1) == torch.arange(M, device=serving.device).view(1, M, 1)  # [E, M, N]
    ue_block = out[..., b:c].view(E, M, N, P + 3)
    _entities(cfg, ue_block, ue_pos.transpose(1, 2).contiguous().unsqueeze(2), me_t, [served_any, served_me], scale)
    if cfg.obs_ue_order == "nearest":
        # each agent's UE entries sorted by horizontal distance, unseen ones (all-zero) last: the
        # k-th entry is the k-th nearest visible UE, whatever the UEs' indices (a stable sort)
        horizontal_sq = (ue_pos[:, None, :, :2] - me[:, :, None, :2]).square().sum(-1)  # [E, M, N]
        visible = ue_block[..., P] > 0
        order = torch.where(visible, horizontal_sq, torch.inf).argsort(dim=-1, stable=True)
        ue_block.copy_(ue_block.gather(2, order.unsqueeze(-1).expand_as(ue_block)))
    if cfg.obs_time:
        out[..., c] = (step.float() / cfg.episode_steps).unsqueeze(-1)
    return out


def _entities(cfg: EnvConfig, block: Tensor, pos: Tensor, me: Tensor, flags: list[Tensor], scale: Tensor) -> None:
    """Write the features of ``X`` entities seen by each agent into ``block [E, M, X, P + 1 + F]``:
    position (``P`` = 3 offsets / scale, or 1 distance / L), visible, then the ``F`` bool
    ``flags`` (broadcastable to ``[E, M, X]``). ``pos [E, 3, M or 1, X]`` entity positions and
    ``me [E, 3, M, 1]`` agent positions, metres. Invisible entities get all-zero features.

    The features are built feature-major (``[E, feature, M, X]``, so every op runs along the
    contiguous agent x entity axes) and interleaved into ``block`` by one transposing copy.
    """
    E, M, X, F = block.shape
    P = F - 1 - len(flags)
    feat = block.new_empty(E, F, M, X)
    rel = torch.sub(pos, me, out=feat[:, :3]) if P == 3 else pos - me  # [E, 3, M, X] metres
    horizontal_sq = torch.addcmul(rel[:, 0].square(), rel[:, 1], rel[:, 1])  # [E, M, X]
    if P == 1:
        torch.div(torch.addcmul(horizontal_sq, rel[:, 2], rel[:, 2]).sqrt_(), cfg.map_size_m, out=feat[:, 0])
    if cfg.observability == "full":
        feat[:, P] = 1.0
        for i, f in enumerate(flags):
            feat[:, P + 1 + i] = f
    else:
        visible = horizontal_sq <= cfg.obs_radius_m**2
        feat[:, P] = visible
        feat[:, :P] *= feat[:, P : P + 1]
        for i, f in enumerate(flags):
            feat[:, P + 1 + i] = f & visible
    if P == 3:
        feat[:, :3] /= scale.view(3, 1, 1)
    block.copy_(feat.permute(0, 2, 3, 1))
