"""``trainer.precision=bf16`` beside ``fp32``, measured side by side in one process: milliseconds
per gradient step, per acting step of the exploring policy (64 worlds) and per greedy step of the
evaluation, for each method; then the world's physics with its state in bfloat16, for speed and
for what it would cost in precision (SINR in dB, the reward, the battery after an episode).

    python scripts/bench.py precision
    python scripts/bench.py precision --methods proposed comp1 --rounds 5 --updates 20

Each method is built twice from the same seed (the same weights, the same replay sample of the
default world); every round times ``--updates`` steps of each build in turn after ``--warmup``
untimed ones, so a change of load hits both alike. The table gives the median over rounds and
the ratio fp32 / bf16 (above 1: bf16 is faster). The tables go between their markers in
docs/benchmarks.md.
"""
from __future__ import annotations

import os
import statistics
import time
from datetime import datetime, timezone
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from uavmarl.benchmarks import common as bench
from uavmarl.benchmarks.critics import build, ms_per_update
from uavmarl.envs import UAVBSEnv
from uavmarl.models.precision import autocast
from uavmarl.schema import CONFIG_DIR

ROOT = Path(__file__).resolve().parents[2]
START, END = "<!-- precision-benchmark:start -->", "<!-- precision-benchmark:end -->"
METHODS = ["proposed", "comp1", "comp2", "ctde_dnn", "proposed_heard"]
PRECISIONS = ("fp32", "bf16")


def ms_per_act(policy, td, n: int) -> float:
    """Milliseconds of one forward of ``policy`` on ``td`` (one step of every world), without gradients."""
    with torch.no_grad():
        tic = time.perf_counter()
        for _ in range(n):
            policy(td.clone())
    return 1000 * (time.perf_counter() - tic) / max(n, 1)


