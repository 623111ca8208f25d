"""The Proposed method's policy network: a CommNet leader with DNN followers in one module."""
from __future__ import annotations

import torch
from torch import Tensor, nn


class LeaderFollowerNet(nn.Module):
    """Agents ``0..M-2`` act on their own observation with per-agent MLPs; agent ``M-1``
    (the leader) acts with a CommNet over every agent's observation.

    ``obs [*B, M, D]`` -> ``[*B, M, A]``. ``followers`` is ``None`` when ``M = 1``.

    With ``message_dim = K > 0`` (the ``leader_broadcast`` actor) the leader also broadcasts: its
    CommNet gives ``A + K`` outputs, the logits and a message ``u = tanh(.) [*B, K]``, and each
    follower's MLP reads ``[o_m, u]`` (``D + K`` inputs), so the followers hear what the leader
    gathered, trained end to end through the followers' actor loss (docs/model.md, "Methods").
    """

    def __init__(self, leader: nn.Module, followers: nn.Module | None, *, n_actions: int, message_dim: int = 0):
        super().__init__()
        self.leader, self.followers = leader, followers
        self.n_actions, self.message_dim = n_actions, message_dim

    def message(self, leader_out: Tensor) -> Tensor:
        """The broadcast ``[*B, 1, K]`` in a leader output ``[*B, 1, A + K]``."""
        return torch.tanh(leader_out[..., self.n_actions:])

    def messages(self, obs: Tensor) -> Tensor:
        """What each agent's actor hears from the others, ``obs [*B, M, D] -> [*B, M, W]``
        (``W = max(H, K)``, zero-padded): the leader its CommNet's communication vector at its own
        row (:meth:`CommNet.messages`, ``H`` values), each follower the broadcast ``u`` (``K``
        values; nothing, zeros, without a broadcast). The ``advantage: heard`` critic's input."""
        received = self.leader.messages(obs)  # [*B, 1, H]
        width = max(received.shape[-1], self.message_dim)
        followers = obs.new_zeros(*obs.shape[:-2], obs.shape[-2] - 1, width)
        if self.message_dim:
            u = self.message(self.leader(obs)).expand(*followers.shape[:-1], self.message_dim)
            followers = torch.nn.functional.pad(u, (0, width - self.message_dim))
        return torch.cat([followers, torch.nn.functional.pad(received, (0, width - received.shape[-1]))], -2)

    def forward(self, obs: Tensor, heard: Tensor | None = None) -> Tensor:
        """``heard [*B, M, D]``: what the leader reads instead of ``obs`` (an intervention on what it
        hears, uavmarl.evaluation.records); the followers still read their own rows of ``obs``."""
        out = self.leader(obs if heard is None else heard)  # [*B, 1, A + K]
        lead = out[..., :self.n_actions]
        if self.followers is None:
            return lead
        own = obs[..., :-1, :]
        if self.message_dim:
            own = torch.cat([own, self.message(out).expand(*own.shape[:-1], self.message_dim)], dim=-1)
        return torch.cat([self.followers(own), lead], dim=-2)
