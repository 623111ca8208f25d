"""State and dynamics of a batch of multi-UAV access worlds (docs/model.md §2.1-2.8).

Everything the world does per step is here, as torch ops on the whole batch: UE and UAV
motion, battery discharge, non-agent failures, association, SINR, rates, QoS, support
rate, overlap and rewards. Shapes: ``E`` envs, ``M`` agents, ``K`` non-agents,
``J = M + K`` UAVs (agents first), ``N`` UEs. Positions in metres, ``z`` up.
"""
from __future__ import annotations

import math

import torch
from torch import Tensor

from uavmarl import physics
from uavmarl.schema import EnvConfig

# action -> (dx, dy, d_level): 0 hover, 1 +x, 2 -x, 3 +y, 4 -y, 5 +z (one level up), 6 -z
ACTION_DELTAS = ((0, 0, 0), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))
N_ACTIONS = len(ACTION_DELTAS)
MAX_PLACEMENT_DRAWS = 200  # UE placement redraws before giving up (about 10 suffice with the defaults)


class World:
    """A batch of ``E`` worlds on one device, with its own random generator.

    State (all batch-first): ``ue_pos [E,N,3]``, ``ue_service [E,N]`` int64,
    ``uav_pos [E,J,3]``, ``energy [E,M]`` battery fraction, ``nonagent_ok [E,K]`` bool,
    ``step [E]`` int64. :meth:`links` derives the rest from it.
    """

    def __init__(self, cfg: EnvConfig, num_envs: int, device: torch.device, generator: torch.Generator):
        self.cfg, self.E, self.device, self.gen = cfg, num_envs, device, generator
        self.M, self.K, self.N = cfg.n_agents, cfg.n_nonagents, cfg.n_ues
        self.J = self.M + self.K
        f32 = dict(device=device, dtype=torch.float32)
        # [M, L] each agent's altitude levels: the leader (agent M-1) has its own with leader_altitude_levels_m
        self.levels = torch.tensor(cfg.altitude_levels_m, **f32).repeat(self.M, 1)
        if cfg.leader_altitude_levels_m:
            self.levels[-1] = torch.tensor(cfg.leader_altitude_levels_m, **f32)
        self.deltas = torch.tensor(ACTION_DELTAS, device=device, dtype=torch.int64)
        self.step_m = cfg.uav_speed_mps * cfg.dt_s
        self.noise_dbm = physics.noise_dbm(
            bandwidth_hz=cfg.bandwidth_hz, thermal_noise_dbm_hz=cfg.thermal_noise_dbm_hz, noise_figure_db=cfg.noise_figure_db
        )
        # linear link budget (mW): P_rx = G_tx + P_tx + G_rx - L and interferers' P_tx + G(psi) - L
        self.noise_mw = 10.0 ** (self.noise_dbm / 10.0)
        self.rx_eirp_mw = 10.0 ** ((cfg.tx_gain_dbi + cfg.tx_power_dbm + cfg.rx_gain_dbi) / 10.0)
        self.tx_mw = 10.0 ** (cfg.tx_power_dbm / 10.0)
        self.tan_half_beam = physics.tan_half_beam(cfg.beamwidth_deg)
        self.hover_w, self.move_w = cfg.power_w(0.0), cfg.power_w(cfg.uav_speed_mps)
        self.battery_j = cfg.battery_mah / 1000.0 * 3600.0 * cfg.battery_v
        self.mcs_sens = torch.tensor(cfg.mcs_sensitivity_dbm, **f32)
        self.mcs_rate = torch.tensor(cfg.mcs_rate_mbps, **f32)
        self.service_probs = torch.tensor(cfg.ue_service_probs, **f32)
        xy = physics.circle_xy_m(self.K, radius_m=cfg.nonagent_radius_m, first_angle_deg=cfg.nonagent_first_angle_deg,
                                 map_size_m=cfg.map_size_m)  # inside the map: the schema checks it
        self.nonagent_pos = torch.cat([xy, torch.full_like(xy[:, :1], cfg.nonagent_altitude_m)], dim=-1).to(**f32)  # [K, 3]
        xy = self.nonagent_pos[:, :2]
        self.nonagent_pos[:, :2] = xy.clamp(0.0, cfg.map_size_m)
        start_xy = torch.tensor(cfg.agent_start_xy_m, **f32).expand(self.M, 2)
        self.agent_start = torch.cat([start_xy, self.levels[:, cfg.agent_start_level, None]], dim=-1)  # [M, 3]
        self.ue_pos = torch.zeros(self.E, self.N, 3, **f32)
        self.ue_service = torch.zeros(self.E, self.N, dtype=torch.int64, device=device)
        self.uav_pos = torch.zeros(self.E, self.J, 3, **f32)
        self.energy = torch.zeros(self.E, self.M, **f32)
        self.nonagent_ok = torch.zeros(self.E, self.K, dtype=torch.bool, device=device)
        self.step = torch.zeros(self.E, dtype=torch.int64, device=device)
        self.reset(torch.ones(self.E, dtype=torch.bool, device=device))

    # ------------------------------------------------------------------ sampling
    def _rand(self, *shape: int) -> Tensor:
        return torch.rand(*shape, generator=self.gen, device=self.device)

    def _sample_ue_xy(self, E: int) -> Tensor:
        """UE ground positions ``[E, N, 2]``: exponential distance from the centre, redrawn off-map."""
        size, c = self.cfg.map_size_m, self.cfg.map_size_m / 2.0
        if self.cfg.ue_placement == "uniform":
            return self._rand(E, self.N, 2) * size
        x = torch.full((E, self.N), -1.0, device=self.device)
        y = torch.full((E, self.N), -1.0, device=self.device)
        bad = torch.ones(E, self.N, dtype=torch.bool, device=self.device)
        for _ in range(MAX_PLACEMENT_DRAWS):  # rejection over the whole batch at once
            if not bad.any():
                return torch.stack([x, y], dim=-1)
            dist = -self.cfg.ue_distance_mean_m * torch.log1p(-self._rand(E, self.N))
            ang = 2.0 * math.pi * self._rand(E, self.N)
            x = torch.where(bad, c + dist * torch.cos(ang), x)
            y = torch.where(bad, c + dist * torch.sin(ang), y)
            bad = (x < 0.0) | (x > size) | (y < 0.0) | (y > size)
        if bad.any():
            raise ValueError(f"env.ue_distance_mean_m: {self.cfg.ue_distance_mean_m} m puts too few UEs on the "
                             f"map_size_m={size} m map ({MAX_PLACEMENT_DRAWS} draws left some off it); use a smaller mean")
        return torch.stack([x, y], dim=-1)

    def reset(self, mask: Tensor) -> None:
        """Re-initialise the worlds where ``mask [E]`` is True; the others are left as they are."""
        E = self.E
        alt = (-self.cfg.ue_altitude_mean_m * torch.log1p(-self._rand(E, self.N))).clamp(max=self.cfg.max_altitude_m)
        ue_pos = torch.cat([self._sample_ue_xy(E), alt.unsqueeze(-1)], dim=-1)
        service = torch.multinomial(self.service_probs, E * self.N, replacement=True, generator=self.gen).view(E, self.N)
        uav_pos = torch.cat([self.agent_start.expand(E, self.M, 3), self.nonagent_pos.expand(E, self.K, 3)], dim=1)
        m1, m2 = mask.view(E, 1), mask.view(E, 1, 1)
        self.ue_pos = torch.where(m2, ue_pos, self.ue_pos)
        self.ue_service = torch.where(m1, service, self.ue_service)
        self.uav_pos = torch.where(m2, uav_pos, self.uav_pos)
        self.energy = torch.where(m1, 1.0, self.energy)
        self.nonagent_ok = self.nonagent_ok | m1
        self.step = torch.where(mask, 0, self.step)

    # ------------------------------------------------------------------ dynamics
    def move_agents(self, agent_pos: Tensor, energy: Tensor, action: Tensor) -> tuple[Tensor, Tensor]:
        """Agents' positions ``[*B, M, 3]`` and battery fractions ``[*B, M]`` after ``action [*B, M]``
        (docs/model.md §2.2-2.3): a horizontal move is ``uav_speed_mps * dt_s`` metres, a vertical one a level;
        clamped moves and discharged agents hover; the battery drains by power x dt / capacity."""
        cfg = self.cfg
        alive = energy > 0.0
        d = self.deltas[action]  # [*B, M, 3]
        xy = (agent_pos[..., :2] + d[..., :2] * self.step_m).clamp(0.0, cfg.map_size_m)
        levels = self.levels.expand(*agent_pos.shape[:-1], -1)  # [*B, M, L]: agent m's levels
        level = (agent_pos[..., 2:3] - levels).abs().argmin(-1, keepdim=True)
        z = levels.gather(-1, (level + d[..., 2:3]).clamp(0, levels.shape[-1] - 1))
        new = torch.where(alive.unsqueeze(-1), torch.cat([xy, z], dim=-1), agent_pos)
        moved = (new != agent_pos).any(-1)  # a clamped move is hovering
        power = torch.where(moved, self.move_w, self.hover_w)
        energy = torch.where(alive, (energy - power * cfg.dt_s / self.battery_j).clamp_min(0.0), energy)
        return new, energy

    def advance(self, action: Tensor) -> None:
        """One step of ``dt_s``: agents act (``action [E, M]`` int64), batteries drain,
        non-agents may fail, UEs walk."""
        cfg = self.cfg
        new, self.energy = self.move_agents(self.uav_pos[:, : self.M], self.energy, action)
        self.uav_pos = torch.cat([new, self.uav_pos[:, self.M :]], dim=1)
        self.nonagent_ok = self.nonagent_ok & (self._rand(self.E, self.K) >= cfg.nonagent_failure_prob)
        step_len = self._rand(self.E, self.N) * (cfg.ue_max_speed_kmh / 3.6 * cfg.dt_s)
        heading = 2.0 * math.pi * self._rand(self.E, self.N)
        # x and y as planes [2, E, N], so every op runs along contiguous memory
        xy = torch.stack([torch.cos(heading), torch.sin(heading)]).mul_(step_len).add_(self.ue_pos[..., :2].permute(2, 0, 1))
        xy.abs_()  # reflect at 0
        xy.neg_().add_(cfg.map_size_m).abs_().neg_().add_(cfg.map_size_m)  # reflect at the far edge: L - |L - x|
        self.ue_pos = torch.stack([xy[0], xy[1], self.ue_pos[..., 2]], dim=-1)
        self.step = self.step + 1

    # ------------------------------------------------------------------ service
    @property
    def uav_active(self) -> Tensor:
        """``[E, J]`` bool: agents with charge left, non-agents still working."""
        return torch.cat([self.energy > 0.0, self.nonagent_ok], dim=1)

    def links(self) -> dict[str, Tensor]:
        """Association, rates, QoS, support rate, overlap and rewards of the current state."""
        return self.links_of(self.uav_pos, self.ue_pos, self.ue_service, self.energy, self.uav_active)

    def links_of(self, uav_pos: Tensor, ue_pos: Tensor, ue_service: Tensor, energy: Tensor, active: Tensor) -> dict[str, Tensor]:
        """Association, rates, QoS, support rate, overlap and rewards of any state with this world's
        constants: ``uav_pos [B,J,3]``, ``ue_pos [B,N,3]``, ``ue_service [B,N]``, ``energy [B,M]``,
        ``active [B,J]`` for any batch size ``B`` (the planner scores hypothetical states with it).

        The per-pair quantities are ``[E, N, J]`` (UE ``n``, UAV ``j``) and stay in linear
        units: path gain from the squared distance, received and interfering powers in mW,
        so no elementwise log or pow is needed (docs/model.md §2.5, same values as the dB form).
        """
        cfg, M = self.cfg, self.M
        # pair tensors are [E, N, J] (UE n, UAV j) laid out UAV-major ([E, J, N] in memory, .mT):
        # broadcasting a UAV's value along the 25 UEs vectorises much better than along 7 UAVs
        ue = ue_pos.transpose(1, 2).contiguous().unsqueeze(2)  # [E, 3, 1, N]
        uav = uav_pos.transpose(1, 2).unsqueeze(-1)  # [E, 3, J, 1]
        dx, dy = (ue[:, 0] - uav[:, 0]).mT, (ue[:, 1] - uav[:, 1]).mT  # [E, N, J]
        below = (uav[:, 2] - ue[:, 2]).mT  # height of the UAV above the UE
        horizontal_sq = dx.square_().addcmul_(dy, dy)
        horizontal = horizontal_sq.sqrt()
        pathgain = physics.pathgain_linear(torch.addcmul(horizontal_sq, below, below),
                                           carrier_ghz=cfg.carrier_ghz, pathloss_const_db=cfg.pathloss_const_db)
        radius = physics.coverage_radius_m(uav_pos[..., 2], ue_pos[..., 2], beamwidth_deg=cfg.beamwidth_deg)
        serving, best_gain = physics.associate_mw(horizontal, radius, pathgain, active)  # same EIRP for all: strongest = best gain
        signal_mw = best_gain * self.rx_eirp_mw  # [E, N]
        psi = physics.off_boresight_deg(horizontal, below)
        gain = physics.antenna_gain_linear(psi, max_gain_dbi=cfg.tx_gain_dbi, beamwidth_3db_deg=cfg.antenna_3db_deg, log=cfg.pattern_log)
        interferer_mw = gain.mul_(pathgain).mul_(self.tx_mw)  # [E, N, J]
        sinr, interference_mw = physics.sinr_mw(signal_mw, interferer_mw, serving, active, self.noise_mw)
        served = serving >= 0
        if cfg.rate_model == "shannon":
            rate = physics.shannon_rate_mbps(sinr, bandwidth_hz=cfg.bandwidth_hz)  # 0 where unserved (SINR 0)
        else:
            effective = 10.0 * torch.log10(signal_mw) - 10.0 * torch.log10(1.0 + interference_mw / self.noise_mw)
            rate = physics.mcs_rate_mbps(effective, self.mcs_sens, self.mcs_rate) * served
        q = physics.qos(rate, ue_service, video_slope=cfg.video_qos_slope, video_midpoint_mbps=cfg.video_qos_midpoint_mbps) * served
        support = served.float().mean(-1, keepdim=True)  # [E, 1]
        ground_r = uav_pos[..., 2] * self.tan_half_beam  # disks at altitude 0
        each, union, inter = physics.coverage_areas(uav_pos[..., :2], ground_r, active, map_size_m=cfg.map_size_m,
                                                    rows=cfg.overlap_raster_rows, intersection=cfg.overlap == "paper_printed")
        overlap = physics.overlap_ratio(each, union, inter, mode=cfg.overlap).unsqueeze(-1)  # [E, 1]
        by_agent = serving.unsqueeze(-1) == torch.arange(M, device=self.device)  # [E, N, M]
        r_u = (by_agent.to(q.dtype) * q.unsqueeze(-1)).sum(1)  # [E, M]
        r_e = energy.clamp_min(0.0)
        reward = r_e * r_u * (support / (1.0 + overlap))  # [E, M]
        return dict(serving=serving, rate=rate, qos=q, support=support, overlap=overlap, reward=reward, active=active)
