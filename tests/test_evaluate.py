"""Greedy evaluation of trained runs (uavmarl.evaluation.records.evaluate, its views in
uavmarl.evaluation.views, its figures, scripts/results.py episode) on tiny trained checkpoints:
loading, the untrained baseline, shared worlds, the results table's metrics and Table IV against
independent recounts of raw rollouts, the energy gain, every figure's file, bad inputs, and the
CLI.

The runs are 8 episodes (2 iterations of 4 worlds; updates in the second) on a 3-agent,
1-non-agent, 5-UE world of 8 steps, so Table IV has t = 0, 5.
"""
from __future__ import annotations

import copy
import math
import shutil
from types import SimpleNamespace

import matplotlib.image as mpimg
import pandas as pd
import pytest
import torch
from hydra import compose, initialize_config_dir
from PIL import Image
from repo import REPO, run_script

import uavmarl.training.loop as loop
from uavmarl.envs.metrics import episode_metrics, served_counts, states
from uavmarl.evaluation import plots_episode as plots
from uavmarl.evaluation import views
from uavmarl.evaluation.figures import episode_figures, group_figures
from uavmarl.evaluation.records import evaluate, play
from uavmarl.evaluation.views import GROUP, energy_gain_pct
from uavmarl.training import train
from uavmarl.training.factory import load_trained, untrained_like

M, K, T = 3, 1, 8
EPISODES, SEED = 6, 4321
TINY = [
    "num_envs=4", "trainer.episodes=8", "trainer.updates_per_batch=2", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=5", f"env.n_agents={M}", f"env.n_nonagents={K}", f"env.episode_steps={T}",
    "env.name=tiny",  # a world named by hand keeps its name (docs/model.md section 2.11)
]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


ENV = "tiny"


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
    """``evaluate`` over both runs, and its figures: ``(records, figures, out_dir)``."""
    out_dir = tmp_path_factory.mktemp("eval")
    records = evaluate([runs["proposed"][0], runs["random"][0]], episodes=EPISODES, seed=SEED)
    return records, group_figures(records.episodes, records.steps, out_dir), out_dir


METRICS = ("return", "support_rate", "qos_total", "overlap", "energy_mean", "energy_final", "discharged")


