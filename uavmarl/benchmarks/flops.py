"""Forward FLOPs of the actors, per agent and per method (docs/model.md "Networks", paper Table V).

    python scripts/bench.py flops                       # env defaults: 25 UEs, 4 agents, 3 non-agents
    python scripts/bench.py flops --n-agents 2 --output docs/flops.md

Counts are for one batch element (batch size 1) and use
:class:`torch.utils.flop_counter.FlopCounterMode`, which counts matrix multiplies only, at
2 FLOPs per multiply-add; bias additions, ReLUs and CommNet's mean over the other agents are
not counted. The nets are the real ones from :func:`uavmarl.models.build_actor_net`, built
with ``use_td_params=False`` (the FLOP counter's module tracker crashes on ``TensorDictParams``).

- **DNN**: one agent's MLP on its own observation, ``D -> 64 x depth -> 7``.
- **CommNet**: one agent's CommNet over all ``M`` observations: the encoder ``D -> 64`` and the
  ``depth - 1`` communication layers ``128 -> 64`` run on each of the ``M`` rows, then the head
  ``M*64 -> 7`` once.
- **Broadcast** = 1 CommNet with ``7 + K`` outputs (its logits and its message of ``K`` values) + (M-1)
  DNN on ``D + K`` inputs, checked against the analytic count of those layers.
- **Proposed** = 1 CommNet + (M-1) DNN; **Comp1** = M DNN, each with one more output (the state
  value) where its Q-network is dueling (``method.dueling``); **Comp2** = M CommNet, each measured on
  the method's whole actor (Comp1's whole Q-network) and checked against the per-agent sum.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

import torch
from omegaconf import DictConfig
from torch import nn
from torch.utils.flop_counter import FlopCounterMode

from uavmarl.benchmarks import common as bench
from uavmarl.envs.config import load_env_config
from uavmarl.envs.observation import obs_dim
from uavmarl.envs.world import N_ACTIONS
from uavmarl.evaluation import paper
from uavmarl.models.nets import build_actor_net, build_commnet, build_mlp, build_q_net
from uavmarl.schema import CONFIG_DIR, compose_file

METHOD_DIR = CONFIG_DIR / "method"

#: The paper's Table V (FLOPs), for comparison only.
PAPER_FLOPS = paper.TABLE_V_FLOPS

#: Which method config each table row is built from; the per-agent rows use the method where
#: that net is the only actor.
ROW_METHOD = {"DNN": "comp1", "CommNet": "comp2", "Proposed": "proposed", "Comp1": "comp1", "Comp2": "comp2"}


def load_method_config(name: str, method_dir: Path | str = METHOD_DIR) -> DictConfig:
    """``configs/method/<name>.yaml`` with its Hydra ``defaults`` list merged in (:func:`uavmarl.schema.compose_file`)."""
    return compose_file(Path(method_dir), name)


def count_flops(net: nn.Module, x: torch.Tensor) -> int:
    """Forward FLOPs of ``net(x)`` as counted by ``FlopCounterMode`` (matmuls only)."""
    with torch.no_grad(), FlopCounterMode(display=False) as counter:
        net(x)
    return int(counter.get_total_flops())


def count_params(net: nn.Module) -> int:
    """Number of trainable scalars in ``net``."""
    return sum(p.numel() for p in net.parameters())


def dnn_analytic_flops(n_inputs: int, n_outputs: int, depth: int, num_cells: int) -> int:
    """``2 * sum(in * out)`` over the MLP's dense layers: ``D -> num_cells x depth -> n_outputs``."""
    dims = [n_inputs] + [num_cells] * depth + [n_outputs]
    return 2 * sum(a * b for a, b in zip(dims, dims[1:]))


def commnet_analytic_flops(n_inputs: int, n_outputs: int, n_agents: int, depth: int, num_cells: int) -> int:
    """``2 * sum(rows * in * out)``: encoder ``D -> H`` and ``depth - 1`` layers ``2H -> H`` on each of
    the ``M`` agent rows, then the head ``M*H -> n_outputs`` once."""
    H, M = num_cells, n_agents
    return 2 * (M * n_inputs * H + (depth - 1) * M * 2 * H * H + M * H * n_outputs)


