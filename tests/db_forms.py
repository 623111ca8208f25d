"""The link budget's dB forms (docs/model.md §2.5), the reference the world's linear forms
(``uavmarl.physics.channel``) are tested against; the world itself computes in mW only.

Shapes: ``N`` UEs, ``J`` UAVs, any leading batch dims. Powers in dBm, gains in dBi.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor

from uavmarl.physics.channel import sinr_mw


def pathloss_db(distance_m: Tensor, *, carrier_ghz: float, pathloss_const_db: float) -> Tensor:
    """IEEE 802.11ad LOS path loss ``32.5 + 20 log10(f_GHz) + 20 log10(d)`` in dB.

    ``distance_m``: any shape, 3-D distance in metres, floored at 1 m. Returns the same shape.
    """
    return pathloss_const_db + 20.0 * math.log10(carrier_ghz) + 20.0 * torch.log10(distance_m.clamp_min(1.0))


def antenna_gain_dbi(psi_deg: Tensor, *, max_gain_dbi: float, beamwidth_3db_deg: float, log: str = "log10") -> Tensor:
    """ITU-R F.1336 pattern: ``G_max - 12 D^2`` for ``D < 1``, else ``G_max - 12 - 15 log(D)``.

    ``D = psi / phi_3``; ``log`` is ``"log10"`` (ITU) or ``"ln"`` (the paper, docs/model.md [D-6]).
    ``psi_deg``: any shape, degrees. Returns dBi, same shape.
    """
    if log not in ("log10", "ln"):
        raise ValueError(f"pattern_log must be 'log10' or 'ln', got {log!r}")
    d = psi_deg / beamwidth_3db_deg
    logf = torch.log10 if log == "log10" else torch.log
    main = max_gain_dbi - 12.0 * d.square()
    side = max_gain_dbi - 12.0 - 15.0 * logf(d.clamp_min(1.0))
    return torch.where(d < 1.0, main, side)


def sinr_and_interference(
    rx_serving_dbm: Tensor,
    interference_dbm: Tensor,
    serving: Tensor,
    active: Tensor,
    noise_power_dbm: float,
) -> tuple[Tensor, Tensor]:
    """SINR (linear) at each UE and the total interference (mW) it sees from non-serving UAVs.

    ``rx_serving_dbm [..., N]``: received power from the serving UAV; ``interference_dbm
    [..., N, J]``: power UAV ``j`` would put at UE ``n`` through its side lobes;
    ``serving [..., N]`` int64 serving UAV index (-1 unserved); ``active [..., J]`` bool.
    Every active UAV other than the server interferes. Returns ``(sinr [..., N],
    interference_mw [..., N])``; unserved UEs get SINR 0. The dBm form of :func:`sinr_mw`.
    """
    to_mw = math.log(10.0) / 10.0  # 10^(x/10) = exp(x ln10 / 10)
    return sinr_mw(torch.exp(rx_serving_dbm * to_mw), torch.exp(interference_dbm * to_mw), serving, active,
                   10.0 ** (noise_power_dbm / 10.0))
