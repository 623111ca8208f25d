"""Shared helpers for the environment tests.

Everything here is written from the model (docs/model.md), independently of the package: the rotary-wing
power, a per-UE/per-UAV ``math`` reference of association, SINR, rate and QoS, a
brute-force raster of disk areas and a parser of the observation layout.
"""
from __future__ import annotations

import math
import os

import numpy as np
import torch

# 2 cores, often shared: one intra-op thread is several times faster than two here.
torch.set_num_threads(1)


def shared_scope(fixture_name: str, config) -> str:
    """The scope of a fixture several tests read: one build per module, except in mutmut's stats
    run (``MUTANT_UNDER_TEST=stats``). mutmut credits the package functions called while a test
    runs to that test, and a module fixture's setup only to the first test that built it; so
    there every test builds its own, and each is run against the mutants of what it reads."""
    return "function" if os.environ.get("MUTANT_UNDER_TEST") == "stats" else "module"


# --- the model's constants (docs/model.md), copied by hand (not read from the package's YAML) ---
SPEC = dict(
    map_size=6000.0, max_alt=2500.0, levels=(1500.0, 2000.0, 2500.0), dt=45.0, speed=20.0,
    battery_j=5870e-3 * 3600.0 * 15.2,
    delta=0.012, rho=1.225, s=0.05, A=0.503, omega=300.0, R=0.4, k=0.1, W=1.375 * 9.80665,
    U_tip=120.0, v0=4.03, d0=0.6,
    beamwidth=80.0, g_tx=19.0, p_tx=24.0, g_rx=3.0, bw_hz=2.16e9, phi3=10.0,
    mcs_sens=(-78.0, -68.0, -66.0, -65.0, -64.0, -63.0, -62.0, -61.0, -59.0, -55.0, -54.0, -53.0),
    mcs_rate=(27.5, 385.0, 770.0, 962.5, 1155.0, 1540.0, 1925.0, 2310.0, 2502.5, 3080.0, 3850.0, 4620.0),
    video_slope=0.01, video_mid=1024.0, obs_radius=2100.0, T=40,
)


def spec_power(v: float, blade: str = "zeng2019") -> float:
    """Zeng et al. 2019 rotary-wing power at speed ``v`` (docs/model.md §2.3), in plain math."""
    c = SPEC
    p_o = c["delta"] / 8 * c["rho"] * c["s"] * c["A"] * c["omega"] ** 3 * c["R"] ** 3
    p_i = (1 + c["k"]) * c["W"] ** 1.5 / math.sqrt(2 * c["rho"] * c["A"])
    u2 = c["U_tip"] ** 2 if blade == "zeng2019" else c["U_tip"]
    return (p_o * (1 + 3 * v * v / u2)
            + p_i * math.sqrt(math.sqrt(1 + v**4 / (4 * c["v0"] ** 4)) - v * v / (2 * c["v0"] ** 2))
            + 0.5 * c["d0"] * c["rho"] * c["s"] * c["A"] * v**3)


HOVER_W = spec_power(0.0)
MOVE_W = spec_power(SPEC["speed"])
HOVER_DROP = HOVER_W * SPEC["dt"] / SPEC["battery_j"]
MOVE_DROP = MOVE_W * SPEC["dt"] / SPEC["battery_j"]


def spec_noise_dbm() -> float:
    return -174.0 + 10 * math.log10(SPEC["bw_hz"]) + 15.0


def spec_pathloss(d: float) -> float:
    return 32.5 + 20 * math.log10(60.0) + 20 * math.log10(max(d, 1.0))


def spec_gain(psi_deg: float, log=math.log10, gmax: float = 19.0, phi3: float = 10.0) -> float:
    d = psi_deg / phi3
    return gmax - 12 * d * d if d < 1 else gmax - 12 - 15 * log(d)


def spec_mcs(eff_dbm: float) -> float:
    rate = 0.0
    for s, r in zip(SPEC["mcs_sens"], SPEC["mcs_rate"]):
        if eff_dbm >= s:
            rate = r
    return rate


def spec_qos(rate: float, service: int) -> float:
    if service == 0:
        return 1.0 / (1.0 + math.exp(-SPEC["video_slope"] * (rate - SPEC["video_mid"])))
    return math.log(rate + 1.0)


