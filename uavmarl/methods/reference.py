"""Two non-learning reference policies, reported beside the learners:

* ``spread``: a hand-written formation. Agent ``m`` flies to a fixed spot on a circle around
  the map centre (x first, then y, 900 m per step), climbs or descends to a fixed altitude
  level, then hovers.
* ``planner``: centralised one-step lookahead that knows the model. Starting from "all hover",
  it sweeps over the agents in turn and gives each the action that maximises the team's reward
  of the next step (every agent's ``r_e r_u r_c``, summed) with the others' actions held,
  until no agent changes (at most ``max_sweeps`` sweeps). UEs and non-agents are scored where
  they are now (their next move is random and at most 37.5 m). The result is a joint action
  that no single agent can improve on its own, by the model's one-step reward.

Both read the world's state from the ``("info", ...)`` keys every ``UAVBSEnv`` step writes.
"""
from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torch import Tensor, nn

from uavmarl.envs.world import N_ACTIONS, World
from uavmarl.methods.base import Method

INFO_KEYS = [("info", "uav_pos"), ("info", "ue_pos"), ("info", "ue_service"), ("info", "energy"), ("info", "uav_active")]


class SpreadNet(nn.Module):
    """``uav_pos [E, J, 3]`` -> actions ``[E, M]`` of the fixed formation."""

    def __init__(self, world: World, *, radius_m: float, first_angle_deg: float, level: int):
        super().__init__()
        cfg, M = world.cfg, world.M
        if not 0 <= level < len(cfg.altitude_levels_m):
            raise ValueError(f"method.level: must index env.altitude_levels_m (0..{len(cfg.altitude_levels_m) - 1}), got {level}")
        angles = torch.deg2rad(first_angle_deg + 360.0 / M * torch.arange(M, dtype=torch.float64))
        c = cfg.map_size_m / 2.0
        spots = torch.stack([c + radius_m * torch.cos(angles), c + radius_m * torch.sin(angles)], -1)
        self.register_buffer("spots", spots.clamp(0.0, cfg.map_size_m).float().to(world.device))  # [M, 2]
        self.altitude_m, self.half_step_m, self.M = cfg.altitude_levels_m[level], world.step_m / 2.0, M

    def forward(self, uav_pos: Tensor) -> Tensor:
        pos = uav_pos[:, : self.M]
        dx, dy = (self.spots - pos[..., :2]).unbind(-1)
        dz = self.altitude_m - pos[..., 2]
        hover = torch.zeros_like(dx, dtype=torch.int64)
        # first unfinished axis wins: x (1 +x, 2 -x), then y (3, 4), then altitude (5 up, 6 down)
        act = torch.where(dz.abs() > 1.0, torch.where(dz > 0, 5, 6), hover)
        act = torch.where(dy.abs() > self.half_step_m, torch.where(dy > 0, 3, 4), act)
        return torch.where(dx.abs() > self.half_step_m, torch.where(dx > 0, 1, 2), act)


class PlannerNet(nn.Module):
    """The world's state (``INFO_KEYS``) -> the coordinate-ascent joint action ``[E, M]``."""

    def __init__(self, world: World, *, max_sweeps: int):
        super().__init__()
        self.world, self.max_sweeps = world, max_sweeps

    def team_reward(self, uav_pos: Tensor, ue_pos: Tensor, ue_service: Tensor, energy: Tensor,
                    active: Tensor, action: Tensor) -> Tensor:
        """``[B]`` next-step team reward of ``action [B, M]`` with UEs and non-agents held."""
        w = self.world
        agents, energy = w.move_agents(uav_pos[:, : w.M], energy, action)
        uav_pos = torch.cat([agents, uav_pos[:, w.M :]], dim=1)
        active = torch.cat([energy > 0.0, active[:, w.M :]], dim=1)
        return w.links_of(uav_pos, ue_pos, ue_service, energy, active)["reward"].sum(-1)

    def forward(self, uav_pos: Tensor, ue_pos: Tensor, ue_service: Tensor, energy: Tensor, active: Tensor) -> Tensor:
        E, M, A = energy.shape[0], self.world.M, N_ACTIONS
        state = [x.repeat_interleave(A, dim=0) for x in (uav_pos, ue_pos, ue_service, energy, active)]
        joint = torch.zeros(E, M, dtype=torch.int64, device=energy.device)
        candidates = torch.arange(A, device=energy.device).repeat(E)  # [E * A]
        for _ in range(self.max_sweeps):
            before = joint.clone()
            for m in range(M):  # coordinate ascent: one agent at a time, all its actions at once
                trial = joint.repeat_interleave(A, dim=0)
                trial[:, m] = candidates
                score = self.team_reward(*state, trial).view(E, A)
                top, best = score.max(-1)  # ties: the lowest action index (hover first)
                # keep the current action unless another one is strictly better
                keep = score.gather(1, joint[:, m : m + 1]).squeeze(1) >= top
                joint[:, m] = torch.where(keep, joint[:, m], best)
            if torch.equal(joint, before):
                break
        return joint


class ReferenceMethod(Method):
    """``spread`` or ``planner``: the same greedy policy for collection and evaluation."""

    def __init__(self, cfg, env, **kwargs):
        super().__init__(cfg, env, **kwargs)
        if cfg.algorithm == "spread":
            net = SpreadNet(env.world, radius_m=cfg.radius_m, first_angle_deg=cfg.first_angle_deg, level=cfg.level)
            module = TensorDictModule(net, in_keys=[INFO_KEYS[0]], out_keys=[env.action_key])
        else:
            module = TensorDictModule(PlannerNet(env.world, max_sweeps=cfg.max_sweeps), in_keys=INFO_KEYS,
                                      out_keys=[env.action_key])
        self.collect_policy = self.eval_policy = module


__all__ = ["PlannerNet", "ReferenceMethod", "SpreadNet"]
