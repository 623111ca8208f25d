"""Greedy evaluation of trained runs (uavmarl.evaluation.evaluate, scripts/evaluate.py) on tiny
trained checkpoints: loading, the untrained baseline, shared worlds, Table IV against an
independent recount, the energy gain, every figure's file, bad inputs, and the CLI.

The runs are 8 episodes (2 iterations of 4 worlds; updates in the second) on a 3-agent,
1-non-agent, 5-UE world of 8 steps, so Table IV has t = 0, 5.
"""
from __future__ import annotations

import copy
import importlib.util
import json
import math
import shutil
from pathlib import Path

import matplotlib.image as mpimg
import pytest
import torch
from hydra import compose, initialize_config_dir
from PIL import Image
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import uavmarl.training.loop as loop
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation.episodes import served_counts, states
from uavmarl.evaluation.evaluate import (METRICS, energy_gain_pct, evaluate_runs, greedy_rollout, load_trained,
                                         untrained_like)
from uavmarl.evaluation.results import EnergyGain
from uavmarl.training import train
from uavmarl.envs.metrics import episode_metrics

REPO = Path(__file__).resolve().parents[1]
M, K, T = 3, 1, 8
EPISODES, SEED = 6, 4321
TINY = [
    "num_envs=4", "trainer.episodes=8", "trainer.updates_per_batch=2", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=5", f"env.n_agents={M}", f"env.n_nonagents={K}", f"env.episode_steps={T}",
]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``method -> (run_dir, trained in-memory method, its state as built)`` for proposed and random."""
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for name in ("proposed", "random"):
        built = {}

        def spy(*args, real=loop.build_method, built=built, **kwargs):
            method = real(*args, **kwargs)
            built["method"], built["init"] = method, copy.deepcopy(method.state_dict())
            return method

        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(loop, "build_method", spy)
            train(compose_cfg(f"method={name}"), root / name)
        out[name] = (root / name, built["method"], built["init"])
    return out


@pytest.fixture(scope="module")
def evaluated(runs, tmp_path_factory):
    """``evaluate_runs`` over both runs, with figures."""
    out_dir = tmp_path_factory.mktemp("eval")
    result = evaluate_runs([runs["proposed"][0], runs["random"][0]], episodes=EPISODES, seed=SEED, out_dir=out_dir)
    return result, out_dir


def _tensors_equal(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k


# ---------------------------------------------------------------- loading


def test_load_trained_restores_the_trained_weights(runs):
    run_dir, trained, init = runs["proposed"]
    for path in (run_dir, run_dir / "checkpoints" / "last.pt"):
        cfg, method = load_trained(path)
        assert cfg.method.name == "proposed" and cfg.env.n_agents == M
        _tensors_equal(method.state_dict()["loss"], trained.state_dict()["loss"])
        got = greedy_rollout(cfg, method, episodes=4, seed=3)
        want = greedy_rollout(cfg, trained, episodes=4, seed=3)
        assert torch.equal(got["agents", "action"], want["agents", "action"])
    # training changed the actor, so the restored weights are not the initial ones
    assert any(not torch.equal(init["loss"][k], v) for k, v in method.state_dict()["loss"].items()
               if k.startswith("actor_network_params"))


def test_untrained_like_is_the_network_as_built_by_train(runs):
    run_dir, _, init = runs["proposed"]
    cfg, _ = load_trained(run_dir)
    torch.manual_seed(99)
    before = torch.get_rng_state()
    fresh = untrained_like(cfg)
    assert torch.equal(torch.get_rng_state(), before)  # the caller's RNG is left alone
    _tensors_equal(fresh.state_dict()["loss"], init["loss"])


def test_random_run_loads_without_a_policy(runs):
    cfg, method = load_trained(runs["random"][0])
    assert cfg.method.name == "random" and method.eval_policy is None


# ---------------------------------------------------------------- rollouts


def test_greedy_rollouts_share_the_worlds_and_are_deterministic(runs):
    cfg, trained = load_trained(runs["proposed"][0])
    a = greedy_rollout(cfg, trained, episodes=5, seed=11)
    b = greedy_rollout(cfg, None, episodes=5, seed=11)
    c = greedy_rollout(cfg, trained, episodes=5, seed=11)
    assert a.batch_size == torch.Size([5, T])
    assert torch.equal(a["agents", "action"], c["agents", "action"])
    assert not torch.equal(a["agents", "action"], b["agents", "action"])
    # the worlds do not depend on the actions: UEs, services, UE walks and non-agent failures
    for key in ("ue_pos", "ue_service"):
        assert torch.equal(a["info", key], b["info", key]) and torch.equal(a["next", "info", key], b["next", "info", key])
    assert torch.equal(a["next", "info", "uav_active"][..., M:], b["next", "info", "uav_active"][..., M:])
    assert torch.equal(a["info", "step"][:, 0], torch.zeros(5, 1, dtype=torch.long))  # t = 0: after reset
    # random actions are reproducible from the seed
    assert torch.equal(b["agents", "action"], greedy_rollout(cfg, None, episodes=5, seed=11)["agents", "action"])
    assert not torch.equal(b["info", "ue_pos"], greedy_rollout(cfg, None, episodes=5, seed=12)["info", "ue_pos"])


# ---------------------------------------------------------------- evaluate_runs


def test_evaluate_runs_result_layout(runs, evaluated):
    result, _ = evaluated
    assert [(g.env, g.method) for g in result.groups] == [("pomdp", "proposed"), ("pomdp", "random")]
    for g in result.groups:
        assert g.key == f"pomdp/{g.method}" and g.learns == (g.method == "proposed")
        assert g.runs == [str(runs[g.method][0])] and g.skipped == []
        assert set(g.metrics) == set(METRICS)
        assert all(math.isfinite(v.mean) and v.ci >= 0 for v in g.metrics.values())
        assert set(g.per_run) == set(METRICS)  # one run: its mean is the pooled mean
        assert all(g.per_run[n] == pytest.approx([g.metrics[n].mean]) for n in METRICS)
        assert g.table_iv.t == [0, 5]  # T = 8 is not a multiple of 5
        assert len(g.table_iv.agents) == len(g.table_iv.nonagents) == 2
        assert len(g.per_agent_return) == len(g.per_agent_qos) == M
        assert len(g.energy_curve) == T + 1 and g.energy_curve[0] == 1.0
    proposed, random = result.groups
    assert isinstance(proposed.energy, EnergyGain) and len(proposed.energy_curve_untrained) == T + 1
    assert random.energy is None and random.energy_curve_untrained is None


@pytest.mark.parametrize("name", ["proposed", "random"])
def test_metrics_match_the_training_logs_definitions(runs, evaluated, name):
    """Means equal ``episode_metrics`` (the ``eval/`` metrics of training) on the same rollout."""
    g = evaluated[0].group("pomdp", name)
    cfg, method = load_trained(runs[name][0])
    rollout = greedy_rollout(cfg, method, episodes=EPISODES, seed=SEED)
    ref = episode_metrics(rollout, M)
    for metric in METRICS:
        assert g.metrics[metric].mean == pytest.approx(ref[metric], rel=1e-5, abs=1e-6), metric
    # and, from the raw rollout by hand: return, support rate, the agents' final battery
    reward, info = rollout["next", "agents", "reward"], rollout["next", "info"]
    by_hand = {"return": sum(float(reward[e, t, m, 0]) for e in range(EPISODES) for t in range(T) for m in range(M)) / EPISODES,
               "support_rate": sum(float(info["support_rate"][e, t, 0]) for e in range(EPISODES) for t in range(T)) / (EPISODES * T),
               "energy_final": sum(float(info["energy"][e, T - 1, m]) for e in range(EPISODES) for m in range(M)) / (EPISODES * M)}
    for metric, want in by_hand.items():
        assert g.metrics[metric].mean == pytest.approx(want, rel=1e-5, abs=1e-6), metric
    for m in range(M):
        assert g.per_agent_return[m].mean == pytest.approx(ref[f"return_agent{m}"], rel=1e-5, abs=1e-6)
    # per-agent QoS: agent m's served QoS summed over UEs and steps, recounted by hand
    info = rollout["next", "info"]
    for m in range(M):
        per_ep = [sum(float(info["qos"][e, t, n]) for t in range(T) for n in range(info["qos"].shape[-1])
                      if int(info["serving_uav"][e, t, n]) == m) for e in range(EPISODES)]
        assert g.per_agent_qos[m].mean == pytest.approx(sum(per_ep) / EPISODES, rel=1e-5, abs=1e-6)


def test_table_iv_is_an_independent_recount_of_serving_uav(runs, evaluated):
    tab = evaluated[0].group("pomdp", "proposed").table_iv
    cfg, method = load_trained(runs["proposed"][0])
    rollout = greedy_rollout(cfg, method, episodes=EPISODES, seed=SEED)

    def serving_at(e, t):  # t = 0 from the root (after reset), t >= 1 after step t
        src = rollout["info", "serving_uav"][e, 0] if t == 0 else rollout["next", "info", "serving_uav"][e, t - 1]
        return [int(j) for j in src]

    agents = {t: [sum(0 <= j < M for j in serving_at(e, t)) for e in range(EPISODES)] for t in range(T + 1)}
    nonagents = {t: [sum(j >= M for j in serving_at(e, t)) for e in range(EPISODES)] for t in range(T + 1)}
    for i, t in enumerate(tab.t):
        assert tab.agents[i] == pytest.approx(sum(agents[t]) / EPISODES)
        assert tab.nonagents[i] == pytest.approx(sum(nonagents[t]) / EPISODES)
    assert tab.total_agents == pytest.approx(sum(map(sum, agents.values())) / (EPISODES * (T + 1)))
    assert tab.total_nonagents == pytest.approx(sum(map(sum, nonagents.values())) / (EPISODES * (T + 1)))
    # every state t = 0..T, not only the listed rows
    by_agents, by_nonagents, per_agent = served_counts(rollout, M)
    assert by_agents.tolist() == [[agents[t][e] for t in range(T + 1)] for e in range(EPISODES)]
    assert by_nonagents.tolist() == [[nonagents[t][e] for t in range(T + 1)] for e in range(EPISODES)]
    assert torch.equal(per_agent.sum(-1), by_agents)
    assert states(rollout)["step"][..., 0].tolist() == [list(range(T + 1))] * EPISODES
    # the counts agree with support_rate (agents and non-agents together, N = 5 UEs)
    support = rollout["next", "info", "support_rate"][:, 4, 0]
    assert [a + n for a, n in zip(agents[5], nonagents[5])] == [round(5 * float(s)) for s in support]


def test_energy_gain_against_the_untrained_network(runs, evaluated):
    e = evaluated[0].group("pomdp", "proposed").energy
    cfg, _ = load_trained(runs["proposed"][0])
    energy = greedy_rollout(cfg, untrained_like(cfg), episodes=EPISODES, seed=SEED)["next", "info", "energy"]  # [E, T, M]
    untrained_final = sum(float(energy[ep, T - 1, m]) for ep in range(EPISODES) for m in range(M)) / (EPISODES * M)
    untrained_mean = float(energy.double().mean())
    assert e.untrained_final == pytest.approx(untrained_final, rel=1e-5)
    assert e.untrained_mean == pytest.approx(untrained_mean, rel=1e-5)
    assert e.gain_final_pct == pytest.approx(100 * (e.trained_final - untrained_final) / untrained_final, rel=1e-4)
    m = evaluated[0].group("pomdp", "proposed").metrics
    assert e.trained_final == pytest.approx(m["energy_final"].mean) and e.trained_mean == pytest.approx(m["energy_mean"].mean)
    assert energy_gain_pct(0.6, 0.2) == pytest.approx(200.0)
    assert energy_gain_pct(0.18, 0.24) == pytest.approx(-25.0)
    assert energy_gain_pct(0.3, 0.0) is None


def test_runs_of_a_group_are_pooled_over_episodes(runs):
    one = evaluate_runs([runs["random"][0]], episodes=3, seed=5).group("pomdp", "random")
    two = evaluate_runs([runs["random"][0]] * 2, episodes=3, seed=5).group("pomdp", "random")
    assert len(two.runs) == 2
    assert two.metrics["return"].mean == pytest.approx(one.metrics["return"].mean)
    assert two.per_run["return"] == pytest.approx(one.per_run["return"] * 2)  # one mean per run
    assert two.metrics["return"].ci < one.metrics["return"].ci or one.metrics["return"].ci == 0


def test_a_reference_method_acts_with_its_own_policy_and_has_no_untrained_baseline(tmp_path):
    train(compose_cfg("method=spread"), tmp_path / "spread")
    g = evaluate_runs([tmp_path / "spread"], episodes=3, seed=5).group("pomdp", "spread")
    assert g.runs and not g.learns and g.energy is None and g.energy_curve_untrained is None
    cfg, method = load_trained(tmp_path / "spread")
    ref = episode_metrics(greedy_rollout(cfg, method, episodes=3, seed=5), M)
    assert g.metrics["return"].mean == pytest.approx(ref["return"], rel=1e-5)
    rand = episode_metrics(greedy_rollout(cfg, None, episodes=3, seed=5), M)
    assert g.metrics["return"].mean != pytest.approx(rand["return"])  # the formation, not random actions


# ---------------------------------------------------------------- figures


def test_every_figure_is_a_valid_image_of_the_expected_size(runs, evaluated):
    result, out_dir = evaluated
    figs = {(g.method, kind): path for g in result.groups for kind, path in g.figures.items()}
    kinds = ("energy", "map", "altitude", "per_agent", "served", "episode_gif")
    assert set(figs) == {(m, k) for m in ("proposed", "random") for k in kinds}
    sizes = {"energy": plots.ENERGY_SIZE, "altitude": plots.ALTITUDE_SIZE, "per_agent": plots.PER_AGENT_SIZE,
             "served": plots.SERVED_SIZE, "map": plots.map_grid_size(len(plots.map_grid_times(T)))}
    for name, path in figs.items():
        assert path.is_file() and path.stat().st_size > 1000 and path.parent == out_dir, name
        kind = name[1]
        if kind == "episode_gif":
            with Image.open(path) as im:
                assert im.format == "GIF" and im.size == plots.pixel_size(plots.FRAME_SIZE, plots.GIF_DPI)
                assert im.n_frames == T + 1
            continue
        with Image.open(path) as im:
            assert im.format == "PNG"
        img = mpimg.imread(path)
        w, h = plots.pixel_size(sizes[kind])
        assert img.shape[:2] == (h, w), name
        assert img[..., :3].std() > 0.01, f"{name} is blank"


def test_episode_frames_are_logged_to_the_runs_tensorboard(runs, evaluated):
    acc = EventAccumulator(str(runs["proposed"][0] / "tb"), size_guidance={"images": 0})
    acc.Reload()
    assert "eval/episode_frames" in acc.Tags()["images"]
    event = acc.Images("eval/episode_frames")[-1]
    assert event.step == 8 and event.width > 0 and event.height > 0  # at the checkpoint's episode count


# ---------------------------------------------------------------- bad inputs


@pytest.fixture(scope="module")
def bad_runs(runs, tmp_path_factory):
    """Bad run dirs / files: missing, no checkpoint, truncated, not a checkpoint (text, foreign torch file)."""
    root = tmp_path_factory.mktemp("bad")
    good = runs["proposed"][0]
    no_ckpt = root / "no_ckpt"
    no_ckpt.mkdir()
    shutil.copy(good / "config.yaml", no_ckpt / "config.yaml")
    truncated = root / "truncated"
    (truncated / "checkpoints").mkdir(parents=True)
    shutil.copy(good / "config.yaml", truncated / "config.yaml")
    data = (good / "checkpoints" / "last.pt").read_bytes()
    (truncated / "checkpoints" / "last.pt").write_bytes(data[: len(data) // 2])
    text = root / "notes.pt"
    text.write_text("not a checkpoint\n")
    foreign = root / "tensor.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    return {"missing": (root / "missing", FileNotFoundError, root / "missing"),
            "no_ckpt": (no_ckpt, FileNotFoundError, no_ckpt / "checkpoints" / "last.pt"),
            "truncated": (truncated, ValueError, truncated / "checkpoints" / "last.pt"),
            "text": (text, ValueError, text), "foreign": (foreign, ValueError, foreign)}


@pytest.mark.parametrize("which", ["missing", "no_ckpt", "truncated", "text", "foreign"])
def test_bad_inputs_give_a_clear_error_naming_the_file(bad_runs, which):
    path, error, named = bad_runs[which]
    with pytest.raises(error) as info:
        load_trained(path)
    assert str(named) in str(info.value)


def test_evaluate_runs_skips_bad_runs_and_evaluates_the_rest(runs, bad_runs):
    good = runs["proposed"][0]
    bad = [v[0] for v in bad_runs.values()]
    result = evaluate_runs([good, *bad], episodes=2, seed=1)
    g = result.group("pomdp", "proposed")
    assert g.runs == [str(good)] and g.metrics
    # the two bad run dirs with a config.yaml join their group; the others are unknown
    assert {p for p, _ in g.skipped} == {str(bad_runs["no_ckpt"][0]), str(bad_runs["truncated"][0])}
    unknown = result.group("unknown", "unknown")
    assert len(result.groups) == 2 and result.evaluated == [g]
    assert unknown.runs == [] and unknown.metrics == {} and unknown.table_iv is None
    assert {p for p, _ in unknown.skipped} == {str(bad_runs[k][0]) for k in ("missing", "text", "foreign")}
    for _, reason in g.skipped + unknown.skipped:
        assert reason
    assert g.figures == {} and unknown.figures == {}  # no out_dir


# ---------------------------------------------------------------- command line


def test_cli_prints_the_tables_and_writes_figures_and_json(runs, tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("evaluate_cli", REPO / "scripts" / "evaluate.py")
    cli = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli)
    out = tmp_path / "out"
    rc = cli.main([str(runs["random"][0]), str(tmp_path / "missing"), "--episodes", "3", "--seed", "7", "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    for needle in ("## Metrics", "## Table IV", "| 0 |", "| 5 |", "+231.6 %", "+25.02 %", "| pomdp/random | b3 |",
                   "## Skipped runs", "missing"):
        assert needle in text, needle
    data = json.loads((out / "evaluation.json").read_text())
    assert data["groups"]["pomdp/random"]["table_iv"]["t"] == [0, 5]
    figures = data["groups"]["pomdp/random"]["figures"]
    assert all(Path(p).is_file() for p in figures.values()) and len(figures) == 6