def ref_links(ue_pos, uav_pos, active, service, energy, rate_model="shannon", pattern_log=math.log10, p_tx=SPEC["p_tx"]):
    """One env, loops over UEs and UAVs: serving index, rate, qos, support, r_u per agent.

    ``ue_pos [N,3]``, ``uav_pos [J,3]`` (lists or tensors), ``active [J]``, ``service [N]``,
    ``energy [M]``. Returns plain Python lists / floats.
    """
    ue_pos, uav_pos = [list(map(float, p)) for p in ue_pos], [list(map(float, p)) for p in uav_pos]
    active, service = [bool(a) for a in active], [int(s) for s in service]
    M = len(energy)
    tan = math.tan(math.radians(SPEC["beamwidth"] / 2))
    noise_mw = 10 ** (spec_noise_dbm() / 10)
    serving, rates, qoss = [], [], []
    for n, (ux, uy, uz) in enumerate(ue_pos):
        best, best_rx = -1, -math.inf
        rx_all, horiz_all, dist_all = [], [], []
        for j, (x, y, z) in enumerate(uav_pos):
            h = math.hypot(ux - x, uy - y)
            d = math.sqrt(h * h + (uz - z) ** 2)
            rx = SPEC["g_tx"] + p_tx + SPEC["g_rx"] - spec_pathloss(d)
            rx_all.append(rx), horiz_all.append(h), dist_all.append(d)
            r = max(0.0, z - uz) * tan
            if active[j] and h <= r and rx > best_rx:  # strict '>' keeps the lowest index on ties
                best, best_rx = j, rx
        serving.append(best)
        if best < 0:
            rates.append(0.0), qoss.append(0.0)
            continue
        interf = 0.0
        for j, (_x, _y, z) in enumerate(uav_pos):
            if j == best or not active[j]:
                continue
            psi = math.degrees(math.atan2(horiz_all[j], z - uz))
            interf += 10 ** ((spec_gain(psi, pattern_log) + p_tx - spec_pathloss(dist_all[j])) / 10)
        if rate_model == "shannon":
            sinr = 10 ** (best_rx / 10) / (noise_mw + interf)
            rate = SPEC["bw_hz"] / 1e6 * math.log2(1 + sinr)
        else:
            rate = spec_mcs(best_rx - 10 * math.log10(1 + interf / noise_mw))
        rates.append(rate)
        qoss.append(spec_qos(rate, service[n]))
    support = sum(s >= 0 for s in serving) / len(serving)
    r_u = [sum(q for s, q in zip(serving, qoss) if s == m) for m in range(M)]
    return dict(serving=serving, rate=rates, qos=qoss, support=support, r_u=r_u)


def grid_areas(centers, radii, active, map_size: float, n: int = 1500):
    """Brute-force raster: areas of each disk, of the union and of the intersection of the
    active disks, clipped to ``[0, map_size]^2``, on an ``n x n`` grid of cell centres."""
    c = (np.arange(n) + 0.5) * (map_size / n)
    X, Y = np.meshgrid(c, c, indexing="ij")
    cell = (map_size / n) ** 2
    masks = [((X - cx) ** 2 + (Y - cy) ** 2 <= r * r) for (cx, cy), r in zip(centers, radii)]
    each = [float(m.sum() * cell) if a else 0.0 for m, a in zip(masks, active)]
    inside = [m for m, a in zip(masks, active) if a]
    if not inside:
        return each, 0.0, 0.0
    union = np.logical_or.reduce(inside).sum() * cell
    inter = np.logical_and.reduce(inside).sum() * cell
    return each, float(union), float(inter)


class ObsLayout:
    """Slices of one agent's observation vector, from docs/model.md §2.9."""

    def __init__(self, M: int, K: int, N: int, offset: bool = True, time: bool = True):
        p = 3 if offset else 1
        self.p, self.M, self.K, self.N = p, M, K, N
        self.uav0 = 4
        self.ue0 = 4 + (M + K - 1) * (p + 2)
        self.D = self.ue0 + N * (p + 3) + int(time)
        self.time = time

    def own_pos(self, o):
        return o[..., 0:3]

    def own_energy(self, o):
        return o[..., 3]

    def uav_block(self, o):  # [..., J-1, p+2]: pos, visible, active
        return o[..., self.uav0:self.ue0].unflatten(-1, (self.M + self.K - 1, self.p + 2))

    def ue_block(self, o):  # [..., N, p+3]: pos, visible, served-any, served-by-me
        end = self.ue0 + self.N * (self.p + 3)
        return o[..., self.ue0:end].unflatten(-1, (self.N, self.p + 3))

    def t(self, o):
        return o[..., -1]

