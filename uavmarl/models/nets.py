"""Builders of the actors and Q-networks from the ``method.actor`` node, and their Xavier init;
the critics are in :mod:`uavmarl.models.critics`.

Observations are ``[*B, M, D]``; every builder returns a module mapping them to
``[*B, M, 7]`` (logits or action values).
"""
from __future__ import annotations

import torch
from torch import nn
from torchrl.modules import MultiAgentMLP, MultiAgentNetBase

from uavmarl.models.commnet import MultiAgentCommNet
from uavmarl.models.policies import LeaderFollowerNet

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}


def xavier_init_(net: nn.Module) -> nn.Module:
    """Xavier-uniform weights and zero biases for every linear layer, agent by agent; a
    LayerNorm's gain (a weight of one dimension per agent) keeps its ones."""
    params = net.params.items(True, True) if isinstance(net, MultiAgentNetBase) else net.named_parameters()
    stacked = isinstance(net, MultiAgentNetBase) and not net.share_params
    with torch.no_grad():
        for name, p in params:
            name = name if isinstance(name, str) else ".".join(name)
            if name.endswith("bias"):
                p.zero_()
            elif name.endswith("weight") and p.dim() >= 2 + stacked:
                for w in (p.unbind(0) if stacked else (p,)):
                    nn.init.xavier_uniform_(w)
    return net


def build_mlp(model, n_inputs: int, n_outputs: int, n_agents: int, *, centralised: bool, device, use_td_params: bool = True,
              share_params: bool = False) -> MultiAgentMLP:
    """Per-agent MLP, one set of weights per agent (or one for all with ``share_params``):
    ``depth`` hidden layers of ``num_cells`` and a linear output."""
    net = MultiAgentMLP(n_agent_inputs=n_inputs, n_agent_outputs=n_outputs, n_agents=n_agents,
                        centralized=centralised, share_params=share_params, depth=model.depth, num_cells=model.num_cells,
                        activation_class=ACTIVATIONS[model.activation], device=device, use_td_params=use_td_params)
    return xavier_init_(net) if model.init == "xavier" else net


def build_commnet(model, n_inputs: int, n_outputs: int, n_agents: int, n_input_agents: int, *, device, use_td_params: bool = True,
                  share_params: bool = False) -> MultiAgentCommNet:
    """``n_agents`` CommNets of ``depth - 1`` communication layers (so ``depth + 1`` dense layers in all),
    one set of weights each (or one for all with ``share_params``)."""
    net = MultiAgentCommNet(n_inputs, n_outputs, n_agents, n_input_agents=n_input_agents, share_params=share_params,
                            num_cells=model.num_cells, comm_layers=model.depth - 1,
                            activation_class=ACTIVATIONS[model.activation], device=device, use_td_params=use_td_params)
    return xavier_init_(net) if model.init == "xavier" else net


def build_actor_net(model, n_inputs: int, n_outputs: int, n_agents: int, *, device, use_td_params: bool = True) -> nn.Module:
    """The actor of a method: ``dnn`` (every agent an MLP on its own observation), ``commnet``
    (every agent its own CommNet over all observations) or ``leader_commnet`` (agent M-1 a
    CommNet, the others MLPs: the Proposed method) or ``leader_broadcast`` (the same, and each follower
    also reads the leader's message of ``message_dim`` values, :class:`LeaderFollowerNet`). ``share_params`` (the paper's "the training
    parameters ... are shared", Section IV) gives the agents of one kind one set of weights: all
    agents for ``dnn`` and ``commnet``, the followers for ``leader_commnet``. A shared MultiAgentMLP
    does not copy one output to every agent here: each agent's row reads its own observation."""
    kw = dict(device=device, use_td_params=use_td_params, share_params=model.share_params)
    if model.actor == "dnn":
        return build_mlp(model, n_inputs, n_outputs, n_agents, centralised=False, **kw)
    if model.actor == "commnet":
        return build_commnet(model, n_inputs, n_outputs, n_agents, n_agents, **kw)
    if model.actor in ("leader_commnet", "leader_broadcast"):
        k = model.message_dim if model.actor == "leader_broadcast" else 0  # the leader's message to the followers
        followers = build_mlp(model, n_inputs + k, n_outputs, n_agents - 1, centralised=False, **kw) if n_agents > 1 else None
        leader = build_commnet(model, n_inputs, n_outputs + k, 1, n_agents, **{**kw, "share_params": False})
        return LeaderFollowerNet(leader, followers, n_actions=n_outputs, message_dim=k)
    raise ValueError("method.model.actor must be one of ['dnn', 'commnet', 'leader_commnet', 'leader_broadcast'], "
                     f"got {model.actor!r}")


def build_q_net(model, n_inputs: int, n_actions: int, n_agents: int, *, dueling: bool, device,
                use_td_params: bool = True) -> nn.Module:
    """Comp1's Q-network: the actor net of ``model`` with ``n_actions`` outputs per agent, or with
    ``dueling`` one more (the state value) and a :class:`DuelingHead`; ``[*B, M, D] -> [*B, M, A]``."""
    net = build_actor_net(model, n_inputs, n_actions + 1 if dueling else n_actions, n_agents, device=device,
                          use_td_params=use_td_params)
    return nn.Sequential(net, DuelingHead()) if dueling else net


def dueling_q(value: torch.Tensor, advantage: torch.Tensor) -> torch.Tensor:
    """``Q(a) = V + A(a) - mean_a' A(a')`` (Wang et al., 2016): ``value [..., 1]`` and
    ``advantage [..., A]`` -> ``[..., A]``; the mean of ``Q`` over actions is ``V``."""
    return value + advantage - advantage.mean(-1, keepdim=True)


class DuelingHead(nn.Module):
    """A dueling output on a network with ``1 + A`` outputs per agent: the first is the state value,
    the rest the advantages; ``[..., 1 + A] -> [..., A]`` by :func:`dueling_q` (Comp1's
    ``method.dueling``, the attention critic)."""

    def forward(self, out: torch.Tensor) -> torch.Tensor:
        return dueling_q(out[..., :1], out[..., 1:])
