"""Training throughput per method, and the projected wall time of a ``trainer=paper`` run.

    python scripts/benchmark_train.py                       # all four methods, quick trainer settings
    python scripts/benchmark_train.py --methods proposed --iterations 6

Each method trains for ``--iterations`` iterations after a warm-up iteration (updates on);
frames/s counts env steps of collection and gradient steps together. The table is
written between markers into docs/benchmarks.md.
"""
from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from datetime import date
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from uavmarl.evaluation.runs import load_run
from uavmarl.training import train

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- train-benchmark:start -->", "<!-- train-benchmark:end -->"


def cpu_name() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines() if Path("/proc/cpuinfo").exists() else []:
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def measure(method: str, iterations: int, overrides: list[str]) -> tuple[float, float]:
    """Median training frames/s over ``iterations`` timed iterations, and the quick run's episodes/iteration."""
    with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base=None):
        cfg = compose("config", overrides=[f"method={method}", "trainer.progress=false", "trainer.eval_every=0",
                                            "trainer.warmup_episodes=0", *overrides])
    episodes = cfg.num_envs * (iterations + 1)
    cfg.trainer.episodes = episodes
    cfg.trainer.checkpoint_every = iterations + 1
    with tempfile.TemporaryDirectory() as tmp:
        train(cfg, Path(tmp))
        series = load_run(Path(tmp)).metrics["time/fps"]
    fps = [v for step, v in series.items() if step > cfg.num_envs]
    return statistics.median(fps), cfg.env.episode_steps


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--methods", nargs="+", default=["proposed", "comp1", "comp2", "random"])
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "benchmarks.md")
    p.add_argument("overrides", nargs="*", help="extra Hydra overrides, e.g. num_envs=128")
    args = p.parse_args()
    lines = ["| method | training frames/s (median) | projected `trainer=paper` wall time (50 000 episodes) |", "|---|---|---|"]
    for method in args.methods:
        fps, steps = measure(method, args.iterations, args.overrides)
        hours = 50_000 * steps / fps / 3600
        lines.append(f"| {method} | {fps:,.0f} | {hours * 60:.0f} min |")
        print(lines[-1], flush=True)
    cmd = "python scripts/benchmark_train.py " + " ".join(
        [f"--methods {' '.join(args.methods)}", f"--iterations {args.iterations}", *args.overrides])
    section = "\n".join([
        START, "## Training throughput", "",
        f"Command: `{cmd}`  ",
        f"Machine: {cpu_name()}, {torch.get_num_threads()} torch threads, torch {torch.__version__}, {date.today()}.  ",
        "Quick-trainer settings (num_envs 64, 16 gradient steps of 512 transitions per 64 episodes); frames are env steps,",
        "collection and gradient steps together; the projection is 50 000 x 40 frames at that rate.", "",
        *lines, END,
    ])
    text = args.out.read_text() if args.out.exists() else "# Benchmarks\n"
    if START in text:
        text = text[: text.index(START)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip() + "\n\n" + section + "\n"
    args.out.write_text(text)


if __name__ == "__main__":
    main()
