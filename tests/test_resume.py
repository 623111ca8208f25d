"""Exact resume: a run killed (SIGKILL, or an exception at the worst moments of a checkpoint) and
continued with ``resume=`` ends with the metrics, the weights, the generators and the replay
buffer of the same run never interrupted, value for value; the overrides a resume may change.

Every run here is 24 episodes = 6 iterations of 4 worlds on a 3-agent world of 8 steps, with a
checkpoint after every iteration.
"""
from __future__ import annotations

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from repo import REPO
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensordict import TensorDict

import uavmarl.training.loop as loop
from uavmarl.models.precision import fast_bf16
from uavmarl.training import train
from uavmarl.training.buffer_codec import unpack
from uavmarl.training.resume import _flatten as leaves  # the dotted leaves of a nested dict

NUM_ENVS, EPISODES, ITERATIONS = 4, 24, 6
TINY = [
    f"num_envs={NUM_ENVS}", f"trainer.episodes={EPISODES}", "trainer.updates_per_batch=2", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=2", "trainer.eval_envs=2",
    "trainer.final_eval_envs=3", "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=5", "env.n_agents=3", "env.n_nonagents=1", "env.episode_steps=8",
]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


def metric_rows(run_dir: Path) -> list[list[str]]:
    """``metrics.csv`` in order, without the wall-clock ``time/*`` rows."""
    with open(run_dir / "metrics.csv", newline="") as f:
        return [r for r in csv.reader(f) if not r[1].startswith("time/")]


def checkpoint(run_dir: Path) -> dict:
    return torch.load(run_dir / "checkpoints" / "last.pt", map_location="cpu", weights_only=True)


def tb_scalars(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar tag's (step, value) points, as TensorBoard shows them (purged events dropped)."""
    acc = EventAccumulator(str(run_dir / "tb"), size_guidance={"scalars": 0})
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]
            if not tag.startswith("time/")}


def buffer_contents(run_dir: Path) -> TensorDict:
    """The transitions of the replay buffer the run's last checkpoint names."""
    path = run_dir / "checkpoints" / checkpoint(run_dir)["buffer"]
    storage = torch.load(path, map_location="cpu", weights_only=True)["_storage"]
    return unpack(storage["_storage"])[:storage["_len"]]


