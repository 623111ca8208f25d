"""The centralised critics of the CTDE actor-critic, chosen by the ``method.critic`` node.

Every critic maps ``obs [*B, M, D]`` (with ``trunk: joint_action`` also the joint action
``[*B, M]``; with ``advantage: heard`` also the messages each actor heard ``[*B, M, W]``) to
per-agent action values ``Q_m [*B, M, A]``. docs/model.md, "Networks" and "Critics".

Every MLP of a critic is :func:`trunk` (one net) or :func:`agent_trunks` (one net per agent,
batched with ``torch.vmap`` over stacked parameters, TorchRL's ``MultiAgentNetBase``): ``depth``
hidden layers of ``num_cells``; ``critic.layer_norm`` puts a LayerNorm after each hidden linear
layer, before its activation (BRO's ordering), ``critic.batch_renorm`` a batch renormalisation
there instead (CrossQ's); ``critic.residual`` makes the hidden layers after
the first residual, ``h <- h + act(W LN(h))`` (SimBa's pre-norm skip, one linear per layer, so
the parameters and FLOPs are the plain MLP's).
"""
from __future__ import annotations

import math

import torch
from torch import nn
from torchrl.modules import MLP, BatchRenorm1d, MultiAgentMLP, MultiAgentNetBase

from uavmarl.models.nets import ACTIVATIONS, DuelingHead, dueling_q, xavier_init_


class ResidualMLP(nn.Module):
    """``x [..., n_in] -> [..., n_out]``: ``h = act(W_0 x)``, then ``depth - 1`` residual layers
    ``h <- h + act(W_l LN_l(h))``, then ``W_out LN(h)`` (LayerNorms where ``layer_norm``)."""

    def __init__(self, n_in: int, n_out: int, *, depth: int, num_cells: int, activation_class, layer_norm: bool, device=None):
        super().__init__()
        norm = (lambda: nn.LayerNorm(num_cells, device=device)) if layer_norm else nn.Identity
        self.inp = nn.Linear(n_in, num_cells, device=device)
        self.blocks = nn.ModuleList(nn.Linear(num_cells, num_cells, device=device) for _ in range(depth - 1))
        self.norms = nn.ModuleList(norm() for _ in range(depth))
        self.out = nn.Linear(num_cells, n_out, device=device)
        self.act = activation_class()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.act(self.inp(x))
        for block, norm in zip(self.blocks, self.norms):
            h = h + self.act(block(norm(h)))
        return self.out(self.norms[-1](h))


class MultiAgentResidualMLP(MultiAgentNetBase):
    """``n_agents`` :class:`ResidualMLP`, one per agent, in TorchRL's multi-agent net style:
    ``[*B, n_agents, n_in] -> [*B, n_agents, n_out]`` (``centralised``: each reads every row)."""

    def __init__(self, n_agent_inputs: int, n_agent_outputs: int, n_agents: int, *, cfg, device=None, centralised: bool = False):
        self.n_agent_inputs, self.n_agent_outputs, self.cfg = n_agent_inputs, n_agent_outputs, cfg
        super().__init__(n_agents=n_agents, centralized=centralised, share_params=False, agent_dim=-2, device=device)

    def _build_single_net(self, *, device, **kwargs) -> nn.Module:
        n_in = self.n_agent_inputs * (self.n_agents if self.centralized else 1)
        return trunk(self.cfg, n_in, self.n_agent_outputs, device=device, init=False)

    def _pre_forward_check(self, inputs: torch.Tensor) -> torch.Tensor:
        if inputs.shape[-2:] != (self.n_agents, self.n_agent_inputs):
            raise ValueError(f"MultiAgentResidualMLP expects [..., {self.n_agents}, {self.n_agent_inputs}] inputs, got {list(inputs.shape)}")
        return inputs.flatten(-2) if self.centralized else inputs


def _norm_kwargs(cfg) -> dict:
    if cfg.get("batch_renorm"):  # TorchRL's BatchRenorm1d at its defaults (momentum 0.01, 10,000 warm-up steps)
        return dict(norm_class=BatchRenorm1d, norm_kwargs={"num_features": cfg.num_cells})
    return dict(norm_class=nn.LayerNorm, norm_kwargs={"normalized_shape": cfg.num_cells}) if cfg.get("layer_norm") else {}