def method_rows(args) -> list[str]:
    """The table of each method's update, acting and evaluation step in both precisions."""
    built = {(m, p): build(m, args.threads, p) for m in args.methods for p in PRECISIONS}
    step = built[args.methods[0], "fp32"][0].env.reset()  # one step of the method's 64 worlds
    parts = {"update": ms_per_update,
             "act": lambda method, sample, n: ms_per_act(method.collect_policy, step, n),
             "evaluate": lambda method, sample, n: ms_per_act(method.eval_policy, step, n)}
    times = {(key, part): [] for key in built for part in parts}
    for method, sample in built.values():
        for timed in parts.values():
            timed(method, sample, args.warmup)
    for r in range(args.rounds):
        for key, (method, sample) in built.items():
            for part, timed in parts.items():
                times[key, part].append(timed(method, sample, args.updates))
        print(f"round {r + 1}/{args.rounds}", flush=True)
    med = {k: statistics.median(v) for k, v in times.items()}
    rows = ["| method | ms per update fp32 | bf16 | fp32 / bf16 | ms per acting step fp32 | bf16 | fp32 / bf16 "
            "| ms per greedy step fp32 | bf16 | fp32 / bf16 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for m in args.methods:
        cells = [f"{med[(m, 'fp32'), part]:.2f} | {med[(m, 'bf16'), part]:.2f} | "
                 f"{med[(m, 'fp32'), part] / med[(m, 'bf16'), part]:.2f}×" for part in parts]
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return rows


def _timed_links(world, state, n: int, precision: str = "fp32") -> tuple[float, dict]:
    """Milliseconds of ``world.links_of(*state)`` (the mean of ``n``) in ``precision``, and its last output."""
    with autocast(precision, "cpu"):
        world.links_of(*state)
        tic = time.perf_counter()
        for _ in range(n):
            out = world.links_of(*state)
    return 1000 * (time.perf_counter() - tic) / n, out


def physics_rows(args) -> list[str]:
    """The world's reward computation (``World.links_of``) on 1,024 worlds' states: in float32,
    under bfloat16 autocast, and with the state stored in bfloat16; and one episode of random
    moves with positions and battery stored in bfloat16 after every step."""
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        cfg = compose("config")
    torch.manual_seed(0)
    world = UAVBSEnv(cfg.env, num_envs=1024, seed=0).world
    state = (world.uav_pos, world.ue_pos, world.ue_service, world.energy, world.uav_active)
    half = (world.uav_pos.bfloat16(), world.ue_pos.bfloat16(), world.ue_service, world.energy.bfloat16(), world.uav_active)
    runs = {"fp32": (state, "fp32"), "autocast": (state, "bf16"), "bf16": (half, "fp32")}
    times, outs = {k: [] for k in runs}, {}
    for _ in range(args.rounds):  # in turn, so that a change of load hits all three alike
        for k, (s, precision) in runs.items():
            ms, outs[k] = _timed_links(world, s, args.updates, precision)
            times[k].append(ms)
    t32, tac, t16 = (statistics.median(times[k]) for k in runs)
    ref, cast, got = (outs[k] for k in runs)
    same = all(torch.equal(ref[k], cast[k]) for k in ref)
    served = (ref["serving"] >= 0) & (got["serving"] >= 0)
    rate_err = ((got["rate"].float() - ref["rate"]).abs()[served] / ref["rate"][served].clamp_min(1e-9)).median()
    reward_err = (got["reward"].float() - ref["reward"]).abs().sum() / ref["reward"].abs().sum()
    changed = (got["serving"] != ref["serving"]).float().mean()
    actions = torch.randint(0, 7, (cfg.env.episode_steps, *world.energy.shape))
    p32, e32 = world.uav_pos[:, : world.M].clone(), world.energy.clone()
    p16, e16 = p32.bfloat16(), e32.bfloat16()
    for a in actions:
        p32, e32 = world.move_agents(p32, e32, a)
        p16, e16 = (x.bfloat16() for x in world.move_agents(p16, e16, a))  # the state kept in bfloat16
    drain = (1 - e32).mean()
    return ["| quantity | fp32 | bf16 | note |", "|---|---|---|---|",
            f"| ms per reward computation, 1,024 worlds, under autocast | {t32:.2f} | {tac:.2f} | fp32 / bf16 = {t32 / tac:.2f}×; "
            f"outputs {'identical' if same else 'NOT identical'}: the physics has no matrix product for autocast to take |",
            f"| ms per reward computation, state stored in bfloat16 | {t32:.2f} | {t16:.2f} | fp32 / bf16 = {t32 / t16:.2f}× |",
            f"| UEs whose serving UAV changes (bfloat16 state) | | {100 * changed:.2f} % | |",
            f"| rate, median relative error (served UEs) | | {100 * rate_err:.2f} % | |",
            f"| reward, relative error of the sum | | {100 * reward_err:.2f} % | |",
            f"| UAV position after one episode, mean error | | {(p16.float() - p32).norm(dim=-1).mean():.1f} m | "
            "bfloat16 resolves 8 m at 1–2 km, 16 m beyond |",
            f"| battery after one episode, mean error relative to the drain | | "
            f"{100 * (e16.float() - e32).abs().mean() / drain:.0f} % | the drain is {drain:.3f} of a charge; "
            "bfloat16 resolves 2⁻⁸ ≈ 0.004 near a full battery |"]


def main(argv: list[str]) -> None:
    args = bench.timing_args(argv, __doc__.splitlines()[0], METHODS, out=ROOT / "docs" / "benchmarks.md",
                             methods_help="method configs", steps_help="timed steps per part per round")
    torch.set_num_threads(args.threads)
    load_before = os.getloadavg()[0]
    rows, physics = method_rows(args), physics_rows(args)
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    section = "\n".join([
        START, "## Half precision", "", f"Command: `{bench.command('precision', argv)}`  ",
        f"Machine: {bench.machine()}; {args.threads} torch thread(s); {when}; 1-minute load average {load_before:.2f} before, "
        f"{os.getloadavg()[0]:.2f} after.  ",
        "An update is one whole gradient step (batch 256: loss forward under autocast, backward, Adam, target update); an "
        "acting step the exploring policy on one step of 64 worlds, a greedy step the evaluation's. "
        f"{args.rounds} rounds of {args.updates} steps, the two precisions in turn. The ratio is the result; the absolute "
        "figures scale with the machine and its load.", "", *rows, "",
        "The world's physics with its state in bfloat16 (positions, battery), against float32, on the same states:", "",
        *physics, END])
    print(section)
    bench.write_section(args.out, START, END, section)