@dataclass
class Row:
    name: str
    flops: int
    params: int
    paper: int | None  # None: not in the paper
    analytic: int | None = None


@dataclass
class FlopReport:
    n_ues: int
    n_agents: int
    n_nonagents: int
    obs_dim: int
    n_actions: int
    depth: int = 0
    num_cells: int = 0
    rows: dict[str, Row] = field(default_factory=dict)

    def ratio(self, num: str, den: str, *, paper: bool = False) -> float:
        get = (lambda r: r.paper) if paper else (lambda r: r.flops)
        return get(self.rows[num]) / get(self.rows[den])


def _obs(n_rows: int, D: int) -> torch.Tensor:
    return torch.zeros(1, n_rows, D)  # batch size 1


def _single(kind: str, actor: DictConfig, D: int, A: int, M: int) -> tuple[nn.Module, torch.Tensor]:
    """One agent's net and its input: a DNN on its own observation or a CommNet over all M."""
    if kind == "dnn":
        return build_mlp(actor, D, A, 1, centralised=False, device="cpu", use_td_params=False), _obs(1, D)
    return build_commnet(actor, D, A, 1, M, device="cpu", use_td_params=False), _obs(M, D)


def _method_net(method: DictConfig, D: int, A: int, M: int) -> nn.Module:
    """The net a method acts with: Comp1's (``iql``) Q-network, dueling where configured; otherwise
    its actor."""
    if method.algorithm == "iql":
        return build_q_net(method.actor, D, A, M, dueling=method.dueling, device="cpu", use_td_params=False)
    return build_actor_net(method.actor, D, A, M, device="cpu", use_td_params=False)


def measure(n_ues: int | None = None, n_agents: int | None = None, n_nonagents: int | None = None,
            method_dir: Path | str = METHOD_DIR) -> FlopReport:
    """Measure every row of the table; raises ``RuntimeError`` if a method's measured total
    differs from its per-agent sum or a per-agent count differs from the analytic one."""
    overrides = {k: v for k, v in dict(n_ues=n_ues, n_agents=n_agents, n_nonagents=n_nonagents).items() if v is not None}
    env = load_env_config(overrides)
    M, D, A = env.n_agents, obs_dim(env), N_ACTIONS
    methods = {m: load_method_config(m, method_dir) for m in ("proposed", "comp1", "comp2")}
    actors = {m: c.actor for m, c in methods.items()}
    sizes = {(a.depth, a.num_cells) for a in actors.values()}
    depth, num_cells = sizes.pop() if len(sizes) == 1 else (0, 0)  # 0: the methods differ
    report = FlopReport(env.n_ues, M, env.n_nonagents, D, A, depth, num_cells)

    def per_agent(kind: str, actor: DictConfig, method: DictConfig | None = None) -> tuple[int, int]:
        if method is not None and actor.actor == "dnn":  # an all-DNN method's own net for one agent (Comp1's Q-network)
            net, x = _method_net(method, D, A, 1), _obs(1, D)
        else:
            net, x = _single(kind, actor, D, A, M)
        return count_flops(net, x), count_params(net)

    for name, kind in (("DNN", "dnn"), ("CommNet", "commnet")):
        actor = actors[ROW_METHOD[name]]
        if actor.actor != kind:
            raise RuntimeError(f"{ROW_METHOD[name]}.yaml's actor is {actor.actor!r}, expected {kind!r}")
        flops, params = per_agent(kind, actor)
        analytic = (dnn_analytic_flops(D, A, actor.depth, actor.num_cells) if kind == "dnn"
                    else commnet_analytic_flops(D, A, M, actor.depth, actor.num_cells))
        if flops != analytic:
            raise RuntimeError(f"{name}: measured {flops} FLOPs, analytic 2*sum(in*out) gives {analytic}")
        report.rows[name] = Row(name, flops, params, PAPER_FLOPS[name], analytic)

    composition = {"leader_commnet": (1, M - 1), "dnn": (0, M), "commnet": (M, 0)}  # (CommNets, DNNs)
    for name in ("Proposed", "Comp1", "Comp2"):
        method = methods[ROW_METHOD[name]]
        actor = method.actor
        net = _method_net(method, D, A, M)
        flops, params = count_flops(net, _obs(M, D)), count_params(net)
        n_comm, n_dnn = composition[actor.actor]
        # per-agent counts with this method's own layer sizes
        sums = [0, 0]
        for count, kind in ((n_comm, "commnet"), (n_dnn, "dnn")):
            if count:
                f, p = per_agent(kind, actor, method)
                sums[0] += count * f
                sums[1] += count * p
        if (flops, params) != tuple(sums):
            raise RuntimeError(f"{name} ({actor.actor}): measured {flops} FLOPs / {params} params, but "
                               f"{n_comm} CommNet + {n_dnn} DNN sum to {sums[0]} / {sums[1]}")
        report.rows[name] = Row(name, flops, params, PAPER_FLOPS[name])

    # Broadcast: the leader's CommNet gives A + K outputs (logits and its message), each follower's DNN reads D + K
    broadcast = load_method_config("broadcast", method_dir).actor
    net = build_actor_net(broadcast, D, A, M, device="cpu", use_td_params=False)
    flops, params, K = count_flops(net, _obs(M, D)), count_params(net), broadcast.message_dim
    analytic = (commnet_analytic_flops(D, A + K, M, broadcast.depth, broadcast.num_cells)
                + (M - 1) * dnn_analytic_flops(D + K, A, broadcast.depth, broadcast.num_cells))
    if flops != analytic:
        raise RuntimeError(f"Broadcast: measured {flops} FLOPs, analytic 2*sum(in*out) gives {analytic}")
    report.rows["Broadcast"] = Row("Broadcast", flops, params, None, analytic)
    return report