def trunk(cfg, n_in: int, n_out: int, *, device, init: bool = True, depth: int | None = None) -> nn.Module:
    """One critic MLP ``[..., n_in] -> [..., n_out]`` of ``cfg`` (the ``method.critic`` node), of
    ``depth`` hidden layers (default ``cfg.depth``)."""
    act, depth = ACTIVATIONS[cfg.activation], cfg.depth if depth is None else depth
    if cfg.get("residual"):
        net = ResidualMLP(n_in, n_out, depth=depth, num_cells=cfg.num_cells, activation_class=act,
                          layer_norm=bool(cfg.get("layer_norm")), device=device)
    else:
        net = MLP(in_features=n_in, out_features=n_out, depth=depth, num_cells=cfg.num_cells, activation_class=act,
                  device=device, **_norm_kwargs(cfg))
    return xavier_init_(net) if init and cfg.init == "xavier" else net


def agent_trunks(cfg, n_in: int, n_out: int, n_agents: int, *, device, centralised: bool = False) -> MultiAgentNetBase:
    """``n_agents`` critic MLPs, one set of weights each: ``[*B, n_agents, n_in] -> [*B, n_agents, n_out]``
    (``centralised``: each reads all ``n_agents`` rows, ``n_agents · n_in`` inputs)."""
    if cfg.get("residual"):
        net = MultiAgentResidualMLP(n_in, n_out, n_agents, cfg=cfg, device=device, centralised=centralised)
    else:
        net = MultiAgentMLP(n_agent_inputs=n_in, n_agent_outputs=n_out, n_agents=n_agents, centralized=centralised, share_params=False,
                            depth=cfg.depth, num_cells=cfg.num_cells, activation_class=ACTIVATIONS[cfg.activation], device=device,
                            **_norm_kwargs(cfg))
    return xavier_init_(net) if cfg.init == "xavier" else net


class CentralCritic(nn.Module):
    """Action values ``Q_m(o_1..o_M, .)`` of ``n_heads`` agents (default: every agent) from one trunk
    over all observations and one linear head per agent: ``obs [*B, M, D]`` -> ``[*B, n_heads, A]``.

    The heads are distinct, so agents' rows differ (a single shared output would copy one row to
    every agent); the trunk is shared, so one forward costs one MLP, not ``M``.
    """

    def __init__(self, model, n_inputs: int, n_outputs: int, n_agents: int, *, device, n_heads: int | None = None):
        super().__init__()
        self.n_heads, self.n_outputs = n_agents if n_heads is None else n_heads, n_outputs
        self.net = trunk(model, n_agents * n_inputs, self.n_heads * n_outputs, device=device)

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
        self.net = trunk(model, n_agents * (n_inputs + n_outputs), n_outputs, device=device)
        self.register_buffer("others", (1.0 - torch.eye(n_agents, device=device)).repeat_interleave(n_outputs, -1))

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        M = obs.shape[-2]
        one_hot = (action.unsqueeze(-1) == torch.arange(self.n_outputs, device=obs.device)).to(obs.dtype)  # [*B, M, A]
        acts = one_hot.flatten(-2).unsqueeze(-2) * self.others  # [*B, M, M·A], agent m's own block zero
        states = obs.flatten(-2).unsqueeze(-2).expand(*obs.shape[:-2], M, -1)  # [*B, M, M·D]
        return self.net(torch.cat([states, acts], -1))


