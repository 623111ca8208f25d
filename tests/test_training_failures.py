"""Training that cannot go on: a non-finite loss stops it with an error naming the loss term and
the iteration and keeps the last good checkpoint; an unwritable or full output directory fails
before any work."""
from __future__ import annotations

import errno
import math
import os
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from repo import REPO

import uavmarl.training.loop as loop
from uavmarl.training import train

TINY = [  # 3 iterations of 2 worlds; updates from iteration 2 on; a checkpoint every iteration
    "num_envs=2", "trainer.episodes=6", "trainer.updates_per_batch=2", "trainer.batch_size=8",
    "trainer.buffer_size=200", "trainer.warmup_episodes=2", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.final_eval_envs=0", "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=4", "env.n_agents=2", "env.n_nonagents=1", "env.episode_steps=4", "env.overlap_raster_rows=8",
]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


def poison_updates(monkeypatch, term: str, from_call: int, value: float = math.nan):
    """Every built method's ``update`` reports ``term = value`` from its ``from_call``-th call on."""
    real_build = loop.build_method

    def build(*args, **kwargs):
        method = real_build(*args, **kwargs)
        real_update, calls = method.update, [0]

        def update(sample):
            out = real_update(sample)
            calls[0] += 1
            if calls[0] >= from_call:
                out[term] = value
            return out

        method.update = update
        return method

    monkeypatch.setattr(loop, "build_method", build)


def read_steps(run_dir: Path) -> set[int]:
    rows = (run_dir / "metrics.csv").read_text().splitlines()[1:]
    return {int(r.split(",")[0]) for r in rows}


@pytest.mark.parametrize("method,term,value", [("proposed", "loss_qvalue", math.nan), ("comp1", "loss", math.inf),
                                               ("proposed", "loss_actor", -math.inf)])
def test_non_finite_loss_stops_with_the_term_and_iteration_and_keeps_the_last_good_checkpoint(
        tmp_path, monkeypatch, method, term, value):
    # updates 1-2 are iteration 2 (episodes 4 > warmup 2), update 4 is in iteration 3
    poison_updates(monkeypatch, term, from_call=4, value=value)
    run_dir = tmp_path / "run"
    with pytest.raises(RuntimeError) as info:
        train(compose_cfg(f"method={method}"), run_dir)
    msg = str(info.value)
    assert f"loss/{term} = {value}" in msg and "iteration 3" in msg, msg
    assert str(run_dir / "checkpoints" / "last.pt") in msg and "kept" in msg
    ckpt = torch.load(run_dir / "checkpoints" / "last.pt", weights_only=True)
    assert ckpt["iteration"] == 2 and ckpt["episodes"] == 4  # the checkpoint of the last good iteration
    weights = [v for v in _tensors(ckpt["method"]) if v.is_floating_point()]
    assert weights and all(torch.isfinite(v).all() for v in weights)
    assert read_steps(run_dir) == {0, 2, 4}  # iteration 3 (episodes 6) was not logged


def test_non_finite_loss_before_any_checkpoint_says_so(tmp_path, monkeypatch):
    poison_updates(monkeypatch, "loss_qvalue", from_call=1)
    run_dir = tmp_path / "run"
    with pytest.raises(RuntimeError, match=r"iteration 2 .*loss/loss_qvalue = nan.*no checkpoint was written yet"):
        train(compose_cfg("trainer.checkpoint_every=5"), run_dir)
    assert not (run_dir / "checkpoints" / "last.pt").exists()


def test_a_real_nan_in_the_critic_is_caught(tmp_path, monkeypatch):
    """No mocked loss: a critic weight set to NaN when iteration 3 starts makes the real update's losses NaN."""
    real_build = loop.build_method

    def build(*args, **kwargs):
        method = real_build(*args, **kwargs)
        real_transitions, calls = method.transitions, [0]

        def transitions(batch):
            calls[0] += 1
            if calls[0] == 3:
                with torch.no_grad():
                    next(p for name, p in method.loss.named_parameters() if "qvalue" in name).fill_(math.nan)
            return real_transitions(batch)

        method.transitions = transitions
        return method

    monkeypatch.setattr(loop, "build_method", build)
    with pytest.raises(RuntimeError, match=r"non-finite loss at iteration 3 .*loss/loss_qvalue = nan"):
        train(compose_cfg(), tmp_path / "run")
    ckpt = torch.load(tmp_path / "run" / "checkpoints" / "last.pt", weights_only=True)
    assert ckpt["iteration"] == 2 and all(torch.isfinite(v).all() for v in _tensors(ckpt["method"]) if v.is_floating_point())


def _tensors(node):
    if isinstance(node, torch.Tensor):
        yield node
    elif isinstance(node, dict):
        for v in node.values():
            yield from _tensors(v)
    elif isinstance(node, (list, tuple)):
        for v in node:
            yield from _tensors(v)


# ---------------------------------------------------------------- output directory


class _NoWork(Exception):
    pass


@pytest.fixture
def no_work(monkeypatch):
    """Any env built means work started: fail the test loudly instead."""
    import uavmarl.envs.uavbs_env as uavbs_env

    def refuse(self, *args, **kwargs):
        raise _NoWork("an env was built")

    monkeypatch.setattr(uavbs_env.UAVBSEnv, "__init__", refuse)


def test_output_dir_under_a_file_fails_before_any_work(tmp_path, no_work):
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("x")
    with pytest.raises(OSError, match=r"output directory .*not_a_dir/run is not writable") as info:
        train(compose_cfg(), blocker / "run")
    assert info.value.errno in (errno.ENOTDIR, errno.EEXIST)


def test_full_disk_fails_before_any_work(tmp_path, monkeypatch, no_work):
    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(loop.os, "fsync", full)
    run_dir = tmp_path / "run"
    with pytest.raises(OSError, match="is not writable .*No space left on device") as info:
        train(compose_cfg(), run_dir)
    assert info.value.errno == errno.ENOSPC
    assert list(run_dir.iterdir()) == []  # no config.yaml, metrics or checkpoint, and no probe left behind


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root may write to read-only directories")
def test_read_only_output_dir_fails_before_any_work(tmp_path, no_work):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    run_dir.chmod(0o500)
    try:
        with pytest.raises(OSError, match="is not writable") as info:
            train(compose_cfg(), run_dir)
        assert info.value.errno in (errno.EACCES, errno.EPERM, errno.EROFS)
    finally:
        run_dir.chmod(0o700)


def test_a_writable_output_dir_is_left_as_it_was_by_the_check(tmp_path, monkeypatch):
    run_dir = tmp_path / "run"

    def stop(*args, **kwargs):
        raise _NoWork

    monkeypatch.setattr(loop.torch, "set_num_threads", stop)  # the first call after the check
    with pytest.raises(_NoWork):
        train(compose_cfg(), run_dir)
    assert run_dir.is_dir() and list(run_dir.iterdir()) == []
