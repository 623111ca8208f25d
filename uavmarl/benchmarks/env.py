"""Environment throughput: env steps/s and agent steps/s of ``UAVBSEnv`` per batch size.

    python scripts/bench.py env                                  # E = 1, 64, 1024, 4096 on the CPU
    python scripts/bench.py env --num-threads 1 2 --repeats 7
    python scripts/bench.py env --device cuda --num-envs 1 1024 16384
    python scripts/bench.py env --baseline-src /tmp/base --baseline-label 2c84e00   # before/after

``--baseline-src`` is another checkout of the project (e.g. ``git archive <commit> | tar -x -C
/tmp/base``): each measurement is repeated with that tree's ``uavmarl`` first on the path,
right after the current one, and the table gets its rate and the speed-up.

For each ``E`` (each in its own process, so peak memory is per ``E``): build the env with the
default config, draw uniform random actions on the env's device beforehand, run one episode
of warm-up, then time ``--repeats`` loops of whole episodes through
``env.step_and_maybe_reset`` -- the public TorchRL path a collector uses (``env.step``, then
``step_mdp`` and a reset of the finished worlds) -- and report the median. On CUDA the loop
is synchronised before the clock is read. Peak memory is the process's peak RSS
(``resource.getrusage``) and, on CUDA, ``torch.cuda.max_memory_allocated``.

The table is written between markers into ``docs/benchmarks.md`` (other sections are kept).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
START, END = "<!-- env-benchmark:start -->", "<!-- env-benchmark:end -->"
TARGET_RATE, TARGET_E, TARGET_RATIO = 100_000, 4096, 100


def measure(num_envs: int, device: str, threads: int, repeats: int, min_seconds: float, seed: int) -> dict:
    """Time ``num_envs`` worlds in this process; returns rates, per-step time and peak memory."""
    import torch

    from uavmarl.envs import UAVBSEnv

    torch.set_num_threads(threads)
    env = UAVBSEnv(num_envs=num_envs, device=device, seed=seed)
    dev = env.device
    cuda = dev.type == "cuda"
    sync = torch.cuda.synchronize if cuda else (lambda: None)
    T, M = env.cfg.episode_steps, env.n_agents
    gen = torch.Generator(device=dev).manual_seed(seed)

    def draw(steps: int) -> torch.Tensor:
        return torch.randint(0, 7, (steps, num_envs, M), device=dev, generator=gen)

    def run(td, actions):
        for a in actions:
            td.set(("agents", "action"), a)
            _, td = env.step_and_maybe_reset(td)
        return td

    td = env.reset()
    sync()
    t0 = time.perf_counter()
    td = run(td, draw(T))  # warm-up: one episode, which also sizes the timed loops
    sync()
    episodes = max(1, math.ceil(min_seconds / max(time.perf_counter() - t0, 1e-9)))
    steps = episodes * T
    actions = draw(steps * repeats).view(repeats, steps, num_envs, M)
    if cuda:
        torch.cuda.reset_peak_memory_stats(dev)
    times = []
    for r in range(repeats):
        sync()
        t0 = time.perf_counter()
        td = run(td, actions[r])
        sync()
        times.append(time.perf_counter() - t0)
    sec = statistics.median(times)
    return dict(
        num_envs=num_envs, threads=threads, steps=steps, repeats=repeats,
        env_steps_per_s=num_envs * steps / sec, agent_steps_per_s=num_envs * M * steps / sec,
        ms_per_step=sec / steps * 1e3, spread=(max(times) - min(times)) / sec,
        peak_rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,  # KiB on Linux
        peak_cuda_mib=torch.cuda.max_memory_allocated(dev) / 2**20 if cuda else None,
        device=str(dev), device_name=torch.cuda.get_device_name(dev) if cuda else platform.processor(),
        n_ues=env.cfg.n_ues, n_agents=M, n_nonagents=env.cfg.n_nonagents, overlap_rows=env.cfg.overlap_raster_rows,
    )


def section(args: argparse.Namespace, results: list[dict], load: tuple[float, float]) -> str:
    from uavmarl.benchmarks import common as bench

    cuda = results[0]["peak_cuda_mib"] is not None
    base = args.baseline_label or (args.baseline_src and Path(args.baseline_src).name)
    head = ("| torch threads | E | env steps/s | agent steps/s | ms / env.step | peak RSS (MiB) |"
            + (" peak CUDA (MiB) |" if cuda else "") + (f" env steps/s, {base} | speed-up |" if base else ""))
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in results:
        row = (f"| {r['threads']} | {r['num_envs']} | {r['env_steps_per_s']:,.0f} | {r['agent_steps_per_s']:,.0f} | "
               f"{r['ms_per_step']:.3f} | {r['peak_rss_mib']:,.0f} |")
        row += f" {r['peak_cuda_mib']:,.1f} |" if cuda else ""
        if base:
            b = r["baseline"]["env_steps_per_s"]
            row += f" {b:,.0f} | {r['env_steps_per_s'] / b:.1f}× |"
        lines.append(row)
    verdicts = []
    for threads in args.num_threads:
        rate = {r["num_envs"]: r["env_steps_per_s"] for r in results if r["threads"] == threads}
        if TARGET_E in rate:
            ok = rate[TARGET_E] >= TARGET_RATE
            verdicts.append(f"- {threads} thread(s): E = {TARGET_E} runs {rate[TARGET_E]:,.0f} env steps/s, target "
                            f"≥ {TARGET_RATE:,}: **{'met' if ok else 'not met'}**.")
        if TARGET_E in rate and 1 in rate:
            ratio = rate[TARGET_E] / rate[1]
            verdicts.append(f"- {threads} thread(s): E = {TARGET_E} / E = 1 throughput ratio = {ratio:.0f}×, target "
                            f"≥ {TARGET_RATIO}×: **{'met' if ratio >= TARGET_RATIO else 'not met'}**.")
    argv = ["<the note below>" if a == args.note else a for a in args.argv] if args.note else args.argv  # the note in full below
    cmd = bench.command("env", argv)
    spread = max(r["spread"] for r in results)
    dev = results[0]["device"]
    machine = (f"{results[0]['device_name']} ({dev}), " if dev.startswith("cuda") else "") + bench.machine()
    return "\n".join([
        START, "## Environment throughput", "",
        f"Command: `{cmd}`  ",
        f"Machine: {machine}  ",
        f"Date: {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}; 1-minute load average {load[0]:.2f} before, "
        f"{load[1]:.2f} after (the benchmark itself keeps one or two cores busy).",
        "",
        f"Default config (`configs/env/pomdp.yaml`: N = {results[0]['n_ues']} UEs, M = {results[0]['n_agents']} agents, "
        f"K = {results[0]['n_nonagents']} non-agents, {results[0]['overlap_rows']} overlap raster rows).",
        "Uniform random actions drawn on the device beforehand; one warm-up episode; then the median of "
        f"{results[0]['repeats']} timed runs of whole 40-step episodes through `env.step_and_maybe_reset` (the TorchRL "
        "collector path: `env.step`, `step_mdp` and the reset of finished worlds, so the reset every 40 steps is included). "
        "Agent steps = env steps × M. Each E runs in its own process; peak RSS is that process's peak "
        f"(Python, torch and the env together). Largest spread (max − min) / median over the repeats: {spread:.0%}.",
        *([f"Before/after: the last two columns re-run each measurement right after it with the `uavmarl` of "
           f"`{args.baseline_src}` ({base}) first on the Python path, with that tree's own default config "
           f"({results[0]['baseline']['overlap_rows']} overlap raster rows)."] if base else []),
        *([f"\n{args.note}"] if args.note else []),
        "", *lines, "", *verdicts, END,
    ])


def main(argv: list[str]) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--num-envs", type=int, nargs="+", default=[1, 64, 1024, 4096])
    p.add_argument("--device", default="cpu", help="cpu | cuda | cuda:N")
    p.add_argument("--num-threads", type=threads_arg, nargs="+", default=["auto"],
                   help="torch intra-op threads, or auto (as trainer.num_threads: usable cores, 1 when the load "
                        "says they are taken); several values give one block of rows each")
    p.add_argument("--repeats", type=int, default=5, help="timed runs per E; the median is reported")
    p.add_argument("--min-seconds", type=float, default=1.0, help="minimum length of one timed run (whole episodes)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--note", default="", help="a sentence added to the doc section (e.g. how loaded the machine was)")
    p.add_argument("--baseline-src", default=None, help="another checkout of the project to measure right after each row")
    p.add_argument("--baseline-label", default=None, help="its name in the table (e.g. a commit id)")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    p.add_argument("--no-write", action="store_true", help="print the table only")
    p.add_argument("--worker", type=json.loads, help=argparse.SUPPRESS)  # internal: one measurement, JSON out
    args = p.parse_args(argv)
    args.argv = list(argv)
    if args.worker is not None:
        print("RESULT", json.dumps(measure(**args.worker)))
        return
    from uavmarl.benchmarks import common as bench  # here: a --baseline-src worker's uavmarl may predate these
    from uavmarl.training.threads import resolve_num_threads

    load_before = os.getloadavg()[0]
    args.num_threads = [resolve_num_threads(v, jobs=1) for v in args.num_threads]  # "auto" -> an int, once
    results = []
    for threads in args.num_threads:
        for num_envs in args.num_envs:
            job = dict(num_envs=num_envs, device=args.device, threads=threads, repeats=args.repeats,
                       min_seconds=args.min_seconds, seed=args.seed)
            r = run_worker(job)
            if args.baseline_src:
                r["baseline"] = run_worker(job, src=args.baseline_src)
            results.append(r)
            print(f"threads {threads:2d}  E {num_envs:6d}: {r['env_steps_per_s']:12,.0f} env steps/s  "
                  f"{r['agent_steps_per_s']:12,.0f} agent steps/s  {r['ms_per_step']:8.3f} ms/step  "
                  f"peak RSS {r['peak_rss_mib']:7,.0f} MiB" + (f"  CUDA {r['peak_cuda_mib']:,.1f} MiB" if r["peak_cuda_mib"] is not None else "")
                  + (f"  | baseline {r['baseline']['env_steps_per_s']:12,.0f} env steps/s" if "baseline" in r else ""),
                  flush=True)
    text = section(args, results, (load_before, os.getloadavg()[0]))
    if args.no_write:
        print(text)
    else:
        bench.write_section(args.out, START, END, text)
        print(f"wrote {args.out}")


def run_worker(job: dict, src: str | None = None) -> dict:
    """One measurement in a fresh process; ``src`` puts another checkout's ``uavmarl`` first on the path."""
    from uavmarl.benchmarks import common as bench

    proc = bench.start_python([str(Path(__file__).resolve()), "--worker", json.dumps(job)], None if src is None else Path(src))
    return json.loads(bench.result_of(proc, f"E = {job['num_envs']}" + (f" in {src}" if src else "")))


def threads_arg(text: str) -> int | str:
    return text if text == "auto" else int(text)


if __name__ == "__main__":  # a worker: python uavmarl/benchmarks/env.py --worker JSON
    main(sys.argv[1:])
