"""Coverage disks and UE-UAV association (docs/model.md §2.4).

Shapes: ``N`` UEs, ``J`` UAVs (agents first, then non-agents), any leading batch dims.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor


def tan_half_beam(beamwidth_deg: float) -> float:
    """``tan(theta_W / 2)``: a UAV ``h`` metres above the UEs covers the ground disk of radius
    ``h tan(theta_W / 2)`` (docs/model.md [D-5]); the one home of that factor."""
    return math.tan(math.radians(beamwidth_deg) / 2.0)


def circle_xy_m(n: int, *, radius_m: float, first_angle_deg: float, map_size_m: float) -> Tensor:
    """``[n, 2]`` float64 positions in metres: ``n`` points evenly spaced on the circle of
    ``radius_m`` around the map centre, the first at ``first_angle_deg`` (the non-agents' posts).
    float64 trigonometry, so that e.g. 90 deg lands exactly on (3000, 6000): a float32
    cos(90 deg) is off by 2e-4 m, enough to split exact ties with an agent there."""
    angles = torch.deg2rad(first_angle_deg + 360.0 / max(n, 1) * torch.arange(n, dtype=torch.float64))
    centre = map_size_m / 2.0
    return torch.stack([centre + radius_m * torch.cos(angles), centre + radius_m * torch.sin(angles)], dim=-1)


def coverage_radius_m(uav_alt_m: Tensor, ue_alt_m: Tensor, *, beamwidth_deg: float) -> Tensor:
    """Ground-projected coverage radius ``max(0, H_uav - H_ue) tan(theta_W / 2)`` in metres.

    ``uav_alt_m [..., J]``, ``ue_alt_m [..., N]`` -> ``[..., N, J]`` (docs/model.md [D-5]), laid out
    UAV-major in memory (a transposed ``[..., J, N]``), like the world's other pair tensors.
    """
    height = (uav_alt_m.unsqueeze(-1) - ue_alt_m.unsqueeze(-2)).clamp_min_(0.0)
    return height.mul_(tan_half_beam(beamwidth_deg)).mT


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


def associate_mw(horizontal_m: Tensor, radius_m: Tensor, rx_mw: Tensor, active: Tensor) -> tuple[Tensor, Tensor]:
    """:func:`associate` for a received power in linear units, also returning that power.

    ``horizontal_m``, ``radius_m``: ``[..., N, J]`` metres; ``rx_mw [..., N, J]`` received
    power, ``> 0`` (or anything proportional to it, e.g. the path gain when every UAV has the
    same EIRP); ``active [..., J]`` bool. Returns ``(serving [..., N] int64, -1 for an
    uncovered UE; rx_serving_mw [..., N], 0 for an uncovered UE)``. Ties go to the lowest
    index. With positive powers an uncovered pair can simply score 0, so this needs two
    multiplies and one max instead of a select and an argmax.
    """
    score = torch.le(horizontal_m, radius_m, out=torch.empty_like(rx_mw))  # 1.0 where covered
    score.mul_(active.unsqueeze(-2).to(score.dtype)).mul_(rx_mw)
    best_mw, best = score.max(dim=-1)  # first maximum on ties
    return torch.where(best_mw > 0, best, -1), best_mw