def assert_same_run(got: Path, ref: Path) -> None:
    """The metrics, the last checkpoint (method state, generators, iteration) and its replay
    buffer of ``got`` are those of ``ref``, value for value."""
    assert metric_rows(got) == metric_rows(ref)
    a, b = checkpoint(got), checkpoint(ref)
    assert a["iteration"] == b["iteration"] == ITERATIONS
    state_a, state_b = dict(leaves(a["method"])), dict(leaves(b["method"]))
    assert state_a.keys() == state_b.keys()
    tensors = [k for k, v in state_a.items() if isinstance(v, torch.Tensor)]
    assert any("actor_network_params" in k for k in tensors) and any(k.startswith("optimizer.") for k in tensors)
    for k, v in state_a.items():
        if isinstance(v, torch.Tensor) and v.is_meta:  # TorchRL's multi-agent nets keep a value-less meta copy
            assert state_b[k].is_meta and v.shape == state_b[k].shape, k
        else:
            assert torch.equal(v, state_b[k]) if isinstance(v, torch.Tensor) else v == state_b[k], k
    for key in ("rng", "env_rng", "eval_rng"):
        assert torch.equal(a[key], b[key]), key
    buf_a, buf_b = buffer_contents(got), buffer_contents(ref)
    assert buf_a.batch_size == buf_b.batch_size == torch.Size([ITERATIONS * NUM_ENVS * 8])
    assert set(buf_a.keys(True, True)) == set(buf_b.keys(True, True))
    for k in buf_a.keys(True, True):
        assert torch.equal(buf_a[k], buf_b[k]), k
    # only the buffer last.pt names is left, and no temporary
    assert sorted(p.name for p in (got / "checkpoints").iterdir()) == sorted(["last.pt", a["buffer"]])


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The run never interrupted."""
    run_dir = tmp_path_factory.mktemp("reference") / "run"
    train(compose_cfg(), run_dir)
    return run_dir


def script(*overrides: str, cwd: Path) -> subprocess.Popen:
    env = dict(os.environ, OMP_NUM_THREADS="1", HYDRA_FULL_ERROR="1")
    return subprocess.Popen([sys.executable, str(REPO / "scripts" / "train.py"), *overrides], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_sigkill_mid_run_then_resume_is_the_uninterrupted_run(reference, tmp_path):
    run_dir = tmp_path / "killed"
    proc = script(*TINY, f"hydra.run.dir={run_dir}", cwd=tmp_path)
    last = run_dir / "checkpoints" / "last.pt"
    deadline = time.monotonic() + 240
    try:
        while True:  # kill as soon as the second checkpoint is there
            assert proc.poll() is None, proc.communicate()[1][-3000:]
            assert time.monotonic() < deadline, "no second checkpoint in time"
            if last.exists() and checkpoint(run_dir)["iteration"] >= 2:
                os.kill(proc.pid, signal.SIGKILL)
                break
            time.sleep(0.02)
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    killed_at = checkpoint(run_dir)["iteration"]
    assert 2 <= killed_at < ITERATIONS  # killed mid-run, not after it finished

    # resume from the run directory alone, through Hydra as a user would; the run continues in
    # its own directory, not the new one
    elsewhere = tmp_path / "resume_job"
    resumed = script(f"resume={run_dir}", f"hydra.run.dir={elsewhere}", cwd=tmp_path)
    out, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err[-3000:]
    assert f"run written to {run_dir}" in out
    assert not (elsewhere / "metrics.csv").exists()
    assert_same_run(run_dir, reference)
    # the events logged before the kill reached the disk before their checkpoint did
    assert tb_scalars(run_dir) == tb_scalars(reference)


def crash_in(monkeypatch, name: str, iteration: int, inner):
    """``loop.<name>`` raising KeyboardInterrupt (a kill) at ``iteration`` after ``inner(real, ...)``."""
    real = getattr(loop, name)

    def wrapped(*args, **kwargs):
        it = args[0]["iteration"] if name == "save_checkpoint" else args[2]
        if it == iteration:
            inner(real, *args, **kwargs)
            raise KeyboardInterrupt(f"killed in {name} at iteration {iteration}")
        return real(*args, **kwargs)

    monkeypatch.setattr(loop, name, wrapped)


def dump_half(real, buffer, directory, iteration):
    """A buffer write cut short: half of the file, under its temporary name."""
    path = directory / real(buffer, directory, iteration)
    data = path.read_bytes()
    path.unlink()
    path.with_suffix(".pt.tmp").write_bytes(data[:len(data) // 2])


def temporary_only(real, state, path):
    """last.pt's temporary file written, the rename not done."""
    torch.save(state, path.with_suffix(".pt.tmp"))


@pytest.mark.parametrize("name,inner", [
    ("dump_buffer", dump_half),  # killed while writing the buffer of iteration 3
    ("save_checkpoint", lambda real, state, path: None),  # buffer 3 written, last.pt not yet
    ("save_checkpoint", temporary_only),  # last.pt of iteration 3 half-way
    ("prune_buffers", lambda real, directory, keep: real(directory, keep)),  # last.pt 3 written, then killed
], ids=["in_buffer_dump", "between_buffer_and_last_pt", "in_last_pt_write", "after_checkpoint"])
@pytest.mark.slow
def test_killed_during_a_checkpoint_resumes_exactly(reference, tmp_path, monkeypatch, name, inner):
    run_dir = tmp_path / "run"
    if name == "prune_buffers":
        real = loop.prune_buffers
        calls = []

        def prune(directory, keep):
            calls.append(keep)
            real(directory, keep)
            if len(calls) == 3:
                raise KeyboardInterrupt("killed after the checkpoint of iteration 3")

        monkeypatch.setattr(loop, "prune_buffers", prune)
    else:
        crash_in(monkeypatch, name, 3, inner)
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg(), run_dir)
    monkeypatch.undo()
    assert checkpoint(run_dir)["iteration"] == (3 if name == "prune_buffers" else 2)
    train(compose_cfg(f"resume={run_dir}"), tmp_path / "unused")
    assert_same_run(run_dir, reference)


