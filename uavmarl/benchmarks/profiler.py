"""Where the time of a training iteration goes, per method: torch.profiler over a short run of
``uavmarl.training.train``, with every section of one iteration labelled.

    python scripts/bench.py profile                                   # proposed, comp1, comp2
    python scripts/bench.py profile --methods proposed --iterations 6 trainer.updates_per_batch=64

Sections: env stepping, policy forward during collection, exploration, collector and tensordict
bookkeeping (the rest of the collection), buffer extend and sample, loss forward, backward,
optimiser (gradient clipping and Adam), target update, evaluation, logging, checkpoint, and
"other" (the rest of the wall time: episode metrics, progress bar, set-up). Each section's time
is exclusive: a labelled section inside another (env stepping inside the collection) is counted
once, in the inner one. The labels in the loop and in ``OffPolicyMethod.update`` are
``torch.profiler.record_function`` ranges; the env step, the collection policy, the
epsilon-greedy module and the collector's batch are labelled here by wrapping them.
Writes the table as markdown and JSON to ``--out``.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir
from tensordict.nn import TensorDictModuleBase
from torch.profiler import ProfilerActivity, profile, record_function
from torchrl.collectors import Collector
from torchrl.modules import EGreedyModule

import uavmarl.training.loop as loop
from uavmarl.envs import UAVBSEnv
from uavmarl.training import train

REPO = Path(__file__).resolve().parents[2]
SECTIONS = ("env_step", "policy", "exploration", "collect", "buffer_extend", "buffer_sample", "loss_forward",
            "backward", "optimizer", "target_update", "evaluate", "log", "checkpoint")
NAMES = {"collect": "collector + tensordict bookkeeping", "policy": "policy forward (collection)",
         "optimizer": "optimiser (clip + Adam)"}


class Labelled(TensorDictModuleBase):
    """``module`` run inside a ``record_function(label)`` range."""

    def __init__(self, module, label: str):
        super().__init__()
        self.module, self.label = module, label
        self.in_keys, self.out_keys = module.in_keys, module.out_keys

    def forward(self, td):
        with record_function(self.label):
            return self.module(td)


def labelled(fn, label: str):
    def wrapper(*args, **kwargs):
        with record_function(label):
            return fn(*args, **kwargs)
    return wrapper


def exclusive_times(events) -> dict[str, float]:
    """Seconds per section label, each labelled range minus the labelled ranges nested in it."""
    out = dict.fromkeys(SECTIONS, 0.0)

    def nested_labelled(ev):
        for child in ev.cpu_children:
            if child.name in out:
                yield child
            else:
                yield from nested_labelled(child)

    for ev in events:
        if ev.name in out:
            inner = sum(c.time_range.elapsed_us() for c in nested_labelled(ev))
            out[ev.name] += (ev.time_range.elapsed_us() - inner) / 1e6
    return out


def profile_method(method: str, iterations: int, overrides: list[str]) -> dict:
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config", overrides=[f"method={method}", "trainer.progress=false", "trainer.eval_every=2",
                                           "trainer.checkpoint_every=2", *overrides])
    cfg.trainer.episodes = iterations * cfg.num_envs
    cfg.trainer.warmup_episodes = min(cfg.trainer.warmup_episodes, cfg.num_envs)  # updates from iteration 2
    real_build = loop.build_method

    def build_labelled(*args, **kwargs):
        m = real_build(*args, **kwargs)
        if m.collect_policy is not None:
            m.collect_policy = Labelled(m.collect_policy, "policy")
        return m

    patches = [(UAVBSEnv, "_step"), (EGreedyModule, "forward"), (Collector, "rollout")]
    saved = [getattr(c, n) for c, n in patches]
    for (cls, name), fn, label in zip(patches, saved, ("env_step", "exploration", "collect")):
        setattr(cls, name, labelled(fn, label))
    loop.build_method = build_labelled
    try:
        with tempfile.TemporaryDirectory() as run_dir, profile(activities=[ProfilerActivity.CPU]) as prof:
            tic = time.perf_counter()
            train(cfg, Path(run_dir))
            wall = time.perf_counter() - tic
    finally:
        loop.build_method = real_build
        for (cls, name), fn in zip(patches, saved):
            setattr(cls, name, fn)
    times = exclusive_times(prof.events())
    times["other"] = max(0.0, wall - sum(times.values()))
    return {"method": method, "iterations": iterations, "wall_s": wall, "seconds": times,
            "threads": torch.get_num_threads(), "overrides": overrides}


def markdown(results: list[dict]) -> str:
    sections = [*SECTIONS, "other"]
    head = "| section | " + " | ".join(r["method"] for r in results) + " |"
    lines = [head, "|---|" + "---|" * len(results)]
    for s in sections:
        cells = [f"{100 * r['seconds'][s] / r['wall_s']:.1f} %" for r in results]
        lines.append(f"| {NAMES.get(s, s.replace('_', ' '))} | " + " | ".join(cells) + " |")
    lines.append("| wall time, profiled (s) | " + " | ".join(f"{r['wall_s']:.1f}" for r in results) + " |")
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--methods", nargs="+", default=["proposed", "comp1", "comp2"])
    ap.add_argument("--iterations", type=int, default=4, help="training iterations per method (the first collects only)")
    ap.add_argument("--out", type=Path, default=REPO / "outputs" / "profile")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. trainer.updates_per_batch=64")
    args = ap.parse_args(argv)
    if args.iterations < 2:
        ap.error("--iterations must be at least 2 (the first iteration only collects)")
    results = []
    for m in args.methods:
        print(f"profiling {m} ({args.iterations} iterations) ...", flush=True)
        results.append(profile_method(m, args.iterations, args.overrides))
    table = markdown(results)
    print(table)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "profile.md").write_text(table + "\n")
    (args.out / "profile.json").write_text(json.dumps(results, indent=2))
    print(f"wrote {args.out / 'profile.md'}")

