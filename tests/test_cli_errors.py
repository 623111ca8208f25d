"""The command line as a user meets it: a bad value, path or resume is one line on stderr and a
non-zero exit, with no traceback (``HYDRA_FULL_ERROR=1`` still shows one) and no folder left
behind; a resume continues in its own run and leaves no folder of its own; no third-party INFO
lines and no empty ``train.log``."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from repo import REPO

TINY = ["num_envs=4", "trainer.episodes=8", "trainer.batch_size=16", "trainer.updates_per_batch=1",
        "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2", "trainer.final_eval_envs=2",
        "trainer.progress=false", "trainer.num_threads=1", "env.n_ues=5", "env.n_agents=2", "env.n_nonagents=1",
        "env.episode_steps=4"]


def train_py(*args: str, cwd: Path, full_error: bool = False) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    if full_error:
        env["HYDRA_FULL_ERROR"] = "1"
    return subprocess.run([sys.executable, str(REPO / "scripts" / "train.py"), *args], cwd=cwd, env=dict(env, OMP_NUM_THREADS="1"),
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    run_dir = tmp_path_factory.mktemp("runs") / "proposed"
    proc = train_py(*TINY, f"hydra.run.dir={run_dir}", cwd=run_dir.parent)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "[INFO]" not in proc.stdout + proc.stderr and "Initialized LazyTensorStorage" not in proc.stdout + proc.stderr
    return run_dir


@pytest.mark.slow
@pytest.mark.parametrize("override,line", [
    ("trainer.episodes=-5", "train: error: trainer.episodes: must be >= 1, got -5"),
    ("resume=/nonexistent/run", "train: error: resume: /nonexistent/run: no such run directory or checkpoint file"),
    ("trainer.precision=fp16", "train: error: trainer.precision: must be one of ['fp32', 'bf16'], got 'fp16'"),
])
def test_a_bad_input_is_one_line_and_leaves_no_folder(tmp_path, override, line):
    run_dir = tmp_path / "day" / "run"
    proc = train_py(*TINY, override, f"hydra.run.dir={run_dir}", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip() == line, proc.stderr
    assert not run_dir.exists() and not run_dir.parent.exists()
    full = train_py(*TINY, override, f"hydra.run.dir={run_dir}", cwd=tmp_path, full_error=True)
    assert full.returncode != 0 and "Traceback" in full.stderr and line.split("error: ")[1] in full.stderr
    assert not run_dir.exists()


@pytest.mark.slow
def test_a_resume_with_another_method_is_one_line(finished, tmp_path):
    proc = train_py(f"resume={finished}", "method=comp1", cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "trains proposed; a resumed run cannot change its method (got comp1)" in proc.stderr
    assert not (tmp_path / "outputs").exists()


@pytest.mark.slow
def test_a_resume_continues_its_own_run_and_makes_no_folder(finished, tmp_path):
    proc = train_py(f"resume={finished}", "trainer.episodes=12", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"run written to {finished}" in proc.stdout
    assert not (tmp_path / "outputs").exists()  # Hydra's job folder for the resume is gone
    assert sorted(p.name for p in finished.iterdir() if not p.name.startswith(".")) == sorted(
        ["checkpoints", "config.yaml", "metrics.csv", "provenance.yaml", "tb"])  # and no empty train.log
    assert f"collect {finished} outputs/results/{finished.name}" in proc.stdout  # the hint names the run's own folder


@pytest.mark.skipif(__import__("importlib.util").util.find_spec("benchmarl") is not None, reason="BenchMARL is installed here")
def test_run_benchmarl_without_benchmarl_says_where_it_runs(tmp_path):
    proc = subprocess.run([sys.executable, "scripts/run_benchmarl.py", "--out", str(tmp_path / "run")], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and not (tmp_path / "run").exists()
    assert proc.stderr.strip() == (f"error: BenchMARL is not installed in {sys.prefix}: it needs its own venv "
                                   '(docs/usage.md, "BenchMARL and PettingZoo")')
