"""Training throughput per method, side by side: this tree eager and compiled, and an earlier
commit, in the same run on the same machine; and the projected wall time of a ``trainer=paper`` run.

    python scripts/benchmark_train.py --methods proposed --baseline-src /tmp/uavmarl-296353a
    python scripts/benchmark_train.py --methods proposed comp1 comp2 --repeats 3 trainer.updates_per_batch=32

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
import os
import platform
import statistics
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- train-benchmark:start -->", "<!-- train-benchmark:end -->"
# run inside the measured tree: its own package, its own configs
CHILD = r"""
import csv, json, statistics, sys, tempfile
from pathlib import Path
tree, method, iterations, overrides = sys.argv[1], sys.argv[2], int(sys.argv[3]), json.loads(sys.argv[4])
sys.path.insert(0, tree)
from hydra import compose, initialize_config_dir
from uavmarl.training import train
with initialize_config_dir(config_dir=str(Path(tree) / "configs"), version_base=None):
    cfg = compose("config", overrides=[f"method={method}", "trainer.progress=false", "trainer.eval_every=0",
                                        "trainer.warmup_episodes=0", *overrides])
cfg.trainer.episodes = cfg.num_envs * (iterations + 1)
cfg.trainer.checkpoint_every = iterations + 1
with tempfile.TemporaryDirectory() as tmp:
    train(cfg, Path(tmp))
    rows = list(csv.reader(open(Path(tmp) / "metrics.csv")))[1:]
fps = [float(v) for s, n, v in rows if n == "time/fps" and int(s) > cfg.num_envs]
print("RESULT", json.dumps({"fps": statistics.median(fps), "steps": cfg.env.episode_steps}))
"""


def cpu_name() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines() if Path("/proc/cpuinfo").exists() else []:
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def measure(tree: Path, method: str, iterations: int, overrides: list[str]) -> dict:
    """Median training frames/s of one fresh training process in ``tree``."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    proc = subprocess.run([sys.executable, "-c", CHILD, str(tree), method, str(iterations), json.dumps(overrides)],
                          capture_output=True, text=True, env=env, cwd=tree)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"benchmark of {method} in {tree} failed:\n{proc.stderr[-3000:]}")
    return json.loads(lines[-1][len("RESULT "):])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--methods", nargs="+", default=["proposed", "comp1", "comp2", "random"])
    p.add_argument("--iterations", type=int, default=4, help="timed iterations per measurement")
    p.add_argument("--repeats", type=int, default=1, help="alternating measurements of every variant")
    p.add_argument("--threads", type=int, default=2, help="trainer.num_threads of every variant")
    p.add_argument("--no-compile", action="store_true", help="skip the trainer.compile=true variant")
    p.add_argument("--baseline-src", type=Path, help="a checkout of an earlier commit to measure beside this tree")
    p.add_argument("--baseline-label", default="before")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    p.add_argument("overrides", nargs="*", help="Hydra overrides for every variant, e.g. trainer.updates_per_batch=32")
    args = p.parse_args()
    if args.iterations < 1 or args.repeats < 1:
        p.error("--iterations and --repeats must be at least 1")
    if args.baseline_src is not None and not (args.baseline_src / "uavmarl").is_dir():
        p.error(f"--baseline-src {args.baseline_src} holds no uavmarl package")
    common = [f"trainer.num_threads={args.threads}", *args.overrides]
    variants = []  # (label, tree, overrides)
    if args.baseline_src is not None:
        variants.append((args.baseline_label, args.baseline_src.resolve(), common))
    variants.append(("eager", ROOT, [*common, "trainer.final_eval_envs=0", "trainer.compile=false"]))
    if not args.no_compile:
        variants.append(("compiled", ROOT, [*common, "trainer.final_eval_envs=0", "trainer.compile=true"]))
    load_before = os.getloadavg()[0]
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
    print("\n".join(head + rows))
    cmd = " ".join(["python scripts/benchmark_train.py", f"--methods {' '.join(args.methods)}",
                    f"--iterations {args.iterations}", f"--repeats {args.repeats}", f"--threads {args.threads}",
                    *(["--no-compile"] if args.no_compile else []),
                    *([f"--baseline-src {args.baseline_src} --baseline-label {args.baseline_label}"] if args.baseline_src else []),
                    *args.overrides])
    when = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    section = "\n".join([
        START, "## Training throughput", "",
        f"Command: `{cmd}`  ",
        f"Machine: {cpu_name()}, {os.cpu_count()} cores, {args.threads} torch threads, torch {torch.__version__}; "
        f"{when}; 1-minute load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after.  ",
        "Frames are env steps, collection and gradient steps together, at each variant's updates per frame; "
        "the projection is 50 000 x 40 frames at that rate (evaluation not included).", "",
        *head, *rows, END,
    ])
    text = args.out.read_text() if args.out.exists() else "# Benchmarks\n"
    if START in text:
        text = text[: text.index(START)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip() + "\n\n" + section + "\n"
    args.out.write_text(text)


if __name__ == "__main__":
    main()
