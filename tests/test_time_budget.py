"""``trainer.max_minutes``: a run ends at a wall-clock budget or at ``trainer.episodes``, whichever
comes first, with the usual final evaluation and checkpoint; exploration anneals over whichever
budget is further on; the clock carries across a resume.

The loop's clock is replaced by one that advances one second per reading, so that where a timed
run stops is a function of the code alone."""
from __future__ import annotations

import pytest
import torch
from omegaconf import OmegaConf
from test_training import TINY, compose_cfg, read_csv

import uavmarl.training.loop as loop
from uavmarl.training import train
from uavmarl.training.loop import Budget

UNTIMED = [o for o in TINY if not o.startswith("trainer.episodes=")]


class Clock:
    """``time`` for the loop: ``perf_counter`` one second on at each reading."""

    def __init__(self):
        self.now = 0.0

    def perf_counter(self) -> float:
        self.now += 1.0
        return self.now


def last_checkpoint(run_dir) -> dict:
    return torch.load(run_dir / "checkpoints" / "last.pt", map_location="cpu", weights_only=False)


def test_budget_ends_at_whichever_comes_first():
    assert Budget(3, None).ends(3) and not Budget(3, None).ends(2)
    assert Budget(None, 60.0, wall_s=60.0).ends(1) and not Budget(None, 60.0, wall_s=59.0).ends(10**6)
    assert Budget(3, 60.0, wall_s=61.0).ends(1) and Budget(3, 60.0, wall_s=1.0).ends(3)
    assert Budget(3, None, wall_s=1e9).time_done() == 0.0 and Budget(None, 60.0, wall_s=15.0).time_done() == 0.25
    assert Budget(None, 60.0, wall_s=120.0).time_done() == 1.0


@pytest.mark.parametrize("trainer", ["quick", "paper"])
def test_a_time_budget_alone_lifts_the_presets_episode_budget(trainer):
    cfg = compose_cfg(f"trainer={trainer}", "trainer.max_minutes=10", tiny=False)
    assert cfg.trainer.episodes is None and cfg.trainer.max_minutes == 10
    assert compose_cfg(f"trainer={trainer}", tiny=False).trainer.episodes == {"quick": 8192, "paper": 50000}[trainer]
    both = compose_cfg(f"trainer={trainer}", "trainer.max_minutes=10", "trainer.episodes=64", tiny=False)
    assert both.trainer.episodes == 64 and both.trainer.max_minutes == 10


def test_epsilon_anneals_over_the_budget_that_is_further_on():
    from test_learning import make_method
    cfg, _env, method = make_method("method=proposed")  # total_frames=1000
    frac, start, end = cfg.method.eps_anneal_fraction, cfg.method.eps_init, cfg.method.eps_end
    method.after_batch(100, 0.0)  # 100 of 1000 frames
    assert method.epsilon == pytest.approx(start + (end - start) * 100 / int(frac * 1000))
    method.after_batch(0, 0.5 * frac)  # half the time budget's annealing share, further on than the frames
    assert method.epsilon == pytest.approx(start + (end - start) * 0.5)
    method.after_batch(0, 1.0)
    assert method.epsilon == pytest.approx(end)


def test_a_timed_run_stops_at_its_budget_with_the_final_evaluation_and_checkpoint(tmp_path, monkeypatch):
    monkeypatch.setattr(loop, "time", Clock())
    run_dir = tmp_path / "run"
    metrics = train(compose_cfg(*UNTIMED, "trainer.max_minutes=0.5", "trainer.final_eval_envs=2", tiny=False), run_dir)
    ckpt = last_checkpoint(run_dir)
    assert ckpt["wall_s"] >= 30.0  # it ran its 30 seconds of (fake) clock, and stopped
    it = ckpt["iteration"]
    assert 2 < it < 30
    rows = read_csv(run_dir)
    assert max(s for s, n, _ in rows if n == "train/return") == it * 4
    assert [s for s, n, _ in rows if n == "final/return"] == [it * 4]  # the held-out evaluation, at the last step
    last = {n: v for s, n, v in rows if s == it * 4}
    assert "eval/return" in last  # the last iteration evaluates
    saved = OmegaConf.load(run_dir / "config.yaml")
    assert float(last["train/epsilon"]) == saved.method.eps_end  # annealed over the time budget
    assert saved.trainer.episodes is None and saved.trainer.max_minutes == 0.5  # the budget, as values
    assert metrics["final/return"] == pytest.approx(float(last["final/return"]), rel=1e-5)


def test_episodes_that_end_first_give_the_untimed_run(tmp_path):
    """A time budget that is never reached changes nothing: value for value the run without one."""
    plain, timed_dir = tmp_path / "plain", tmp_path / "timed"
    train(compose_cfg(), plain)
    train(compose_cfg("trainer.max_minutes=600"), timed_dir)
    strip = lambda rows: [r for r in rows if not r[1].startswith("time/")]  # noqa: E731
    assert strip(read_csv(timed_dir)) == strip(read_csv(plain))
    assert last_checkpoint(timed_dir)["iteration"] == 3


def test_a_resumed_timed_run_carries_its_clock_and_ends_where_the_uninterrupted_one_does(tmp_path, monkeypatch):
    overrides = (*UNTIMED, "trainer.max_minutes=0.5", "trainer.final_eval_envs=0")
    monkeypatch.setattr(loop, "time", Clock())
    whole = tmp_path / "whole"
    train(compose_cfg(*overrides, tiny=False), whole)
    cut = tmp_path / "cut"
    real = loop.save_checkpoint

    def killed_after_the_second(state, path):
        real(state, path)
        if state["iteration"] == 2:
            raise KeyboardInterrupt("killed")

    monkeypatch.setattr(loop, "time", Clock())
    monkeypatch.setattr(loop, "save_checkpoint", killed_after_the_second)
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg(*overrides, tiny=False), cut)
    monkeypatch.setattr(loop, "save_checkpoint", real)
    saved_wall = last_checkpoint(cut)["wall_s"]
    train(compose_cfg(*overrides, f"resume={cut}", tiny=False), tmp_path / "unused")
    a, b = last_checkpoint(cut), last_checkpoint(whole)
    assert a["wall_s"] > saved_wall and a["iteration"] == b["iteration"] and a["wall_s"] == b["wall_s"]
    strip = lambda rows: [r for r in rows if not r[1].startswith("time/")]  # noqa: E731
    assert strip(read_csv(cut)) == strip(read_csv(whole))
    with pytest.raises(ValueError, match="already finished its budget"):
        train(compose_cfg(*overrides, f"resume={cut}", tiny=False), tmp_path / "unused")


@pytest.mark.parametrize("override,msg", [
    ("trainer.max_minutes=0", "trainer.max_minutes: must be > 0, got 0"),
    ("trainer.episodes=null", "trainer.episodes: must be given unless trainer.max_minutes is"),
])
def test_bad_budgets_name_the_field(tmp_path, override, msg):
    with pytest.raises(ValueError, match=msg):
        train(compose_cfg(override), tmp_path / "run")