class DuelingCritic(nn.Module):
    """``Q_m(o_1..o_M, a) = V_m(o_1..o_M) + A_m(x_m, a) - mean_a' A_m(x_m, a')``: a centralised state
    value (a :class:`CentralCritic` with one output per agent) plus an advantage of the agent's
    own action from ``x_m``, as ``reads[m]`` says: ``own`` (``o_m``; one MLP per agent, the
    submodule ``advantage``), ``all`` (``o_1..o_M``; one :class:`CentralCritic` trunk with a head
    per agent, ``central``), ``all_per_agent`` (``o_1..o_M``; one MLP per agent, ``per_agent``),
    ``heard`` (``[o_m, u_m]``, the ``widths[m]`` values agent ``m``'s actor heard, detached; one
    MLP per agent, ``heard``, and ``heard_<first agent>`` for a second width). Each run of agents
    that read alike is one net. ``obs [*B, M, D] (, messages [*B, M, W]) -> [*B, M, A]``.

    An own-observation advantage gives an actor that reads the others (the CommNet leader,
    Comp2) no credit for using them, since its SAC target ``softmax(Q_m / alpha) =
    softmax(A_m / alpha)`` would not depend on them (docs/model.md, "Critics").
    """

    NAMES = {"own": "advantage", "all": "central", "all_per_agent": "per_agent", "heard": "heard"}

    def __init__(self, cfg, D: int, A: int, M: int, *, device, reads: list[str], widths: list[int] | None = None):
        super().__init__()
        widths = widths or [0] * M
        if len(reads) != M or len(widths) != M:
            raise ValueError(f"DuelingCritic: reads and widths must name each of {M} agents, got {reads}, {widths}")
        self.value = CentralCritic(cfg, D, 1, M, device=device)
        self.groups, first = [], 0  # (submodule name, what it reads, its agents, message width)
        for m in range(1, M + 1):
            if m < M and (reads[m], widths[m]) == (reads[first], widths[first]):
                continue
            kind, n, w = reads[first], m - first, widths[first]
            name = self.NAMES[kind] if not hasattr(self, self.NAMES[kind]) else f"{self.NAMES[kind]}_{first}"
            if kind == "all":
                net = CentralCritic(cfg, D, A, M, device=device, n_heads=n)
            elif kind == "all_per_agent":
                net = agent_trunks(cfg, M * D, A, n, device=device)
            else:
                net = agent_trunks(cfg, D + w, A, n, device=device)
            self.add_module(name, net)
            self.groups.append((name, kind, slice(first, m), w))
            first = m

    def forward(self, obs: torch.Tensor, messages: torch.Tensor | None = None) -> torch.Tensor:
        parts = []
        for name, kind, agents, width in self.groups:
            if kind == "all":
                x = obs
            elif kind == "all_per_agent":  # every agent's net reads the flat M·D rows
                x = obs.flatten(-2).unsqueeze(-2).expand(*obs.shape[:-2], agents.stop - agents.start, -1)
            elif kind == "heard":
                x = torch.cat([obs[..., agents, :], messages[..., agents, :width]], -1)
            else:
                x = obs[..., agents, :]
            parts.append(getattr(self, name)(x))
        return dueling_q(self.value(obs), torch.cat(parts, -2))


class AttentionCritic(nn.Module):
    """A critic in the manner of MAAC (Iqbal & Sha, 2019): one encoder shared by the agents,
    ``e_j = act(W_e [o_j, onehot(j)])``; agent ``m`` attends to the others,
    ``x_m = sum_{j != m} softmax_j(q_m . k_j / sqrt(d)) v_j`` with ``heads`` heads of
    ``d = num_cells / heads`` (``q, k, v`` linear in ``e``); one head MLP shared by the agents reads
    ``[e_m, x_m]`` and gives ``V_m`` and ``A_m(., a)`` (``depth - 1`` hidden layers), combined as
    :func:`dueling_q`. Parameters grow with ``M`` only through the one-hot identity
    (``M · num_cells`` weights). ``obs [*B, M, D] -> [*B, M, A]``."""

    def __init__(self, cfg, D: int, A: int, M: int, *, device):
        super().__init__()
        H, self.heads = cfg.num_cells, cfg.heads
        if H % self.heads:
            raise ValueError(f"method.critic.heads: must divide method.critic.num_cells={H}, got {self.heads}")
        self.encoder = nn.Sequential(nn.Linear(D + M, H, device=device), ACTIVATIONS[cfg.activation]())
        self.qkv = nn.Linear(H, 3 * H, bias=False, device=device)
        self.head = nn.Sequential(trunk(cfg, 2 * H, 1 + A, device=device, depth=cfg.depth - 1), DuelingHead())
        if cfg.init == "xavier":
            xavier_init_(self.encoder)
            xavier_init_(self.qkv)
        self.register_buffer("identity", torch.eye(M, device=device))
        self.register_buffer("others", ~torch.eye(M, dtype=torch.bool, device=device))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        M = obs.shape[-2]
        e = self.encoder(torch.cat([obs, self.identity.expand(*obs.shape[:-2], M, M)], -1))  # [*B, M, H]
        q, k, v = self.qkv(e).unflatten(-1, (3, self.heads, -1)).unbind(-3)  # each [*B, M, heads, d]
        scores = torch.einsum("...mhd,...jhd->...hmj", q, k) / math.sqrt(q.shape[-1])
        weights = scores.masked_fill(~self.others, float("-inf")).softmax(-1)  # over j != m
        x = torch.einsum("...hmj,...jhd->...mhd", weights, v).flatten(-2)  # [*B, M, H]
        return self.head(torch.cat([e, x], -1))