def _message_dim(method_dir: Path | str = METHOD_DIR) -> int:
    return int(load_method_config("broadcast", method_dir).actor.message_dim)


def format_table(report: FlopReport) -> str:
    """The measured table and the two ratios, as Markdown."""
    lines = ["| Net / method | Our FLOPs | Our parameters | Analytic 2·Σ in·out | Paper Table V |",
             "|---|---:|---:|---:|---:|"]
    for r in report.rows.values():
        analytic = f"{r.analytic:,}" if r.analytic is not None else "—"
        paper = f"{r.paper:,}" if r.paper is not None else "—"
        lines.append(f"| {r.name} | {r.flops:,} | {r.params:,} | {analytic} | {paper} |")
    lines += ["", "| Ratio | Ours | Paper |", "|---|---:|---:|"]
    for num, den in (("Proposed", "Comp1"), ("Comp2", "Proposed")):
        ours, paper = report.ratio(num, den), report.ratio(num, den, paper=True)
        lines.append(f"| {num} / {den} | {ours:.3f} (+{100 * (ours - 1):.1f}%) | {paper:.3f} (+{100 * (paper - 1):.1f}%) |")
    return "\n".join(lines)


def render_doc(report: FlopReport, command: str) -> str:
    """``docs/flops.md``: the table, how it was produced and why it differs from the paper."""
    M, D, A, L, H = report.n_agents, report.obs_dim, report.n_actions, report.depth, report.num_cells
    dnn, comm = report.rows["DNN"], report.rows["CommNet"]
    if not L:
        raise ValueError("the method configs use different actor sizes; docs/flops.md assumes one size")
    mlp = " → ".join(map(str, [D] + [H] * L + [A]))
    return f"""# Forward FLOPs of the actors (paper Table V)

Produced by

    {command}

(`scripts/bench.py flops`, logic in `uavmarl/benchmarks/flops.py`). Settings: M = {M} agents,
K = {report.n_nonagents} non-agent UAVs, N = {report.n_ues} UEs, so one agent's observation has
D = {D} features (`uavmarl.envs.observation.obs_dim`; with the default offset and time
features that is 3 + 1 + (M + K − 1)·5 + N·6 + 1); {A} actions. Network sizes from
`configs/method/*.yaml` (`actor`: depth {L}, {H} units, ReLU). Parameter counts include biases.

Counts are forward FLOPs for **one batch element** (batch size 1), measured with
`torch.utils.flop_counter.FlopCounterMode(display=False)` on the actual nets built by
`uavmarl.models.build_actor_net` (`use_td_params=False`). FlopCounterMode counts **matrix
multiplies only, at 2 FLOPs per multiply-add**; bias additions, ReLUs and the CommNet's mean over
the other agents are not counted.

- **DNN**: one agent's MLP on its own observation, {mlp} ({L + 1} dense layers).
- **CommNet**: one agent's CommNet over all {M} observations: encoder {D} → {H} and {L - 1}
  communication layers {2 * H} → {H} applied to each of the {M} agent rows, then the head
  {M}·{H} → {A} once ({L + 1} dense layers).
- **Proposed** = 1 CommNet + {M - 1} DNN, **Comp1** = {M} DNN, **Comp2** = {M} CommNet. These rows are
  measured on each method's whole actor (`leader_commnet`, `dnn`, `commnet`; for Comp1 the whole
  Q-network, whose dueling form (`method.dueling`, the default) gives each DNN one more output,
  the state value, so 2·{H} more FLOPs per agent than the DNN row), and the script
  checks that they equal the per-agent sums, and that the DNN and CommNet counts equal the
  analytic 2·Σ (rows·in·out) over their dense layers; it raises otherwise.
- **Broadcast** (`configs/method/broadcast.yaml`, not in the paper): Proposed whose leader also
  sends a message of K = {_message_dim()} values to every follower, so its CommNet's head
  has {A} + K outputs and each follower's DNN {D} + K inputs; checked against the analytic count.

{format_table(report)}

The percentages are (ratio − 1)·100, the way the paper's text reads its Table V: "249.5% more
than Comp1, 214.2% less than Comp2" (the latter meaning Comp2 needs 214.2% more than Proposed).

{_why_different(D, dnn, comm)}"""


