"""Training cost per method, side by side with an earlier commit in the same run on the same
machine: throughput (this tree eager and compiled; and the projected wall time of a
``trainer=paper`` run), or, with ``--to-quality``, the wall time until the greedy return on the
validation worlds first reaches each target.

    python scripts/bench.py train --methods proposed --baseline-src /tmp/uavmarl-296353a
    python scripts/bench.py train --methods proposed comp1 comp2 --repeats 3 trainer.updates_per_batch=32
    python scripts/bench.py train --methods proposed comp1 --repeats 2 --threads 1 --variant bf16 trainer.precision=bf16
    python scripts/bench.py train --to-quality 950 1000 --methods proposed --baseline-src /tmp/main --parallel --threads 1
    python scripts/bench.py train --to-quality 950 1000 --methods proposed --variant eps02 method.eps_anneal_fraction=0.2
    python scripts/bench.py train --to-quality 950 1000 --methods proposed --seeds 100 101 --parallel --threads 1 \
        --variant nstep3 method.n_step=3 --variant per trainer.priority_alpha=0.6

Time to quality: each variant trains the whole run its overrides give (the quick defaults unless
told otherwise) in a fresh process; every greedy evaluation of the run (each ``eval_every``
iterations, and the final one) is made on the validation worlds (``trainer.final_eval_envs``
worlds of ``final_eval_seed``, rebuilt for each, so always the same worlds), and the clock is the
run's wall time with those evaluations taken out. ``--parallel`` runs a repeat's variants at
once (equal load for all; give ``--threads 1`` on 2 cores). ``--variant LABEL OVERRIDE...`` adds
this tree with more overrides as another variant (repeatable), so that two settings are timed side
by side; the overrides of every variant come before the first ``--variant``; ``--seeds S...`` makes one
repeat per seed (each variant with ``seed=S``). The table goes between its own markers.

Each measurement is a fresh process that trains one method for ``--iterations`` iterations after
a warm-up iteration (updates on from the first; compilation happens there) and reports the
median ``time/fps`` of the timed iterations: env steps per second of collection and gradient
steps together. The variants alternate within each repeat, so a change of load hits them alike;
the table gives the median over repeats and the ratio to the first variant. The baseline tree
is a plain checkout of another commit (``git archive <commit> | tar -x -C DIR``) run with its own
defaults and the same ``updates_per_batch``, ``batch_size``, ``num_envs`` and threads.
The table is written between markers into docs/benchmarks.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
from datetime import datetime, timezone
from pathlib import Path

from uavmarl.benchmarks import common as bench

ROOT = Path(__file__).resolve().parents[2]
START, END = "<!-- train-benchmark:start -->", "<!-- train-benchmark:end -->"
Q_START, Q_END = "<!-- quality-benchmark:start -->", "<!-- quality-benchmark:end -->"
S_START, S_END = "<!-- scaling-benchmark:start -->", "<!-- scaling-benchmark:end -->"
# run inside the measured tree: its own package, its own configs; argv: tree, method, [...], overrides (JSON)
PRELUDE = r"""
import json, sys, tempfile, time
from pathlib import Path
tree, method, overrides = sys.argv[1], sys.argv[2], json.loads(sys.argv[-1])
sys.path.insert(0, tree)
from hydra import compose, initialize_config_dir
from uavmarl.envs import UAVBSEnv
from uavmarl.training import train
def composed(*extra):
    with initialize_config_dir(config_dir=str(Path(tree) / "configs"), version_base=None):
        return compose("config", overrides=[f"method={method}", "trainer.progress=false", *extra, *overrides])
"""
# throughput: the world alone, then --iterations of training after a warm-up one
CHILD = PRELUDE + r"""
import csv, resource, statistics
import torch
iterations = int(sys.argv[3])
cfg = composed("trainer.eval_every=0", "trainer.warmup_episodes=0")
cfg.trainer.episodes = cfg.num_envs * (iterations + 1)
cfg.trainer.checkpoint_every = iterations + 1
env = UAVBSEnv(cfg.env, num_envs=cfg.num_envs, seed=0)  # the world alone: random actions, one episode of
T = env.cfg.episode_steps                                 # warm-up, then three timed
actions = torch.randint(0, 7, (4 * T, cfg.num_envs, env.n_agents))
td = env.reset()
for i, a in enumerate(actions):
    if i == T:
        tic = time.perf_counter()
    _, td = env.step_and_maybe_reset(td.set(env.action_key, a))
env_sps = 3 * T * cfg.num_envs / (time.perf_counter() - tic)
with tempfile.TemporaryDirectory() as tmp:
    train(cfg, Path(tmp))
    rows = list(csv.reader(open(Path(tmp) / "metrics.csv")))[1:]
