"""Coverage disks and UE-UAV association (SPEC.md section 4).

Shapes: ``N`` UEs, ``J`` UAVs (agents first, then non-agents), any leading batch dims.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor


def coverage_radius_m(uav_alt_m: Tensor, ue_alt_m: Tensor, *, beamwidth_deg: float) -> Tensor:
    """Ground-projected coverage radius ``max(0, H_uav - H_ue) tan(theta_W / 2)`` in metres.

    ``uav_alt_m [..., J]``, ``ue_alt_m [..., N]`` -> ``[..., N, J]`` (SPEC [D-5]).
    """
    height = (uav_alt_m.unsqueeze(-2) - ue_alt_m.unsqueeze(-1)).clamp_min(0.0)
    return height * math.tan(math.radians(beamwidth_deg) / 2.0)


def associate(horizontal_m: Tensor, radius_m: Tensor, rx_dbm: Tensor, active: Tensor) -> Tensor:
    """Serving UAV of each UE: the covering active UAV with the strongest received power.

    ``horizontal_m``, ``radius_m``, ``rx_dbm``: ``[..., N, J]``; ``active [..., J]`` bool.
    A UE is covered by ``j`` when ``j`` is active and ``horizontal_m <= radius_m``. Ties go
    to the lowest index. Returns ``[..., N]`` int64, ``-1`` for an uncovered UE.
    """
    covered = (horizontal_m <= radius_m) & active.unsqueeze(-2)
    score = torch.where(covered, rx_dbm, -math.inf)
    best = score.argmax(dim=-1)  # first maximum on ties
    return torch.where(covered.any(dim=-1), best, -1)
