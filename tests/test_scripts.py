"""Every script without a test of its own, run once at a tiny budget as a user would (a fresh
process from the repository root), as CleanRL runs its scripts in its tests: each exits 0 and
prints (or writes) what its docstring promises."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from repo import REPO

TINY_ENV = ["env.n_ues=5", "env.n_agents=2", "env.n_nonagents=1", "env.episode_steps=4"]
TINY_TRAIN = ["num_envs=4", "trainer.batch_size=16", "trainer.updates_per_batch=2", "trainer.warmup_episodes=4",
              "trainer.final_eval_envs=3", *TINY_ENV]


def run(*args: str, cwd: Path = REPO) -> str:
    env = dict(os.environ, OMP_NUM_THREADS="1", HYDRA_FULL_ERROR="1")
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    """A finished tiny Proposed run inside a sweep folder."""
    run_dir = tmp_path_factory.mktemp("sweep") / "proposed_seed0"
    run(str(REPO / "scripts" / "train.py"), "method=proposed", "trainer.episodes=16", "trainer.eval_every=2",
        "trainer.eval_envs=2", "trainer.progress=false", "trainer.num_threads=1", *TINY_TRAIN, f"hydra.run.dir={run_dir}")
    return run_dir


@pytest.mark.slow
def test_rollout_prints_the_random_worlds_metrics():
    out = run("scripts/rollout.py", "num_envs=2", *TINY_ENV, "hydra.run.dir=/tmp/uavmarl-rollout-test")
    assert "random policy, 2 episodes of 4 steps" in out and "support_rate" in out and "return_agent1" in out


@pytest.mark.slow
def test_diagnose_reads_a_run(tiny_run):
    out = run("scripts/diagnose.py", str(tiny_run), "--worlds", "3")
    assert "return" in out and "support" in out


@pytest.mark.slow
def test_check_overlap_accuracy_compares_the_raster_with_the_exact_area():
    out = run("scripts/bench.py", "overlap", "--rows", "8", "16", "--samples", "20")
    assert "8" in out and "16" in out


@pytest.mark.slow
def test_benchmark_env_times_the_world(tmp_path):
    out = run("scripts/bench.py", "env", "--num-envs", "2", "--repeats", "1", "--min-seconds", "0", "--num-threads", "1", "--no-write")
    assert "steps/s" in out or "env steps" in out


@pytest.mark.slow
def test_profile_train_labels_the_sections(tmp_path):
    run("scripts/bench.py", "profile", "--methods", "comp1", "--iterations", "2", "--out", str(tmp_path), "trainer.eval_every=0",
        *TINY_TRAIN)
    assert (tmp_path / "profile.json").is_file()


SMALL = ["trainer.batch_size=16", "trainer.updates_per_batch=2", "trainer.final_eval_envs=3", "env.n_nonagents=1",
         "env.episode_steps=4"]


@pytest.mark.parametrize("mode,marker,row", [
    (["--methods", "comp1", "--iterations", "1", "--no-compile", "num_envs=4", "env.n_ues=5", "env.n_agents=2",
      "--variant", "bf16", "trainer.precision=bf16"],
     "train-benchmark", "| comp1 | bf16 |"),
    (["--to-quality", "1", "1e9", "--methods", "comp1", "--parallel", "num_envs=4", "env.n_ues=5", "env.n_agents=2",
      "trainer.episodes=8", "trainer.eval_every=1", "trainer.warmup_episodes=4", "--seeds", "3", "4",
      "--variant", "g05", "method.gamma=0.5"],
     "quality-benchmark", "| comp1 | g05 |"),
    (["--agents", "1", "2", "--ues", "3", "--methods", "comp1", "--iterations", "1", "--num-envs", "2"],
     "scaling-benchmark", "| 2 | 3 |"),
], ids=["throughput", "to_quality", "scaling"])
@pytest.mark.slow
def test_benchmark_train_writes_its_section(tmp_path, mode, marker, row):
    out_md = tmp_path / "bench.md"
    out = run("scripts/bench.py", "train", "--threads", "1", "--out", str(out_md), *mode, *SMALL)
    text = out_md.read_text()
    assert f"<!-- {marker}:start -->" in text and f"<!-- {marker}:end -->" in text
    assert row in text and "Command: `python scripts/bench.py train" in text and row in out
    if "--seeds" in mode:  # one run per seed and variant, each printed with its seed's reach of the targets
        assert text.count("(2/2)") == text.count("(0/2)") == 2 and out.count("comp1 g05: final") == 2


@pytest.mark.parametrize("args,said", [
    (["--variant", "g05", "method.gamma=0.5"], "--variant g05: Could not override 'method.gamma'"),  # no such key
    (["--variant", "bf", "trainer.precision=fp64"], "--variant bf: trainer.precision: must be one of"),  # the schema's word
    (["trainer.episodes=-5"], "the overrides: trainer.episodes: must be >= 1, got -5"),  # every variant's
    (["--to-quality", "1", "--variant", "g05"], "each --variant needs a label and at least one override"),
    (["--to-quality", "1", "--variant", "this tree", "method.gamma=0.5"], "the variants need labels of their own"),
    (["--seeds", "1", "2"], "--seeds is for --to-quality runs")])
@pytest.mark.slow
def test_benchmark_train_refuses_a_bad_variant_before_any_run(args, said, tmp_path):
    out = tmp_path / "bench.md"
    proc = subprocess.run([sys.executable, "scripts/bench.py", "train", "--out", str(out), *args], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 2 and said in proc.stderr.strip().splitlines()[-1] and "frames/s" not in proc.stdout
    assert not out.exists()


@pytest.mark.parametrize("args,rc", [([], 2), (["--help"], 0), (["speed"], 2)], ids=["none", "help", "unknown"])
def test_bench_lists_its_benchmarks_and_refuses_an_unknown_one(args, rc):
    proc = subprocess.run([sys.executable, "scripts/bench.py", *args], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == rc
    assert all(f"scripts/bench.py {name}" in proc.stdout + proc.stderr for name in ("env", "train", "profile", "overlap", "flops"))
    assert ("unknown benchmark 'speed'" in proc.stderr) == (args == ["speed"])
