"""Builders for the per-method networks from the ``method.model`` config node.

Observations are ``[*B, M, D]``; every builder returns a module mapping them to
``[*B, M, 7]`` (logits or action values).
"""
from __future__ import annotations

import torch
from torch import nn
from torchrl.modules import MLP, MultiAgentMLP, MultiAgentNetBase

from uavmarl.models.commnet import MultiAgentCommNet
from uavmarl.models.policies import LeaderFollowerNet

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU}


def xavier_init_(net: nn.Module) -> nn.Module:
    """Xavier-uniform weights and zero biases for every linear layer, agent by agent."""
    params = net.params.items(True, True) if isinstance(net, MultiAgentNetBase) else net.named_parameters()
    stacked = isinstance(net, MultiAgentNetBase) and not net.share_params
    with torch.no_grad():
        for name, p in params:
            name = name if isinstance(name, str) else ".".join(name)
            if name.endswith("bias"):
                p.zero_()
            elif name.endswith("weight"):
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


class CentralCritic(nn.Module):
    """Action values ``Q_m(o_1..o_M, .)`` of ``n_heads`` agents (default: every agent) from one trunk
    over all observations and one linear head per agent: ``obs [*B, M, D]`` -> ``[*B, n_heads, A]``.

    The heads are distinct, so agents' rows differ (a single shared output would copy one row to
    every agent); the trunk is shared, so one forward costs one MLP, not ``M``.
    """

    def __init__(self, model, n_inputs: int, n_outputs: int, n_agents: int, *, device, n_heads: int | None = None):
        super().__init__()
        self.n_heads, self.n_outputs = n_agents if n_heads is None else n_heads, n_outputs
        self.net = MLP(in_features=n_agents * n_inputs, out_features=self.n_heads * n_outputs, depth=model.depth,
                       num_cells=model.num_cells, activation_class=ACTIVATIONS[model.activation], device=device)
        if model.init == "xavier":
            xavier_init_(self.net)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs.flatten(-2)).unflatten(-1, (self.n_heads, self.n_outputs))


class JointActionCritic(nn.Module):
    """Every agent's action values ``Q_m(o_1..o_M, a_{-m}, .)`` given the other agents' actions
    (the paper's ``Q(s, a)`` with the joint action, evaluated for each own action in one pass,
    as COMA's critic does): ``obs [*B, M, D], action [*B, M] -> [*B, M, A]``.

    Agent ``m``'s input is all observations and the one-hot joint action with its own entry
    zeroed (``M·D + M·A`` inputs), so the zeroed block also tells the net which agent it is
    scoring; one MLP is shared by the agents (with the team reward all ``Q_m`` are one ``Q(s, a)``).
    """

    def __init__(self, model, n_inputs: int, n_outputs: int, n_agents: int, *, device):
        super().__init__()
        self.n_outputs = n_outputs
        self.net = MLP(in_features=n_agents * (n_inputs + n_outputs), out_features=n_outputs, depth=model.depth,
                       num_cells=model.num_cells, activation_class=ACTIVATIONS[model.activation], device=device)
        if model.init == "xavier":
            xavier_init_(self.net)
        self.register_buffer("others", (1.0 - torch.eye(n_agents, device=device)).repeat_interleave(n_outputs, -1))

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        M = obs.shape[-2]
        one_hot = (action.unsqueeze(-1) == torch.arange(self.n_outputs, device=obs.device)).to(obs.dtype)  # [*B, M, A]
        acts = one_hot.flatten(-2).unsqueeze(-2) * self.others  # [*B, M, M·A], agent m's own block zero
        states = obs.flatten(-2).unsqueeze(-2).expand(*obs.shape[:-2], M, -1)  # [*B, M, M·D]
        return self.net(torch.cat([states, acts], -1))


def reads_all(actor: str, n_agents: int) -> list[bool]:
    """Which agents' actors read every agent's observation: all of them for ``commnet`` (Comp2),
    the leader (agent ``M-1``) for ``leader_commnet`` (Proposed), none for ``dnn``; all of them for
    ``leader_broadcast``, whose followers read the leader's message of every observation."""
    if actor in ("commnet", "leader_broadcast"):
        return [True] * n_agents
    if actor == "leader_commnet":
        return [False] * (n_agents - 1) + [True]
    return [False] * n_agents


