"""60 GHz link budget: path loss, antenna pattern, noise, SINR and rates (docs/model.md §2.5).

Shapes: ``E`` envs, ``N`` UEs, ``J`` UAVs (agents then non-agents). Powers in dBm or mW,
gains in dBi, distances in metres, rates in Mbps.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor


def noise_dbm(*, bandwidth_hz: float, thermal_noise_dbm_hz: float, noise_figure_db: float) -> float:
    """Receiver noise power ``-174 + 10 log10(W) + NF`` in dBm (about -65.7 dBm at 2.16 GHz)."""
    return thermal_noise_dbm_hz + 10.0 * math.log10(bandwidth_hz) + noise_figure_db


def off_boresight_deg(horizontal_m: Tensor, below_m: Tensor) -> Tensor:
    """Angle in degrees between a nadir-pointing beam and the direction UAV -> UE (docs/model.md [D-7]).

    ``horizontal_m``: horizontal distance, ``below_m``: how far the UE is below the UAV
    (metres, same shape, any). Returns degrees in ``[0, 180]``, same shape.
    """
    return torch.rad2deg(torch.atan2(horizontal_m, below_m))


def antenna_gain_linear(psi_deg: Tensor, *, max_gain_dbi: float, beamwidth_3db_deg: float, log: str = "log10") -> Tensor:
    """The ITU-R F.1336 pattern ``G = G_max - 12 D^2`` for ``D < 1``, else ``G_max - 12 - 15 log(D)``
    (``D = psi / phi_3``; ``log`` is ``"log10"`` (ITU) or ``"ln"``, the paper, docs/model.md [D-6]) as a power
    ratio ``10^(G/10)``, without a branch.

    ``10^(G/10) = 10^(G_max/10) * max(D, 1)^(-1.5 c) * 10^(-1.2 min(D^2, 1))`` with ``c = 1``
    for ``log10`` and ``c = ln 10`` for ``ln``: for ``D < 1`` the first factor is 1 and the
    second is ``10^(-12 D^2 / 10)``; for ``D >= 1`` the second is ``10^(-12/10)`` and the first
    ``10^(-15 log(D) / 10)``. ``psi_deg``: any shape, degrees. Returns the same shape.
    """
    if log not in ("log10", "ln"):
        raise ValueError(f"pattern_log must be 'log10' or 'ln', got {log!r}")
    d = psi_deg * (1.0 / beamwidth_3db_deg)
    dc = d.clamp_min(1.0)
    side = dc.rsqrt().div_(dc) if log == "log10" else dc.pow_(-1.5 * math.log(10.0))  # D^-1.5 or D^(-1.5 ln 10)
    main = d.square_().clamp_max_(1.0).mul_(-1.2 * math.log(10.0)).exp_()
    return side.mul_(main).mul_(10.0 ** (max_gain_dbi / 10.0))


def pathgain_linear(distance_sq_m2: Tensor, *, carrier_ghz: float, pathloss_const_db: float) -> Tensor:
    """Path gain ``10^(-L(d)/10)`` of the IEEE 802.11ad LOS path loss
    ``L = C + 20 log10(f_GHz) + 20 log10(d)`` (dB, ``C`` = 32.5) from the *squared* 3-D distance.

    ``10^(-L/10) = 10^(-(C + 20 log10 f_GHz)/10) / max(d^2, 1)``: no sqrt, log or pow.
    ``distance_sq_m2``: any shape, m^2 (the 1 m floor of ``d`` is a 1 m^2 floor of ``d^2``).
    Returns a power ratio, same shape.
    """
    at_1m = 10.0 ** (-(pathloss_const_db + 20.0 * math.log10(carrier_ghz)) / 10.0)
    return distance_sq_m2.clamp_min(1.0).reciprocal_().mul_(at_1m)


def sinr_mw(
    signal_mw: Tensor, interferer_mw: Tensor, serving: Tensor, active: Tensor, noise_mw: float
) -> tuple[Tensor, Tensor]:
    """:func:`sinr_and_interference` in linear units: ``signal_mw [..., N]`` from the server,
    ``interferer_mw [..., N, J]`` that UAV ``j`` would put at UE ``n``, ``serving [..., N]``
    int64 (-1 unserved), ``active [..., J]`` bool, noise in mW.

    Returns ``(sinr [..., N], interference_mw [..., N])``: the sum over active UAVs other
    than the server (all active ones for an unserved UE, whose SINR is 0).
    """
    others = interferer_mw * active.unsqueeze(-2).to(interferer_mw.dtype)  # [..., N, J]
    own = serving.clamp_min(0).unsqueeze(-1)
    others.scatter_(-1, own, others.gather(-1, own) * (serving < 0).unsqueeze(-1))  # drop the server's own term
    interference_mw = others.sum(-1)
    sinr = signal_mw / (noise_mw + interference_mw) * (serving >= 0)
    return sinr, interference_mw


def shannon_rate_mbps(sinr: Tensor, *, bandwidth_hz: float) -> Tensor:
    """Shannon capacity ``W log2(1 + SINR)`` in Mbps; any shape."""
    return bandwidth_hz / 1e6 * torch.log2(1.0 + sinr)


def mcs_rate_mbps(effective_rx_dbm: Tensor, sensitivity_dbm: Tensor, rate_mbps: Tensor) -> Tensor:
    """IEEE 802.11ad MCS lookup (paper Table I): the highest rate whose sensitivity is met.

    ``effective_rx_dbm``: any shape, ``P_rx - 10 log10(1 + I / n)`` in dBm;
    ``sensitivity_dbm [L]`` ascending, ``rate_mbps [L]``. Below the first sensitivity the
    rate is 0. Returns Mbps, same shape as ``effective_rx_dbm``.
    """
    level = torch.searchsorted(sensitivity_dbm, effective_rx_dbm.contiguous(), right=True)  # 0..L
    table = torch.cat([rate_mbps.new_zeros(1), rate_mbps])
    return table[level]