def reads_all(actor: str, n_agents: int) -> list[bool]:
    """Which agents' actors read every agent's observation: all of them for ``commnet`` (Comp2),
    the leader (agent ``M-1``) for ``leader_commnet`` (Proposed), none for ``dnn``; all of them for
    ``leader_broadcast``, whose followers read the leader's message of every observation."""
    if actor in ("commnet", "leader_broadcast"):
        return [True] * n_agents
    if actor == "leader_commnet":
        return [False] * (n_agents - 1) + [True]
    return [False] * n_agents


def message_widths(actor_cfg, n_agents: int) -> list[int]:
    """How many values each agent's actor hears from the others (``method.actor``): a CommNet's
    communication vector (``num_cells``: every Comp2 agent, the Proposed leader), the broadcast
    leader's message (``message_dim``: the Broadcast followers), nothing for a DNN (``0``)."""
    H, actor = actor_cfg.num_cells, actor_cfg.actor
    if actor == "commnet":
        return [H] * n_agents
    if actor in ("leader_commnet", "leader_broadcast"):
        follower = actor_cfg.message_dim if actor == "leader_broadcast" else 0
        return [follower] * (n_agents - 1) + [H]
    return [0] * n_agents


def build_critic_net(cfg, D: int, A: int, M: int, *, device, actor=None) -> nn.Module:
    """The critic of ``cfg`` (the ``method.critic`` node) for ``M`` agents of ``D`` inputs and ``A``
    actions; ``actor`` (the ``method.actor`` node; None: DNN actors) for what ``advantage: actor``
    and ``heard`` read. ``trunk``: ``shared`` is :class:`CentralCritic`;
    ``per_agent`` one centralised MLP per agent; ``joint_action`` :class:`JointActionCritic`;
    ``attention`` :class:`AttentionCritic`; ``dueling`` :class:`DuelingCritic`, whose advantage
    reads ``advantage``: ``own`` (``o_m``), ``all`` (every row, one trunk), ``all_per_agent``
    (every row, one MLP each), ``actor`` (what the actor reads: every row for a CommNet, one trunk;
    the own row for a DNN), ``heard`` (``o_m`` and what the actor heard, :func:`message_widths`;
    for a DNN actor that is ``own``)."""
    if cfg.trunk == "shared":
        return CentralCritic(cfg, D, A, M, device=device)
    if cfg.trunk == "attention":
        return AttentionCritic(cfg, D, A, M, device=device)
    if cfg.trunk == "joint_action":
        return JointActionCritic(cfg, D, A, M, device=device)
    if cfg.trunk == "per_agent":  # one MLP per agent over every row: Q_m(o_1..o_M, .)
        return agent_trunks(cfg, D, A, M, device=device, centralised=True)
    if cfg.advantage == "heard":
        widths = message_widths(actor, M) if actor is not None else [0] * M
        reads = ["heard" if w else "own" for w in widths]
        return DuelingCritic(cfg, D, A, M, device=device, reads=reads, widths=widths)
    if cfg.advantage == "actor":
        reads = ["all" if r else "own" for r in reads_all(actor.actor if actor is not None else "dnn", M)]
    else:
        reads = [cfg.advantage] * M
    return DuelingCritic(cfg, D, A, M, device=device, reads=reads)
