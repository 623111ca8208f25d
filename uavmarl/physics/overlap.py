"""Areas of the UAVs' ground coverage disks on the map and the overlap ratio (SPEC.md section 6).

The map ``[0, L]^2`` is cut into ``rows`` horizontal strips; on the centre line of each
strip every disk is an exact interval in x, so unions and intersections are exact per row
and the only discretisation is the midpoint rule in y. Cost is ``O(E * rows * J log J)``
instead of ``O(E * rows^2 * J)`` for a full raster.
"""
from __future__ import annotations

import torch
from torch import Tensor


def coverage_areas(center_xy: Tensor, radius_m: Tensor, active: Tensor, *, map_size_m: float, rows: int) -> tuple[Tensor, Tensor, Tensor]:
    """Areas in m^2 of each disk, of their union and of their intersection, clipped to the map.

    ``center_xy [..., J, 2]`` metres, ``radius_m [..., J]``, ``active [..., J]`` bool;
    inactive disks are empty. Returns ``(each [..., J], union [...], intersection [...])``;
    the intersection of no active disk is 0.
    """
    dy = map_size_m / rows
    y = (torch.arange(rows, device=center_xy.device, dtype=center_xy.dtype) + 0.5) * dy  # [R]
    cx, cy = center_xy[..., 0].unsqueeze(-2), center_xy[..., 1].unsqueeze(-2)  # [..., 1, J]
    r = torch.where(active, radius_m, 0.0).unsqueeze(-2)
    half = (r.square() - (y.unsqueeze(-1) - cy).square()).clamp_min(0.0).sqrt()  # [..., R, J]
    lo = (cx - half).clamp(0.0, map_size_m)
    hi = (cx + half).clamp(0.0, map_size_m)
    length = hi - lo  # 0 for a row the disk does not reach
    hit = length > 0
    each = length.sum(-2) * dy
    # union per row: sweep intervals by start; each adds what lies past the running max end
    lo_s, order = torch.where(hit, lo, map_size_m).sort(dim=-1)
    hi_s = torch.where(hit, hi, 0.0).gather(-1, order)
    reach = torch.cummax(hi_s, dim=-1).values
    prev = torch.cat([torch.zeros_like(reach[..., :1]), reach[..., :-1]], dim=-1)
    union = (hi_s - torch.maximum(lo_s, prev)).clamp_min(0.0).sum(-1).sum(-1) * dy
    # intersection per row: all active disks must hit the row
    any_active = active.any(-1, keepdim=True).unsqueeze(-2)
    all_hit = (hit | ~active.unsqueeze(-2)).all(-1, keepdim=True) & any_active
    lo_max = torch.where(active.unsqueeze(-2), lo, -torch.inf).amax(-1, keepdim=True)
    hi_min = torch.where(active.unsqueeze(-2), hi, torch.inf).amin(-1, keepdim=True)
    inter = torch.where(all_hit, (hi_min - lo_max).clamp_min(0.0), 0.0).squeeze(-1).sum(-1) * dy
    return each, union, inter


def overlap_ratio(each: Tensor, union: Tensor, intersection: Tensor, *, mode: str = "union_ratio") -> Tensor:
    """Overlap ``omega`` from :func:`coverage_areas`; batch shape ``[...]`` in, ``[...]`` out.

    ``union_ratio`` (default): ``1 - |union| / sum_j |S_j|``, 0 with no overlap or no disk.
    ``paper_printed`` (SPEC [D-9]): ``1 - |intersection| / |union|``, 0 with no disk.
    """
    total = each.sum(-1)
    if mode == "union_ratio":
        return torch.where(total > 0, 1.0 - union / total.clamp_min(1e-9), 0.0).clamp_min(0.0)
    if mode == "paper_printed":
        return torch.where(union > 0, 1.0 - intersection / union.clamp_min(1e-9), 0.0)
    raise ValueError(f"overlap must be 'union_ratio' or 'paper_printed', got {mode!r}")