def dueling_q(value: torch.Tensor, advantage: torch.Tensor) -> torch.Tensor:
    """``Q(a) = V + A(a) - mean_a' A(a')`` (Wang et al., 2016): ``value [..., 1]`` and
    ``advantage [..., A]`` -> ``[..., A]``; the mean of ``Q`` over actions is ``V``."""
    return value + advantage - advantage.mean(-1, keepdim=True)


class DuelingHead(nn.Module):
    """A dueling output on a network with ``1 + A`` outputs per agent: the first is the state value,
    the rest the advantages; ``[..., 1 + A] -> [..., A]`` by :func:`dueling_q` (Comp1's
    ``method.dueling``)."""

    def forward(self, out: torch.Tensor) -> torch.Tensor:
        return dueling_q(out[..., :1], out[..., 1:])


class DuelingCritic(nn.Module):
    """``Q_m(o_1..o_M, a) = V_m(o_1..o_M) + A_m(x_m, a) - mean_a' A_m(x_m, a')``: a centralised state
    value (a :class:`CentralCritic` with one output per agent) plus an advantage of the agent's
    own action from ``x_m``: its own observation ``o_m`` (one MLP per agent) where
    ``central[m]`` is false, every observation ``o_1..o_M`` (one :class:`CentralCritic` trunk
    with a head per such agent) where it is true. ``obs [*B, M, D] -> [*B, M, A]``.

    The action ranking should read what the agent's actor reads (``critic.advantage: actor``,
    :func:`reads_all`): an own-observation advantage gives an actor that reads the others
    (the CommNet leader, Comp2) no credit for using them, since its SAC target
    ``softmax(Q_m / alpha) = softmax(A_m / alpha)`` would not depend on them.
    """

    def __init__(self, model, n_inputs: int, n_outputs: int, n_agents: int, *, device, central: list[bool]):
        super().__init__()
        n_own = central.count(False)
        if len(central) != n_agents or any(central[:n_own]) or not all(central[n_own:]):
            raise ValueError(f"DuelingCritic: central must mark the last agents of {n_agents} (as reads_all does), got {central}")
        self.value = CentralCritic(model, n_inputs, 1, n_agents, device=device)
        self.n_own = n_own  # agents 0..n_own-1: own-row advantage; the rest: centralised (the Proposed leader is the last)
        self.advantage = build_mlp(model, n_inputs, n_outputs, n_own, centralised=False, device=device) if n_own else None
        self.central = (CentralCritic(model, n_inputs, n_outputs, n_agents, device=device, n_heads=n_agents - n_own)
                        if n_own < n_agents else None)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        parts = []
        if self.advantage is not None:
            parts.append(self.advantage(obs[..., :self.n_own, :]))
        if self.central is not None:
            parts.append(self.central(obs))
        return dueling_q(self.value(obs), torch.cat(parts, -2))


def build_critic_net(model, n_inputs: int, n_outputs: int, n_agents: int, *, device, actor: str = "dnn") -> nn.Module:
    """Centralised critic for every agent ``m``: ``trunk: shared`` is :class:`CentralCritic`
    (``Q_m(o_1..o_M, .)``); ``per_agent`` is one centralised MLP per agent; ``joint_action`` is
    :class:`JointActionCritic` (``Q_m(o_1..o_M, a_{-m}, .)``, which also reads the action);
    ``dueling`` is :class:`DuelingCritic` (centralised value; the advantage reads the own
    observation (``advantage: own``), every observation (``all``), or what the agent's actor
    ``actor`` reads (``actor``, :func:`reads_all`))."""
    if model.trunk == "shared":
        return CentralCritic(model, n_inputs, n_outputs, n_agents, device=device)
    if model.trunk == "dueling":
        central = [model.advantage == "all"] * n_agents if model.advantage in ("own", "all") else reads_all(actor, n_agents)
        return DuelingCritic(model, n_inputs, n_outputs, n_agents, device=device, central=central)
    if model.trunk == "joint_action":
        return JointActionCritic(model, n_inputs, n_outputs, n_agents, device=device)
    return build_mlp(model, n_inputs, n_outputs, n_agents, centralised=True, device=device)
