"""CommNet (Sukhbaatar et al. 2016; the paper's eqs. 21-24) as a TorchRL multi-agent net.

``h^1_j = ReLU(Encoder(o_j))``; for ``l = 1..L``: ``c^l_j = mean_{j' != j} h^l_{j'}``,
``h^{l+1}_j = ReLU(f^l([h^l_j, c^l_j]))``; the output is ``Linear(concat(h^{L+1}_1..h^{L+1}_M))``.
With the defaults (L = 4) that is 6 dense layers of 64 units with ReLU on the first five,
as the paper's networks.
"""
from __future__ import annotations

import torch
from torch import Tensor, nn
from torchrl.modules import MultiAgentNetBase


class CommNet(nn.Module):
    """One CommNet: all agents' observations ``[*B, M, D]`` -> one output ``[*B, n_outputs]`` (the
    paper's eq. 24, a head over every row's final state), or with ``per_row`` one per row,
    ``[*B, M, n_outputs]``, a decoder shared by the rows (Sukhbaatar et al.'s own output).

    :meth:`hidden` gives the final hidden states ``[*B, M, H]``, which are permutation
    equivariant in the agent rows; with ``M = 1`` the communication vector is zero.
    """

    def __init__(self, n_agents: int, n_inputs: int, n_outputs: int, *, num_cells: int = 64, comm_layers: int = 4,
                 activation_class: type[nn.Module] = nn.ReLU, device=None, per_row: bool = False):
        super().__init__()
        self.n_agents, self.per_row = n_agents, per_row
        self.encoder = nn.Linear(n_inputs, num_cells, device=device)
        self.comm = nn.ModuleList(nn.Linear(2 * num_cells, num_cells, device=device) for _ in range(comm_layers))
        self.head = nn.Linear((1 if per_row else n_agents) * num_cells, n_outputs, device=device)
        self.act = activation_class()

    def hidden(self, obs: Tensor) -> Tensor:
        h = self.act(self.encoder(obs))
        for f in self.comm:
            h = self.act(f(torch.cat([h, self._others(h)], dim=-1)))
        return h

    def _others(self, h: Tensor) -> Tensor:
        """Each row's mean of the other rows' states ``[*B, M, H]``; 0 if ``M = 1``."""
        return (h.sum(-2, keepdim=True) - h) / max(self.n_agents - 1, 1)

    def forward(self, obs: Tensor) -> Tensor:
        h = self.hidden(obs)
        return self.head(h if self.per_row else h.flatten(-2))

    def messages(self, obs: Tensor) -> Tensor:
        """What each row hears at the head: the mean of the other rows' final hidden states,
        ``[*B, M, D] -> [*B, M, H]`` (zero if ``M = 1``)."""
        return self._others(self.hidden(obs))


class MultiAgentCommNet(MultiAgentNetBase):
    """``n_agents`` CommNets over the same ``n_input_agents`` observations, in TorchRL's
    multi-agent net style: input ``[*B, n_input_agents, D]``, output ``[*B, n_agents, n_agent_outputs]``.

    With ``share_params=False`` each output agent has its own CommNet (the Comp2 method),
    run in one ``torch.vmap``; with ``n_agents=1`` it is the Proposed method's leader.
    """

    def __init__(self, n_agent_inputs: int, n_agent_outputs: int, n_agents: int, *, n_input_agents: int,
                 share_params: bool = False, num_cells: int = 64, comm_layers: int = 4,
                 activation_class: type[nn.Module] = nn.ReLU, device=None, use_td_params: bool = True):
        self.n_agent_inputs, self.n_agent_outputs, self.n_input_agents = n_agent_inputs, n_agent_outputs, n_input_agents
        self.num_cells, self.comm_layers, self.activation_class = num_cells, comm_layers, activation_class
        super().__init__(n_agents=n_agents, centralized=True, share_params=share_params, agent_dim=-2,
                         device=device, use_td_params=use_td_params)

    def _build_single_net(self, *, device, **kwargs) -> nn.Module:
        return CommNet(self.n_input_agents, self.n_agent_inputs, self.n_agent_outputs, num_cells=self.num_cells,
                       comm_layers=self.comm_layers, activation_class=self.activation_class, device=device)

    def messages(self, obs: Tensor) -> Tensor:
        """What each agent's CommNet hears at its own row (:meth:`CommNet.messages`; agent ``a`` of
        ``n`` is row ``M_in - n + a``: Comp2's agent ``m`` row ``m``, the lone leader the last row):
        ``[*B, M_in, D] -> [*B, n_agents, H]``."""
        self._pre_forward_check(obs)
        own = slice(self.n_input_agents - self.n_agents, None)

        def one(params, x):
            with params.to_module(self._empty_net, preserve_module_state=False):
                return self._empty_net.messages(x)

        if self.share_params:
            return one(self.params, obs)[..., own, :]
        every = torch.vmap(one, in_dims=(0, None), out_dims=-3)(self.params, obs)  # [*B, n_agents, M_in, H]
        return every[..., own, :].diagonal(dim1=-3, dim2=-2).movedim(-1, -2)

    def _pre_forward_check(self, inputs: Tensor) -> Tensor:
        if inputs.shape[-2:] != (self.n_input_agents, self.n_agent_inputs):
            raise ValueError(f"MultiAgentCommNet expects [..., {self.n_input_agents}, {self.n_agent_inputs}] inputs, got {list(inputs.shape)}")
        return inputs