fps = [float(v) for s, n, v in rows if n == "time/fps" and int(s) > cfg.num_envs]
print("RESULT", json.dumps({"fps": statistics.median(fps), "steps": T, "env_sps": env_sps,
                            "obs_dim": env.observation_spec["agents", "observation"].shape[-1],
                            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


# the same run with its evaluations on the validation worlds, timed without them
QUALITY_CHILD = PRELUDE + r"""
import uavmarl.training.loop as loop
cfg = composed()
t, real, points, spent = cfg.trainer, loop.evaluate, [], [0.0]
start = time.perf_counter()
def on_validation_worlds(method, env):
    tic = time.perf_counter()
    out = real(method, UAVBSEnv(cfg.env, num_envs=t.final_eval_envs, device=env.device, seed=t.final_eval_seed))
    spent[0] += time.perf_counter() - tic
    points.append((time.perf_counter() - start - spent[0], out["return"]))
    return out
loop.evaluate = on_validation_worlds
with tempfile.TemporaryDirectory() as tmp:
    train(cfg, Path(tmp))
print("RESULT", json.dumps({"points": points, "wall_s": time.perf_counter() - start - spent[0]}))
"""


def measure(tree: Path, method: str, iterations: int, overrides: list[str]) -> dict:
    """Median training frames/s of one fresh training process in ``tree``."""
    proc = bench.start_python(["-c", CHILD, str(tree), method, str(iterations), json.dumps(overrides)], tree)
    return json.loads(bench.result_of(proc, f"{method} in {tree}"))


def start_quality(tree: Path, method: str, overrides: list[str]) -> subprocess.Popen:
    return bench.start_python(["-c", QUALITY_CHILD, str(tree), method, json.dumps(overrides)], tree)


def finish(proc: subprocess.Popen, what: str) -> dict:
    return json.loads(bench.result_of(proc, what))


def first_reach(points: list, target: float) -> float | None:
    """Training wall seconds at the first evaluation whose return is at least ``target``."""
    return next((s for s, r in points if r >= target), None)


def return_at(run: dict, seconds: float) -> float:
    """The last validation return logged at or before ``seconds`` of training wall time (NaN if none)."""
    return next((v for t, v in reversed(run["points"]) if t <= seconds), math.nan)


def quality(args, variants: list) -> tuple[list[str], list[str]]:
    """The time-to-quality table: (header, rows)."""
    rows = []
    for method in args.methods:
        got = {label: [] for label, _, _ in variants}
        for seed in args.seeds or [None] * args.repeats:  # --seeds: one repeat per seed
            batch = [(label, tree, ov if seed is None else [*ov, f"seed={seed}"]) for label, tree, ov in variants]
            if args.parallel:
                procs = [(label, start_quality(tree, method, ov)) for label, tree, ov in batch]
                results = [(label, finish(proc, f"{method} {label}")) for label, proc in procs]
            else:
                results = [(label, finish(start_quality(tree, method, ov), f"{method} {label}")) for label, tree, ov in batch]
            seed_wall = results[0][1]["wall_s"]  # this seed's first variant: the paired equal-wall-time point
            for label, r in results:
                got[label].append(r)
                reach = ", ".join(f"{q:g}: {first_reach(r['points'], q) or float('nan'):.0f} s" for q in args.to_quality)
                print(f"{method} {label}: final {r['points'][-1][1]:.0f}, at {seed_wall:.0f} s {return_at(r, seed_wall):.0f}, "
                      f"whole run {r['wall_s']:.0f} s; {reach}", flush=True)
        first = variants[0][0]
        base_wall = statistics.median(r["wall_s"] for r in got[first])
        for label, _, _ in variants:
            rs = got[label]
            cells = []
            for q in args.to_quality:
                times = [first_reach(r["points"], q) for r in rs]
                reached = [x for x in times if x is not None]
                cells.append(f"{statistics.median(reached) / 60:.1f} min ({len(reached)}/{len(rs)})" if reached else f"not reached (0/{len(rs)})")
            wall = statistics.median(r["wall_s"] for r in rs)
            final = statistics.median(r["points"][-1][1] for r in rs)
            # equal wall time: each run's last validation return within the first variant's median whole run
            equal = statistics.median(return_at(r, base_wall) for r in rs)
            rows.append(f"| {method} | {label} | {final:.0f} | {equal:.0f} | " + " | ".join(cells)
                        + f" | {wall / 60:.1f} min | {wall / base_wall:.2f}x |")
    head = ["| method | variant | final validation return (median) | validation return at the first variant's whole run (median) | "
            + " | ".join(f"wall time to {q:g} (runs reaching it)" for q in args.to_quality)
            + " | whole run | vs first variant |", "|---|---|---|---|" + "---|" * len(args.to_quality) + "---|---|"]
    return head, rows


def scaling(args) -> tuple[list[str], list[str]]:
    """The cost table over ``--agents`` x ``--ues`` (this tree, the first method): (header, rows),
    with each doubling's factor on the training frame rate (geometric mean over the other axis)."""
    method, got = args.methods[0], {}
    for m in args.agents:
        for n in args.ues:
            r = measure(ROOT, method, args.iterations, [f"trainer.num_threads={args.threads}", f"env.n_agents={m}",
                                                        f"env.n_ues={n}", *args.overrides])
            got[m, n] = r
            print(f"M={m} N={n}: env {r['env_sps']:,.0f} steps/s, training {r['fps']:,.0f} frames/s, "
                  f"peak {r['peak_rss_mb']:,.0f} MB", flush=True)
    rows = [f"| {m} | {n} | {got[m, n]['obs_dim']} | {got[m, n]['env_sps']:,.0f} | {got[m, n]['fps']:,.0f} | "
            f"{got[m, n]['peak_rss_mb']:,.0f} MB |" for m in args.agents for n in args.ues]

    def per_doubling(pairs, key: str) -> str:
        ratios = [got[a][key] / got[b][key] for a, b in pairs]
        return f"{statistics.geometric_mean(ratios):.2f}x slower" if ratios else "n/a"

    m_pairs = [((m, n), (2 * m, n)) for m in args.agents for n in args.ues if (2 * m, n) in got]
    n_pairs = [((m, n), (m, 2 * n)) for m in args.agents for n in args.ues if (m, 2 * n) in got]
    for axis, pairs in (("M", m_pairs), ("N", n_pairs)):
        more_memory = statistics.geometric_mean([got[b]["peak_rss_mb"] / got[a]["peak_rss_mb"] for a, b in pairs]) if pairs else math.nan
        rows.append(f"| each doubling of {axis} | | | {per_doubling(pairs, 'env_sps')} | {per_doubling(pairs, 'fps')} | {more_memory:.2f}x |")
    head = [f"| M (agents) | N (UEs) | observation per agent | env steps/s (E = {args.num_envs}, random actions) "
            f"| training frames/s ({method}) | peak memory (RSS) |", "|---|---|---|---|---|---|"]
    return head, rows


def _parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--methods", nargs="+", default=["proposed", "comp1", "comp2", "random"])
    p.add_argument("--iterations", type=int, default=4, help="timed iterations per measurement")
    p.add_argument("--repeats", type=int, default=1, help="alternating measurements of every variant")
    p.add_argument("--threads", type=int, default=2, help="trainer.num_threads of every variant")
    p.add_argument("--no-compile", action="store_true", help="skip the trainer.compile=true variant")
    p.add_argument("--baseline-src", type=Path, help="a checkout of an earlier commit to measure beside this tree")
    p.add_argument("--baseline-label", default="before")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    p.add_argument("--to-quality", type=float, nargs="+", metavar="RETURN",
                   help="time to these greedy returns on the validation worlds instead of throughput")
    p.add_argument("--parallel", action="store_true", help="run a repeat's variants at once (--to-quality)")
    p.add_argument("--seeds", type=int, nargs="+", help="--to-quality: one repeat per seed (instead of --repeats of the config's seed)")
    p.add_argument("--variant", nargs="+", action="append", default=[], metavar=("LABEL", "OVERRIDE"),
                   help="also this tree with these Hydra overrides, labelled LABEL (repeatable; "
                        "the overrides of every variant go before the first --variant)")
    p.add_argument("--agents", type=int, nargs="+", help="the cost over these M and --ues N instead (this tree, the first method)")
    p.add_argument("--ues", type=int, nargs="+", default=[25, 50, 100, 200])
    p.add_argument("--num-envs", type=int, default=64, help="worlds per batch in --agents mode")
    p.add_argument("overrides", nargs="*", help="Hydra overrides for every variant, e.g. trainer.updates_per_batch=32")
    args = p.parse_args(argv)
    if args.iterations < 1 or args.repeats < 1:
        p.error("--iterations and --repeats must be at least 1")
    if args.baseline_src is not None and not (args.baseline_src / "uavmarl").is_dir():
        p.error(f"--baseline-src {args.baseline_src} holds no uavmarl package")
    if args.seeds and not args.to_quality:
        p.error("--seeds is for --to-quality runs")
    if any(len(v) < 2 for v in args.variant):
        p.error("each --variant needs a label and at least one override: --variant LABEL KEY=VALUE ...")
    own = ["this tree"] if args.to_quality else ["eager", *([] if args.no_compile else ["compiled"])]
    labels = [*own, *([args.baseline_label] if args.baseline_src else []), *(v[0] for v in args.variant)]
    if len(set(labels)) < len(labels):
        p.error(f"the variants need labels of their own: {', '.join(own)}, --baseline-label and each --variant")
    for label, *overrides in [["the overrides"], *args.variant]:
        problem = _refused(args.methods, [*args.overrides, *overrides])
        if problem:
            p.error(f"{label if label == 'the overrides' else '--variant ' + label}: {problem}")
    return args


def _refused(methods: list[str], overrides: list[str]) -> str | None:
    """The first line of what this tree's Hydra or schema says to ``overrides`` for any of ``methods``, or None."""
    from hydra import compose, initialize_config_dir  # here: the timed runs import them in their own process

    from uavmarl.training.config import validate_train_config
    for method in methods:
        try:
            with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base=None):
                validate_train_config(compose("config", overrides=[f"method={method}", *overrides]))
        except Exception as err:  # noqa: BLE001 - whatever Hydra or the schema refuses, said in one line
            return str(err).strip().splitlines()[0]
    return None


def throughput(args, variants: list) -> tuple[list[str], list[str]]:
    """The frames/s table of ``variants`` per method, alternating within each repeat: (header, rows)."""
    rows = []
    for method in args.methods:
        fps = {label: [] for label, _, _ in variants}
        steps = 40
        for _ in range(args.repeats):
            for label, tree, overrides in variants:
                r = measure(tree, method, args.iterations, overrides)
                fps[label].append(r["fps"])
                steps = r["steps"]
                print(f"{method} {label}: {r['fps']:,.0f} frames/s", flush=True)
        med = {k: statistics.median(v) for k, v in fps.items()}
        first = variants[0][0]
        for label, _, _ in variants:
            minutes = 50_000 * steps / med[label] / 60
            rows.append(f"| {method} | {label} | {med[label]:,.0f} | {med[label] / med[first]:.2f}x | {minutes:.0f} min |")
    head = ["| method | variant | training frames/s (median) | vs first variant | projected `trainer=paper` (50 000 episodes) |",
            "|---|---|---|---|---|"]
    return head, rows


# each mode: its markers, its title and the note under its command line
MODES = {
    "scaling": (S_START, S_END, "Cost as the world grows",
                "Env steps/s: the world alone, uniform random actions, three episodes through `step_and_maybe_reset` after one "
                "of warm-up; training frames/s: the median `time/fps` of the timed iterations (collection and the gradient "
                "steps together); peak memory: the process's peak RSS, both together. The doubling rows are geometric means "
                "of the frame-rate ratios (and memory ratios) over the other axis."),
    "quality": (Q_START, Q_END, "Time to quality",
                "Wall time of training with the benchmark's evaluations (the validation worlds at every `eval_every`) taken "
                "out; a target counts at the first evaluation at or above it."),
    "throughput": (START, END, "Training throughput",
                   "Frames are env steps, collection and gradient steps together, at each variant's updates per frame; "
                   "the projection is 50 000 x 40 frames at that rate (evaluation not included)."),
}


def main(argv: list[str]) -> None:
    args = _parse(argv)
    common = [f"trainer.num_threads={args.threads}", *args.overrides]
    load_before = os.getloadavg()[0]
    variants = [(args.baseline_label, args.baseline_src.resolve(), common)] if args.baseline_src is not None else []
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    if args.agents:
        args.overrides = [f"num_envs={args.num_envs}", *args.overrides]
        mode, (head, rows) = "scaling", scaling(args)
    elif args.to_quality:
        variants += [("this tree", ROOT, common), *((label, ROOT, [*common, *ov]) for label, *ov in args.variant)]
        mode, (head, rows) = "quality", quality(args, variants)
    else:
        variants.append(("eager", ROOT, [*common, "trainer.final_eval_envs=0", "trainer.compile=false"]))
        if not args.no_compile:
            variants.append(("compiled", ROOT, [*common, "trainer.final_eval_envs=0", "trainer.compile=true"]))
        variants += [(label, ROOT, [*common, "trainer.final_eval_envs=0", *ov]) for label, *ov in args.variant]
        mode, (head, rows) = "throughput", throughput(args, variants)
    print("\n".join(head + rows))
    start, end, title, note = MODES[mode]
    machine = (f"Machine: {bench.machine()}; {args.threads} torch thread(s) per run; {when}; "
               f"1-minute load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after.  ")
    bench.write_section(args.out, start, end, "\n".join([
        start, f"## {title}", "", f"Command: `{bench.command('train', argv)}`  ", machine, note, "", *head, *rows, end]))