# ---------------------------------------------------------------- overrides on resume


@pytest.fixture
def finished(reference, tmp_path) -> Path:
    """A copy of the finished reference run, to resume."""
    run_dir = tmp_path / "run"
    shutil.copytree(reference, run_dir)
    return run_dir


@pytest.mark.parametrize("overrides,named", [
    (["method.lr=0.01"], ["method.lr"]),
    (["env.n_ues=6", "trainer.batch_size=8"], ["env.n_ues", "trainer.batch_size"]),
    (["seed=3"], ["seed"]),
])
def test_a_refused_override_raises_naming_it(finished, tmp_path, overrides, named):
    before = (finished / "metrics.csv").read_text()
    for given in (None, [f"resume={finished}", *overrides]):  # from code, and as Hydra's task overrides
        with pytest.raises(ValueError) as info:
            train(compose_cfg(f"resume={finished}", "trainer.episodes=32", *overrides), tmp_path / "unused",
                  overrides=given)
        msg = str(info.value)
        for key in named:
            assert key in msg
        assert "trainer.episodes" in msg and "device" in msg  # what may change instead
        assert msg.startswith("resume: cannot change") and "trainer.episodes" not in msg.split("(")[0]  # allowed
    assert (finished / "metrics.csv").read_text() == before  # nothing was touched
    assert checkpoint(finished)["iteration"] == ITERATIONS


def test_a_resume_with_another_method_says_so_in_one_line(finished, tmp_path):
    for given in (None, [f"resume={finished}", "method=comp1"]):
        with pytest.raises(ValueError) as info:
            train(compose_cfg(f"resume={finished}", "method=comp1"), tmp_path / "unused", overrides=given)
        msg = str(info.value)
        assert "\n" not in msg and "cannot change its method" in msg
        assert "trains proposed" in msg and "(got comp1)" in msg and "method.color" not in msg


@pytest.mark.slow
def test_allowed_overrides_do_not_change_the_run(reference, finished, tmp_path, monkeypatch):
    """progress, num_threads and an explicit device equal to the run's are accepted, and the run
    resumed with them is the uninterrupted one; a finished run still says so."""
    allowed = ["trainer.progress=true", "trainer.num_threads=2", "device=cpu"]
    with pytest.raises(ValueError, match="already finished"):
        train(compose_cfg(f"resume={finished}", *allowed), tmp_path / "unused")
    run_dir = tmp_path / "cut"
    crash_in(monkeypatch, "save_checkpoint", 4, lambda real, state, path: real(state, path))
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg(), run_dir)
    monkeypatch.undo()
    train(compose_cfg(f"resume={run_dir}", *allowed), tmp_path / "unused", overrides=[f"resume={run_dir}", *allowed])
    assert_same_run(run_dir, reference)


def test_extending_episodes_continues_the_run(reference, finished, tmp_path):
    final = train(compose_cfg(f"resume={finished}", "trainer.episodes=32"), tmp_path / "unused",
                  overrides=[f"resume={finished}", "trainer.episodes=32"])
    ck = checkpoint(finished)
    assert ck["iteration"] == 8 and ck["episodes"] == 32
    assert "episodes: 32" in ck["config"]
    rows = metric_rows(finished)
    old = metric_rows(reference)
    assert rows[:len(old)] == old  # the first 24 episodes as they were
    new_steps = sorted({int(s) for s, n, _ in rows[len(old):]})
    assert new_steps == [28, 32]
    assert {n for s, n, _ in rows if s == "32"} >= {"train/return", "eval/return", "final/return", "loss/loss_actor"}
    assert final["final/return"] == pytest.approx(float(next(v for s, n, v in rows if s == "32" and n == "final/return")), rel=1e-5)
    # the updates went on from the saved state: Adam's step count grew by 2 per new iteration
    steps = lambda c: [v for k, v in leaves(c["method"]) if k.startswith("optimizer.state.") and k.endswith(".step")]  # noqa: E731
    assert steps(ck) and all(int(a) == int(b) + 2 * 2 for a, b in zip(steps(ck), steps(checkpoint(reference))))
    assert len(buffer_contents(finished)) == 8 * NUM_ENVS * 8  # the buffer was kept, not restarted