def _why_different(D: int, dnn, comm) -> str:
    """The section of docs/flops.md on why its counts differ from the paper's."""
    return f"""## Why the numbers differ from the paper

- The paper does not give its observation size or exactly how it counts FLOPs. Its DNN value,
  38,457, is odd, so it is not a 2-per-multiply-add matmul count like ours. It does equal a
  (2·in − 1)·out count (in multiplies and in − 1 additions per output, no bias) for an MLP
  40 → 64 ×5 → 7, the only input size that fits the paper's 6 dense layers of 64 units under
  that rule. That suggests a 40-feature observation, far smaller than our D = {D}, but it is an
  inference from one number, not something the paper states.
- The paper's CommNet is about {PAPER_FLOPS['CommNet'] / PAPER_FLOPS['DNN']:.1f}× its DNN; ours is
  {comm.flops / dnn.flops:.2f}×. A small search over simple CommNet layouts under the same rule
  (D = 40, 64 units, 1–8 agents, 0–11 communication layers on [h, c] or on h and c separately,
  concatenated or per-row head) found none that gives 422,201, so the paper's CommNet is
  larger than, or counted differently from, the one docs/model.md "Networks" describes (encoder +
  4 communication layers + head, 64 units), in a way the paper does not specify.
- The method rows follow the same composition in both cases (the paper's Proposed, Comp1 and
  Comp2 equal CommNet + 3·DNN, 4·DNN and 4·CommNet exactly), so the ordering
  Comp1 < Proposed < Comp2 holds in both. The ratios are smaller here because our CommNet costs
  less relative to our DNN.
"""


def main(argv: list[str]) -> None:
    env = load_env_config()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-ues", type=int, default=env.n_ues)
    parser.add_argument("--n-agents", type=int, default=env.n_agents)
    parser.add_argument("--n-nonagents", type=int, default=env.n_nonagents)
    parser.add_argument("--output", type=Path, default=None, help="also write the Markdown report here (e.g. docs/flops.md)")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    report = measure(args.n_ues, args.n_agents, args.n_nonagents)
    print(f"M={report.n_agents} K={report.n_nonagents} N={report.n_ues} obs_dim={report.obs_dim} "
          f"(forward FLOPs, batch size 1, matmuls only at 2 per multiply-add; paper column: the paper's own setting)")
    print(format_table(report))
    if args.output is not None:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(render_doc(report, bench.command("flops", argv)))
        print(f"wrote {args.output}")

