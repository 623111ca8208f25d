"""The benchmarks' own pieces, in-process and fast (the scripts are smoke-run in tests/test_scripts.py):
exact circle geometry against hand-computed areas, one env measurement, the doc sections."""
from __future__ import annotations

import math

import pytest

from uavmarl.benchmarks import common, env, overlap, train

R, L = 1000.0, 6000.0


@pytest.mark.parametrize("circles,mode,area", [
    ([(3000, 3000, R)], "union", math.pi * R * R),                         # one disk inside the map
    ([(1500, 1500, R), (4500, 4500, R)], "union", 2 * math.pi * R * R),    # two apart
    ([(1500, 1500, R), (4500, 4500, R)], "intersection", 0.0),
    ([(3000, 3000, R), (3000, 3000, R)], "intersection", math.pi * R * R), # the same disk twice
    ([(0, 0, R)], "union", math.pi * R * R / 4),                           # a quarter in the map's corner
    ([(3000, 3000, R), (3000 + R, 3000, R)], "intersection",               # the lens of two disks a radius apart
     2 * R * R * math.acos(0.5) - R / 2 * math.sqrt(4 * R * R - R * R)),
], ids=["one", "apart_union", "apart_intersection", "same", "corner", "lens"])
def test_exact_area_against_hand_computed_geometry(circles, mode, area):
    assert overlap.exact_area(circles, L, mode) == pytest.approx(area, rel=1e-9, abs=1e-6)


def test_one_env_measurement_is_consistent():
    r = env.measure(num_envs=3, device="cpu", threads=1, repeats=2, min_seconds=0.0, seed=0)
    assert r["steps"] == 40 and r["n_agents"] == 4
    assert r["agent_steps_per_s"] == pytest.approx(4 * r["env_steps_per_s"])
    assert r["ms_per_step"] == pytest.approx(3 * 1e3 / r["env_steps_per_s"])


def test_a_section_replaces_its_old_text_between_the_markers_and_keeps_the_rest(tmp_path):
    doc = tmp_path / "bench.md"
    common.write_section(doc, "<!-- a:start -->", "<!-- a:end -->", "<!-- a:start -->\nold\n<!-- a:end -->")
    doc.write_text("# B\n\nbefore\n\n" + doc.read_text().split("\n\n", 1)[1] + "\nafter\n")
    common.write_section(doc, "<!-- a:start -->", "<!-- a:end -->", "<!-- a:start -->\nnew\n<!-- a:end -->")
    text = doc.read_text()
    assert "new" in text and "old" not in text and text.index("before") < text.index("new") < text.index("after")
    assert common.command("train", ["--methods", "proposed", "method.note=a b"]) == \
        "python scripts/bench.py train --methods proposed 'method.note=a b'"


def test_time_to_quality_is_the_first_evaluation_at_or_above_the_target():
    points = [(10.0, 900.0), (20.0, 1000.0), (30.0, 950.0), (40.0, 1010.0)]
    assert (train.first_reach(points, 950), train.first_reach(points, 1000), train.first_reach(points, 1005)) == (20.0, 20.0, 40.0)
    assert train.first_reach(points, 2000) is None


def test_return_at_equal_wall_time_is_the_last_evaluation_by_then():
    run = {"points": [(10.0, 900.0), (20.0, 1000.0), (30.0, 950.0)]}
    assert (train.return_at(run, 25.0), train.return_at(run, 30.0), train.return_at(run, 99.0)) == (1000.0, 950.0, 950.0)
    assert math.isnan(train.return_at(run, 5.0))


def test_the_profile_labels_every_section_within_the_wall_time_and_puts_the_loop_back():
    from torchrl.collectors import Collector

    from uavmarl.benchmarks import profiler
    from uavmarl.envs import UAVBSEnv

    step, rollout = UAVBSEnv._step, Collector.rollout
    r = profiler.profile_method("comp1", 2, ["num_envs=4", "trainer.batch_size=16", "trainer.updates_per_batch=2",
                                             "trainer.warmup_episodes=4", "trainer.final_eval_envs=2", "trainer.eval_every=0",
                                             "trainer.num_threads=1", "env.n_ues=5", "env.n_agents=2", "env.n_nonagents=1",
                                             "env.episode_steps=4"])
    seconds = r["seconds"]
    assert set(seconds) == {*profiler.SECTIONS, "other"}
    assert all(seconds[s] > 0 for s in ("env_step", "collect", "buffer_sample", "loss_forward", "backward", "optimizer"))
    assert sum(seconds.values()) == pytest.approx(r["wall_s"])  # exclusive times: no section counted twice
    assert UAVBSEnv._step is step and Collector.rollout is rollout  # the labelling wrappers are removed
    table = profiler.markdown([r])
    assert "| env step |" in table and "| wall time, profiled (s) |" in table


@pytest.mark.parametrize("name", ["ctde_dnn", "proposed_crossq"])
def test_the_critics_benchmark_counts_the_own_row_critic_by_hand(name):
    """``scripts/bench.py critics``: one critic's parameters and matmul FLOPs for one sample equal
    the dueling critic's layers written out (docs/model.md, "Critics"): the value trunk
    4·185 -> 64 ×5 -> 4, and per agent the advantage 185 -> 64 ×5 -> 7. CrossQ's critic adds a
    scale and a shift of 64 after each of those 25 hidden layers, and its running statistics are
    not parameters."""
    from uavmarl.benchmarks.critics import build, critic_cost

    method, sample = build(name, threads=1)
    layers = lambda dims: list(zip(dims, dims[1:]))  # noqa: E731
    value, advantage = layers([740] + [64] * 5 + [4]), layers([185] + [64] * 5 + [7])
    params = sum(i * o + o for i, o in value) + 4 * sum(i * o + o for i, o in advantage)
    params += 25 * 2 * 64 if name == "proposed_crossq" else 0
    flops = 2 * sum(i * o for i, o in value) + 4 * 2 * sum(i * o for i, o in advantage)
    assert critic_cost(method, sample) == (params, flops) and sample.shape[0] == 256


def test_the_precision_benchmark_builds_both_precisions_alike_and_finds_the_physics_unchanged_by_autocast(tmp_path):
    """``scripts/bench.py precision``: the two builds of a method start from the same weights and the
    same replay sample, and the world's reward computation under bf16 autocast is float32's, value
    for value (it has no matrix product)."""
    import torch

    from uavmarl.benchmarks import precision
    from uavmarl.benchmarks.critics import build

    (m32, s32), (m16, s16) = build("comp1", 1, "fp32"), build("comp1", 1, "bf16")
    assert m16.precision == "bf16" and (s32 == s16).all()
    assert all(torch.equal(a, b) for a, b in zip(m32.loss.parameters(), m16.loss.parameters()))
    out = tmp_path / "b.md"
    precision.main(["--methods", "comp1", "--rounds", "1", "--updates", "1", "--warmup", "0", "--out", str(out)])
    text = out.read_text()
    assert "| comp1 |" in text and "outputs identical" in text