def cut_at_4_and_resumed(tmp_path, monkeypatch, *overrides: str) -> tuple[Path, Path]:
    """``(run, reference)``: a run of ``overrides`` cut after iteration 4 and resumed, and the same
    run never interrupted; asserted the same run value for value."""
    ref = tmp_path / "ref"
    train(compose_cfg(*overrides), ref)
    run_dir = tmp_path / "cut"
    crash_in(monkeypatch, "save_checkpoint", 4, lambda real, state, path: real(state, path))
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg(*overrides), run_dir)
    monkeypatch.undo()
    train(compose_cfg(*overrides, f"resume={run_dir}"), tmp_path / "unused")
    assert_same_run(run_dir, ref)
    return run_dir, ref


@pytest.mark.slow
def test_prioritized_replay_resumes_exactly(tmp_path, monkeypatch):
    """With prioritized replay the priorities travel with the buffer: a run cut after iteration 4
    and resumed is the uninterrupted one, priorities included."""
    run_dir, ref = cut_at_4_and_resumed(tmp_path, monkeypatch, "trainer.priority_alpha=0.6")

    def priorities(d: Path) -> torch.Tensor:
        return torch.load(d / "checkpoints" / checkpoint(d)["buffer"], weights_only=True)["_sampler"]["priority"]

    assert torch.equal(priorities(run_dir), priorities(ref))
    assert priorities(ref)[:ITERATIONS * NUM_ENVS * 8].unique().numel() > 10  # TD errors, not the insert value


@pytest.mark.slow
@pytest.mark.skipif(not fast_bf16("cpu"), reason="this CPU has no fast bfloat16")
def test_a_bf16_run_resumes_exactly(tmp_path, monkeypatch):
    """bfloat16 autocast on a CPU is deterministic: a bf16 run cut after iteration 4 and resumed is
    the uninterrupted bf16 run, value for value (docs/model.md, "Choices where the paper is silent")."""
    cut_at_4_and_resumed(tmp_path, monkeypatch, "trainer.precision=bf16")


@pytest.mark.parametrize("content", [b"PK\x03\x04 cut short", b"not a checkpoint"])
def test_an_unreadable_checkpoint_is_refused_naming_it(tmp_path, content):
    """A truncated or foreign ``last.pt`` given to ``resume=`` is a ValueError that names the
    file, before anything is written."""
    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    (run_dir / "checkpoints" / "last.pt").write_bytes(content)
    with pytest.raises(ValueError, match=r"^resume: .*last\.pt: unreadable checkpoint, truncated or corrupt"):
        train(compose_cfg(f"resume={run_dir}"), tmp_path / "unused")
    assert not (tmp_path / "unused").exists() and sorted(p.name for p in run_dir.rglob("*")) == ["checkpoints", "last.pt"]


@pytest.mark.slow
def test_a_crossq_run_resumes_exactly(tmp_path, monkeypatch):
    """CrossQ's batch-renormalisation statistics travel in the checkpoint with the critic: a run cut
    after iteration 4 and resumed is the uninterrupted one, value for value."""
    cut_at_4_and_resumed(tmp_path, monkeypatch, "method.crossq=true", "method.critic.batch_renorm=true")


@pytest.mark.slow
def test_a_run_with_resets_resumes_exactly(tmp_path, monkeypatch):
    """The reset schedule (the count of updates) travels in the checkpoint: with a reset every 3
    updates, on both sides of the cut, the resumed run is the uninterrupted one, value for value."""
    cut_at_4_and_resumed(tmp_path, monkeypatch, "method.reset_every=3")