def over_seeds(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per group (``env``, ``method``): the mean over its runs of each run's mean of each metric, and
    its 95 % t half-width over the runs (NaN with one run), columns ``(metric, mean|ci95)``."""
    ci = lambda v: views.ci95(v) if v.notna().sum() > 1 else math.nan  # noqa: E731
    return views.per_run(episodes).groupby(GROUP)[list(METRICS)].agg(["mean", ("ci95", ci)])


def pooled_of(records, method: str):
    """The means and CIs over seeds of one group, a row indexed ``(metric, mean|ci95)``."""
    return over_seeds(records.episodes).loc[(ENV, method)]


def greedy_rollout(cfg, method, *, episodes: int, seed: int):
    """One greedy episode per world through ``play`` on the real view (``method=None``: uniform random actions)."""
    return play(cfg, method or SimpleNamespace(eval_policy=None), episodes=episodes, seed=seed)[0]


def _tensors_equal(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert torch.equal(a[k], b[k]), k


# ---------------------------------------------------------------- loading


def test_load_trained_restores_the_trained_weights(runs):
    run_dir, trained, init = runs["proposed"]
    for path in (run_dir, run_dir / "checkpoints" / "last.pt"):
        cfg, method, _ = load_trained(path)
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
    cfg, *_ = load_trained(run_dir)
    torch.manual_seed(99)
    before = torch.get_rng_state()
    fresh = untrained_like(cfg)
    assert torch.equal(torch.get_rng_state(), before)  # the caller's RNG is left alone
    _tensors_equal(fresh.state_dict()["loss"], init["loss"])


def test_a_checkpoint_of_another_optimiser_layout_still_evaluates(runs, tmp_path):
    """Evaluation loads the networks alone: a checkpoint whose optimiser holds a parameter more (an
    older layout) gives the same greedy actions, while a resume's full load refuses it."""
    run_dir, trained, _ = runs["proposed"]
    state = torch.load(run_dir / "checkpoints" / "last.pt", weights_only=True)
    group = state["method"]["optimizer"]["param_groups"][0]
    group["params"] = [*group["params"], max(p for g in state["method"]["optimizer"]["param_groups"] for p in g["params"]) + 1]
    (tmp_path / "checkpoints").mkdir()
    torch.save(state, tmp_path / "checkpoints" / "last.pt")
    cfg, method, _ = load_trained(tmp_path)
    want = greedy_rollout(cfg, trained, episodes=3, seed=3)["agents", "action"]
    assert torch.equal(greedy_rollout(cfg, method, episodes=3, seed=3)["agents", "action"], want)
    with pytest.raises(ValueError, match="parameter group"):
        untrained_like(cfg).load_state_dict(state["method"])


def test_random_run_loads_without_a_policy(runs):
    cfg, method, _ = load_trained(runs["random"][0])
    assert cfg.method.name == "random" and method.eval_policy is None


# ---------------------------------------------------------------- rollouts


def test_greedy_rollouts_share_the_worlds_and_are_deterministic(runs):
    cfg, trained, _ = load_trained(runs["proposed"][0])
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


# ---------------------------------------------------------------- the results table and its views


def test_results_table_layout(runs, evaluated):
    records = evaluated[0]
    assert records.groups == [(ENV, "proposed"), (ENV, "random")] and records.skipped.empty
    ep, st = records.episodes, records.steps
    # trained on every requested view (the real one), the untrained network for the learning method only
    assert ep.groupby(["method", "policy", "view"]).size().to_dict() == {
        ("proposed", "trained", "real"): EPISODES, ("proposed", "untrained", "real"): EPISODES, ("random", "trained", "real"): EPISODES}
    assert set(ep["run"]) == {str(runs["proposed"][0]), str(runs["random"][0])}
    assert ep.groupby("method")["learns"].first().to_dict() == {"proposed": True, "random": False}
    assert (ep["checkpoint_episodes"] == 8).all() and (ep["worlds_seed"] == SEED).all()
    assert {*METRICS, *(f"return_agent{m}" for m in range(M)), *(f"qos_agent{m}" for m in range(M))} <= set(ep)
    assert st.groupby(["method", "policy"]).size().to_dict() == {  # one row per state: the means over the episodes
        ("proposed", "trained"): T + 1, ("proposed", "untrained"): T + 1, ("random", "trained"): T + 1}
    assert sorted(st["t"].unique()) == list(range(T + 1))
    assert (st[st["t"] == 0]["energy"] == 1.0).all()
    stats = over_seeds(ep)
    # one run each: no interval over seeds, and the group's mean is the run's
    assert all(math.isfinite(stats.loc[g][(n, "mean")]) and math.isnan(stats.loc[g][(n, "ci95")]) for g in records.groups for n in METRICS)
    runs_ = views.per_run(ep)
    for g in records.groups:
        one = runs_[(runs_["env"] == g[0]) & (runs_["method"] == g[1])]
        assert len(one) == 1 and all(one[n].iloc[0] == pytest.approx(stats.loc[g][(n, "mean")]) for n in METRICS)


@pytest.mark.parametrize("name", ["proposed", "random"])
def test_metrics_match_the_training_logs_definitions(runs, evaluated, name):
    """Means equal ``episode_metrics`` (the ``eval/`` metrics of training) on the same rollout."""
    g = pooled_of(evaluated[0], name)
    cfg, method, _ = load_trained(runs[name][0])
    rollout = greedy_rollout(cfg, method, episodes=EPISODES, seed=SEED)
    ref = episode_metrics(rollout, M)
    for metric in METRICS:
        assert g[(metric, "mean")] == pytest.approx(ref[metric], rel=1e-5, abs=1e-6), metric
    # and, from the raw rollout by hand: return, support rate, the agents' final battery
    reward, info = rollout["next", "agents", "reward"], rollout["next", "info"]
    by_hand = {"return": sum(float(reward[e, t, m, 0]) for e in range(EPISODES) for t in range(T) for m in range(M)) / EPISODES,
               "support_rate": sum(float(info["support_rate"][e, t, 0]) for e in range(EPISODES) for t in range(T)) / (EPISODES * T),
               "energy_final": sum(float(info["energy"][e, T - 1, m]) for e in range(EPISODES) for m in range(M)) / (EPISODES * M)}
    for metric, want in by_hand.items():
        assert g[(metric, "mean")] == pytest.approx(want, rel=1e-5, abs=1e-6), metric
    agents = views.per_agent(evaluated[0].episodes).loc[(ENV, name)]
    for m in range(M):
        assert agents.loc[m][("return", "mean")] == pytest.approx(ref[f"return_agent{m}"], rel=1e-5, abs=1e-6)
    # per-agent QoS: agent m's served QoS summed over UEs and steps, recounted by hand
    for m in range(M):
        per_ep = [sum(float(info["qos"][e, t, n]) for t in range(T) for n in range(info["qos"].shape[-1])
                      if int(info["serving_uav"][e, t, n]) == m) for e in range(EPISODES)]
        assert agents.loc[m][("qos", "mean")] == pytest.approx(sum(per_ep) / EPISODES, rel=1e-5, abs=1e-6)


def test_table_iv_is_an_independent_recount_of_serving_uav(runs, evaluated):
    tab = views.served(evaluated[0].steps).loc[(ENV, "proposed")]  # index t = 0..T
    cfg, method, _ = load_trained(runs["proposed"][0])
    rollout = greedy_rollout(cfg, method, episodes=EPISODES, seed=SEED)

    def serving_at(e, t):  # t = 0 from the root (after reset), t >= 1 after step t
        src = rollout["info", "serving_uav"][e, 0] if t == 0 else rollout["next", "info", "serving_uav"][e, t - 1]
        return [int(j) for j in src]

    agents = {t: [sum(0 <= j < M for j in serving_at(e, t)) for e in range(EPISODES)] for t in range(T + 1)}
    nonagents = {t: [sum(j >= M for j in serving_at(e, t)) for e in range(EPISODES)] for t in range(T + 1)}
    assert list(tab.index) == list(range(T + 1))
    for t in range(T + 1):
        assert tab.at[t, "agents"] == pytest.approx(sum(agents[t]) / EPISODES)
        assert tab.at[t, "nonagents"] == pytest.approx(sum(nonagents[t]) / EPISODES)
        assert sum(tab.at[t, f"agent{m}"] for m in range(M)) == pytest.approx(tab.at[t, "agents"])
    assert tab["agents"].mean() == pytest.approx(sum(map(sum, agents.values())) / (EPISODES * (T + 1)))
    # every state t = 0..T, not only the listed rows
    by_agents, by_nonagents, per_agent = served_counts(rollout, M)
    assert by_agents.tolist() == [[agents[t][e] for t in range(T + 1)] for e in range(EPISODES)]
    assert by_nonagents.tolist() == [[nonagents[t][e] for t in range(T + 1)] for e in range(EPISODES)]
    assert torch.equal(per_agent.sum(-1), by_agents)
    assert states(rollout)["step"][..., 0].tolist() == [list(range(T + 1))] * EPISODES
    # the counts agree with support_rate (agents and non-agents together, N = 5 UEs)
    support = rollout["next", "info", "support_rate"][:, 4, 0]
    assert [a + n for a, n in zip(agents[5], nonagents[5])] == [round(5 * float(s)) for s in support]


def test_table_iv_stops_at_the_groups_shortest_episode():
    """Two runs of a group with 8 and 5 steps: the per-step means end at t = 5, over both runs."""
    rows = [{"env": "pomdp", "method": "m", "run": run, "policy": "trained", "view": "real", "episode": 0, "t": t,
             "served_by_agents": float(t + k), "served_by_nonagents": 1.0, "energy": 1.0 - t / 10}
            for k, (run, steps) in enumerate((("a", 8), ("b", 5))) for t in range(steps + 1)]
    tab = views.served(pd.DataFrame(rows)).loc[("pomdp", "m")]
    assert list(tab.index) == list(range(6))
    assert tab["agents"].tolist() == [t + 0.5 for t in range(6)]


def test_energy_gain_against_the_untrained_network(runs, evaluated):
    e = views.energy(evaluated[0].episodes).loc[(ENV, "proposed")]
    cfg, *_ = load_trained(runs["proposed"][0])
    energy = greedy_rollout(cfg, untrained_like(cfg), episodes=EPISODES, seed=SEED)["next", "info", "energy"]  # [E, T, M]
    untrained_final = sum(float(energy[ep, T - 1, m]) for ep in range(EPISODES) for m in range(M)) / (EPISODES * M)
    untrained_mean = float(energy.double().mean())
    assert e["untrained_final"] == pytest.approx(untrained_final, rel=1e-5)
    assert e["untrained_mean"] == pytest.approx(untrained_mean, rel=1e-5)
    assert e["gain_final_pct"] == pytest.approx(100 * (e["trained_final"] - untrained_final) / untrained_final, rel=1e-4)
    m = pooled_of(evaluated[0], "proposed")
    assert e["trained_final"] == pytest.approx(m[("energy_final", "mean")])
    assert e["trained_mean"] == pytest.approx(m[("energy_mean", "mean")])
    assert math.isnan(views.energy(evaluated[0].episodes).loc[(ENV, "random")]["untrained_final"])
    assert energy_gain_pct(0.6, 0.2) == pytest.approx(200.0)
    assert energy_gain_pct(0.18, 0.24) == pytest.approx(-25.0)
    assert math.isnan(energy_gain_pct(0.3, 0.0))


def test_the_seed_is_the_unit_of_a_groups_interval(runs, tmp_path):
    copy_of = tmp_path / "random_copy"
    shutil.copytree(runs["random"][0], copy_of)
    one = evaluate([runs["random"][0]], episodes=3, seed=5)
    two = evaluate([runs["random"][0], copy_of], episodes=3, seed=5)
    a, b = pooled_of(one, "random"), pooled_of(two, "random")
    assert b[("return", "mean")] == pytest.approx(a[("return", "mean")])
    assert views.per_run(two.episodes)["return"].tolist() == pytest.approx([a[("return", "mean")]] * 2)  # one mean per run
    # one run: no interval; two runs with the same episodes: their means agree, so the interval is 0,
    # however much the episodes themselves differ
    assert math.isnan(a[("return", "ci95")]) and b[("return", "ci95")] == pytest.approx(0.0, abs=1e-9)
    assert one.episodes.query("view == 'real'")["return"].std() > 0
    assert views.ci95(pd.Series([1.0, 3.0])) == pytest.approx(12.7062047 * 1.0)  # t(0.975, 1) s / sqrt(2), s = sqrt(2)
    assert views.ci95(pd.Series([2.0])) == 0.0 and math.isnan(views.ci95(pd.Series([], dtype=float)))


def test_a_reference_method_acts_with_its_own_policy_and_has_no_untrained_baseline(tmp_path):
    train(compose_cfg("method=spread"), tmp_path / "spread")
    records = evaluate([tmp_path / "spread"], episodes=3, seed=5)
    assert records.groups == [(ENV, "spread")] and set(records.episodes["policy"]) == {"trained"}
    assert not records.episodes["learns"].any()
    cfg, method, _ = load_trained(tmp_path / "spread")
    ref = episode_metrics(greedy_rollout(cfg, method, episodes=3, seed=5), M)
    got = pooled_of(records, "spread")[("return", "mean")]
    assert got == pytest.approx(ref["return"], rel=1e-5)
    rand = episode_metrics(greedy_rollout(cfg, None, episodes=3, seed=5), M)
    assert got != pytest.approx(rand["return"])  # the formation, not random actions
    # without its checkpoint, it is rebuilt from its config.yaml and plays the same episodes
    (tmp_path / "spread" / "checkpoints" / "last.pt").unlink()
    again = evaluate([tmp_path / "spread"], episodes=3, seed=5)
    assert pooled_of(again, "spread")[("return", "mean")] == pytest.approx(got)


# ---------------------------------------------------------------- figures


def pixel_size(size: tuple[float, float], dpi: int = plots.DPI) -> tuple[int, int]:
    """``(width, height)`` in pixels of a figure of ``size`` inches at ``dpi``."""
    return int(round(size[0] * dpi)), int(round(size[1] * dpi))


def _check_image(path, size, name):
    with Image.open(path) as im:
        assert im.format == "PNG"
    img = mpimg.imread(path)
    w, h = pixel_size(size)
    assert img.shape[:2] == (h, w), name
    assert img[..., :3].std() > 0.01, f"{name} is blank"


def test_every_figure_is_a_valid_image_of_the_expected_size(runs, evaluated, tmp_path):
    _, figures, out_dir = evaluated
    figs = {(method, kind): path for (_, method), fig in figures.items() for kind, path in fig.items()}
    assert set(figs) == {(m, k) for m in ("proposed", "random") for k in ("energy", "per_agent", "served")}
    sizes = {"energy": plots.ENERGY_SIZE, "per_agent": plots.PER_AGENT_SIZE, "served": plots.SERVED_SIZE,
             "altitude": plots.ALTITUDE_SIZE, "map": plots.map_grid_size(len(plots.map_grid_times(T)))}
    for name, path in figs.items():
        assert path.is_file() and path.stat().st_size > 1000 and path.parent == out_dir, name
        _check_image(path, sizes[name[1]], name)
    episode = episode_figures(runs["proposed"][0], tmp_path)
    assert set(episode) == {"map", "altitude", "episode_gif"}
    with Image.open(episode["episode_gif"]) as im:
        assert im.format == "GIF" and im.size == pixel_size(plots.FRAME_SIZE, plots.GIF_DPI) and im.n_frames == T + 1
    for kind in ("map", "altitude"):
        _check_image(episode[kind], sizes[kind], kind)


def test_evaluation_writes_nothing_into_a_training_run(runs, tmp_path):
    run = runs["proposed"][0]
    before = {p: p.stat().st_mtime_ns for p in run.rglob("*")}
    records = evaluate([run], episodes=2, seed=3)
    group_figures(records.episodes, records.steps, tmp_path / "figures")
    episode_figures(run, tmp_path / "episode")
    assert {p: p.stat().st_mtime_ns for p in run.rglob("*")} == before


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


def test_evaluate_skips_bad_runs_and_evaluates_the_rest(runs, bad_runs):
    good = runs["proposed"][0]
    bad = [v[0] for v in bad_runs.values()]
    records = evaluate([good, *bad], episodes=2, seed=1)
    assert records.groups == [(ENV, "proposed")] and set(records.episodes["run"]) == {str(good)}
    skipped = records.skipped.set_index("run")
    # the two bad run dirs with a config.yaml keep their group; the others are unknown
    assert set(skipped.index) == {str(p) for p in bad}
    assert {p for p in skipped.index if skipped.at[p, "method"] == "proposed"} == {
        str(bad_runs["no_ckpt"][0]), str(bad_runs["truncated"][0])}
    assert {p for p in skipped.index if skipped.at[p, "method"] == "unknown"} == {
        str(bad_runs[k][0]) for k in ("missing", "text", "foreign")}
    for which, (path, _, named) in bad_runs.items():
        assert str(named) in skipped.at[str(path), "reason"], which


def test_a_run_with_another_number_of_agents_is_skipped_from_its_group(runs, tmp_path):
    train(compose_cfg("method=random", "env.n_agents=2"), tmp_path / "random2")
    records = evaluate([runs["random"][0], tmp_path / "random2"], episodes=2, seed=1)
    assert set(records.episodes["run"]) == {str(runs["random"][0])}
    assert records.skipped["reason"].tolist() == [f"2 agents, but the first run of {ENV}/random has {M}"]


def test_a_bad_view_is_refused():
    with pytest.raises(ValueError, match="views: each must be one of"):
        evaluate([], views=("mirrored",))


# ---------------------------------------------------------------- command line


@pytest.mark.slow
def test_cli_draws_one_test_world_of_a_run_and_names_a_bad_run(runs, tmp_path, capsys):
    assert run_script("results", "episode", str(runs["random"][0]), "--out", str(tmp_path)) == 0
    printed = capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiny_random_seed0_altitude.png", "tiny_random_seed0_episode.gif",
                                                          "tiny_random_seed0_map.png"]
    assert "map: " in printed and "episode_gif: " in printed
    assert run_script("results", "episode", str(tmp_path / "missing"), "--out", str(tmp_path)) == 2
    assert "missing" in capsys.readouterr().err
