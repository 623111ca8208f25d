"""Cost of each critic of ``method.critic`` beside the own-row critic, measured side by side in one
process: parameters (one critic; the loss keeps two and a target copy of each), forward FLOPs
for one sample (``torch.utils.flop_counter``'s registry: matrix multiplies only, 2 per multiply-add) and the
milliseconds of one whole gradient step of the method (loss forward, backward, Adam, target
update) on a replay sample of ``trainer.batch_size`` transitions of the default world.

    python scripts/bench.py critics                          # the methods of METHODS
    python scripts/bench.py critics --methods ctde_dnn ctde_dnn_attention --updates 40 --rounds 5

Every round times ``--updates`` steps of each method in turn, after ``--warmup`` untimed ones, so
that a change of load hits them alike; the table gives the median over rounds and the ratio to
the first method. The table goes between its markers in docs/benchmarks.md.
"""
from __future__ import annotations

import os
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils.flop_counter import flop_registry

from uavmarl.benchmarks import common as bench
from uavmarl.envs import UAVBSEnv
from uavmarl.methods import build_method, expand_done_to_agents
from uavmarl.schema import CONFIG_DIR

ROOT = Path(__file__).resolve().parents[2]
START, END = "<!-- critics-benchmark:start -->", "<!-- critics-benchmark:end -->"
METHODS = ["ctde_dnn", "ctde_dnn_all", "ctde_dnn_all_per_agent", "ctde_dnn_attention", "ctde_dnn_all_norm", "ctde_dnn_norm",
           "proposed", "proposed_heard", "broadcast_heard", "comp2_heard", "proposed_crossq"]


def build(name: str, threads: int, precision: str = "fp32"):
    """The method ``name`` on the default world in ``precision``, and a replay sample of ``batch_size``
    real transitions (uniform random actions, two episodes of 64 worlds); the same for every precision."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        cfg = compose("config", overrides=[f"method={name}", f"trainer.num_threads={threads}"])
    torch.manual_seed(0)
    env = UAVBSEnv(cfg.env, num_envs=cfg.num_envs, seed=0)
    method = build_method(cfg.method, env, total_frames=10**6, episodes_per_batch=cfg.num_envs,
                          updates_per_batch=cfg.trainer.updates_per_batch, precision=precision)
    batch = expand_done_to_agents(env.rollout(2 * env.cfg.episode_steps, break_when_any_done=False))
    pool = method.transitions(batch)
    sample = pool[torch.randperm(pool.shape[0])[: cfg.trainer.batch_size]]
    return method, sample


class MatmulFlops(TorchDispatchMode):
    """``FlopCounterMode``'s count (its registry of matrix multiplies) without its module tracker,
    which cannot walk modules whose parameters are a ``TensorDictParams``: ``total`` FLOPs."""

    def __init__(self):
        super().__init__()
        self.total = 0

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        out = func(*args, **kwargs)
        count = flop_registry.get(func._overloadpacket)
        if count is not None:
            self.total += int(count(*args, **kwargs, out_val=out))
        return out


def critic_cost(method, sample) -> tuple[int, int]:
    """``(parameters, forward FLOPs for one sample)`` of one of the method's critics."""
    critic = method.loss.qvalue_network
    twins = method.loss.qvalue_network_params
    params = twins.data[0]  # the first of the twin critics
    # learned parameters only: batch renormalisation's running statistics are buffers
    n_params = sum(p.numel() for p in twins.values(True, True) if isinstance(p, torch.nn.Parameter)) // twins.shape[0]
    one = sample[:1].clone()
    if getattr(method, "hears", False):  # the heard critic reads what each actor hears
        method.add_messages(one)
    with torch.no_grad(), params.to_module(critic), MatmulFlops() as counter:
        critic(one.select(*critic.in_keys))
    return n_params, counter.total


def ms_per_update(method, sample, n: int) -> float:
    tic = time.perf_counter()
    for _ in range(n):
        method.update(sample.clone())
    return 1000 * (time.perf_counter() - tic) / max(n, 1)


def main(argv: list[str]) -> None:
    args = bench.timing_args(argv, __doc__.splitlines()[0], METHODS, out=ROOT / "docs" / "benchmarks.md",
                             methods_help="method configs; the first is the reference", steps_help="timed gradient steps per method per round")
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()[0]
    built = {m: build(m, args.threads) for m in args.methods}
    cost = {m: critic_cost(*built[m]) for m in args.methods}
    for method, sample in built.values():
        ms_per_update(method, sample, args.warmup)
    times = {m: [] for m in args.methods}
    for r in range(args.rounds):
        for m in args.methods:
            times[m].append(ms_per_update(*built[m], args.updates))
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{m} {times[m][-1]:.1f} ms" for m in args.methods), flush=True)
    ref = args.methods[0]
    med = {m: statistics.median(times[m]) for m in args.methods}
    rows = ["| method | critic (`method.critic`) | parameters (one critic) | forward FLOPs (one sample) | ms per update (median) | vs "
            f"{ref} |", "|---|---|---|---|---|---|"]
    for m in args.methods:
        c = built[m][0].cfg.critic
        form = f"{c.trunk}" + (f", advantage {c.advantage}" if c.trunk == "dueling" else "") + \
            (", layer norm" if c.layer_norm else "") + (", residual" if c.residual else "") + \
            (", batch renorm" if c.batch_renorm else "") + (", CrossQ (no target critics)" if built[m][0].cfg.crossq else "")
        rows.append(f"| {m} | {form} | {cost[m][0]:,} | {cost[m][1]:,} | {med[m]:.1f} | {med[m] / med[ref]:.2f}× |")
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    section = "\n".join([
        START, "## Cost of the critics", "", f"Command: `{bench.command('critics', argv)}`  ",
        f"Machine: {bench.machine()}; {args.threads} torch thread(s); {when}; 1-minute load average {load_before:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after.  ",
        f"One gradient step of the method (batch {built[ref][1].shape[0]}, its twin critics, target and actor) per update; "
        f"{args.rounds} rounds of {args.updates} steps each, the methods in turn. The ratio is the result; the absolute "
        "figures scale with the machine and its load.", "", *rows, END])
    print(section)
    bench.write_section(args.out, START, END, section)
