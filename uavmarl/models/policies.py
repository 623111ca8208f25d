"""The Proposed method's policy network: a CommNet leader with DNN followers in one module."""
from __future__ import annotations

import torch
from torch import Tensor, nn


class LeaderFollowerNet(nn.Module):
    """Agents ``0..M-2`` act on their own observation with per-agent MLPs; agent ``M-1``
    (the leader) acts with a CommNet over every agent's observation.

    ``obs [*B, M, D]`` -> ``[*B, M, A]``. ``followers`` is ``None`` when ``M = 1``.
    """

    def __init__(self, leader: nn.Module, followers: nn.Module | None):
        super().__init__()
        self.leader, self.followers = leader, followers

    def forward(self, obs: Tensor) -> Tensor:
        lead = self.leader(obs)  # [*B, 1, A]
        if self.followers is None:
            return lead
        return torch.cat([self.followers(obs[..., :-1, :]), lead], dim=-2)
