"""The results table and its views (uavmarl.evaluation.records, .tables, scripts/results.py), the
run provenance, and the docs' headline numbers against what ``scripts/results.py tables`` prints
from the kept ``results/`` folders.

Tiny runs: 8 episodes of a 3-agent, 1-non-agent, 5-UE world of 8 steps.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml
from hydra import compose, initialize_config_dir
from repo import REPO, remember, run_script
from tensordict import TensorDict

from uavmarl.envs import UAVBSEnv
from uavmarl.evaluation import paper, shown, tables
from uavmarl.evaluation.records import VIEWS, LeaderViewPolicy, episode_rows, evaluate, leader_view, play
from uavmarl.evaluation.shown import label_of
from uavmarl.provenance import provenance
from uavmarl.run_dir import RunDir
from uavmarl.training import train
from uavmarl.training.factory import build_training

M, T = 3, 8
TINY = [
    "num_envs=4", "trainer.episodes=8", "trainer.updates_per_batch=2", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1", "trainer.final_eval_envs=2",
    "env.n_ues=5", f"env.n_agents={M}", "env.n_nonagents=1", f"env.episode_steps={T}",
    "env.name=tiny",  # a world named by hand keeps its name (docs/model.md section 2.11)
]


def compose_cfg(*overrides: str):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*TINY, *overrides])


def records_of(cfg, method, *, episodes: int, seed: int, view: str = "real") -> pd.DataFrame:
    rollout, policy = play(cfg, method, episodes=episodes, seed=seed, view=view)
    return episode_rows(rollout, policy, M)


def run_records(run_dir: Path, *, episodes: int, seed: int) -> pd.DataFrame:
    """What ``scripts/results.py collect`` evaluates of one run: every view of its trained policy and its untrained network."""
    return evaluate([run_dir], episodes=episodes, seed=seed, views=VIEWS).episodes.drop(columns="run")


def test_leader_view_replaces_only_the_others_rows():
    obs = torch.arange(3 * 4 * 2, dtype=torch.float32).reshape(3, 4, 2)  # E=3 worlds, M=4, D=2
    assert torch.equal(leader_view(obs, "real"), obs)
    shuffled = leader_view(obs, "shuffled")
    for e in range(3):
        assert torch.equal(shuffled[e, 3], obs[e, 3])  # the leader's own row is real
        assert torch.equal(shuffled[e, :3], obs[(e - 1) % 3, :3])  # the others: world e-1's, never its own
    zeroed = leader_view(obs, "zeroed")
    assert torch.equal(zeroed[:, :3], torch.zeros(3, 3, 2)) and torch.equal(zeroed[:, 3], obs[:, 3])
    with pytest.raises(ValueError, match="view"):
        LeaderViewPolicy(lambda td: td, "swapped")


def test_leader_view_policy_gives_the_view_to_the_leader_alone():
    """A policy whose every agent's action is (sum of all observations) mod 7: the followers act on the
    real sum, the leader on the sum of its view; ``changed`` is where the two differ."""
    def policy(td):
        s = td.get(("agents", "observation")).sum((-1, -2)).long() % 7
        td.set(("agents", "action"), s.unsqueeze(-1).expand(-1, 3).clone())
        return td

    obs = torch.tensor([[[1.0], [2.0], [3.0]], [[0.0], [0.0], [1.0]]])  # E=2, M=3, D=1; sums 6 and 1
    for view, leader in (("real", [6, 1]), ("zeroed", [3, 1]), ("shuffled", [(0 + 0 + 3) % 7, (1 + 2 + 1) % 7])):
        p = LeaderViewPolicy(policy, view)
        td = p(TensorDict({("agents", "observation"): obs}, batch_size=[2]))
        action = td.get(("agents", "action"))
        assert action[:, :2].tolist() == [[6, 6], [1, 1]], view
        assert action[:, 2].tolist() == leader, view
        assert p.changed[0][:, -1].tolist() == [a != r for a, r in zip(leader, [6, 1])], view
        assert not p.changed[0][:, :-1].any(), view  # without an actor net the followers never hear the view


def test_records_return_is_the_raw_reward_sum_and_a_dnn_leader_ignores_the_view():
    """The records' return recomputed from a separate rollout's raw rewards; an actor that reads
    only its own observation (``ctde_dnn``) acts alike on every view (the probe's control)."""
    cfg = compose_cfg("method=ctde_dnn")
    method = build_training(cfg).method
    real = records_of(cfg, method, episodes=3, seed=11)
    env = UAVBSEnv(cfg.env, num_envs=3, seed=11)
    from torchrl.envs.utils import ExplorationType, set_exploration_type
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(T, method.eval_policy, break_when_any_done=False)
    rewards = rollout.get(("next", "agents", "reward")).squeeze(-1)  # [E, T, M]
    torch.testing.assert_close(torch.tensor(real["return"].to_numpy()), rewards.sum((1, 2)), rtol=1e-5, atol=1e-4, check_dtype=False)
    for m in range(M):
        torch.testing.assert_close(torch.tensor(real[f"return_agent{m}"].to_numpy()), rewards[..., m].sum(1), rtol=1e-5, atol=1e-4, check_dtype=False)
    for view in ("shuffled", "zeroed"):
        other = records_of(cfg, method, episodes=3, seed=11, view=view)
        assert (other["leader_changed"] == 0).all()
        pd.testing.assert_series_equal(other["return"], real["return"])
    with pytest.raises(ValueError, match="at least 2 episodes"):
        records_of(cfg, method, episodes=1, seed=11, view="shuffled")


@pytest.mark.parametrize("method,moves", [("proposed", True), ("comp2", True), ("ctde_dnn", False)])
def test_the_views_reach_the_leaders_logits_exactly_when_its_actor_reads_the_others(method, moves):
    """A CommNet leader's logits move with its view of the others; a DNN leader's do not; the
    followers' logits never depend on the leader's view (they are computed on the real rows)."""
    cfg = compose_cfg(f"method={method}")
    net = build_training(cfg).method.actor.module[0].module  # the actor network: obs -> logits
    obs = torch.randn(5, M, UAVBSEnv(cfg.env, num_envs=1).observation_spec["agents", "observation"].shape[-1])
    real = net(obs)[:, -1]
    for view in ("shuffled", "zeroed"):
        assert (not torch.allclose(net(leader_view(obs, view))[:, -1], real)) == moves, view


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    """Two methods x two seeds of tiny training, collected into a results folder on 4 test worlds."""
    root = tmp_path_factory.mktemp("sweep")
    for m in ("proposed", "comp1"):
        for s in (0, 1):
            train(compose_cfg(f"method={m}", f"seed={s}"), root / f"{m}_{s}")
    dest = root.parent / (root.name + "_results")
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "collect", str(root), str(dest),
                          "--episodes", "4", "--seed", "5", "--threads", "1"], capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, out.stderr
    return root, dest


@pytest.mark.parametrize("threads", ["0", "-1", "two"])
def test_collect_refuses_a_thread_count_that_is_not_auto_or_positive(threads, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        run_script("results", "collect", str(tmp_path), str(tmp_path / "dest"), "--threads", threads)
    assert exit_.value.code == 2
    assert f"--threads: must be 'auto' or an integer >= 1, got '{threads}'" in capsys.readouterr().err


@pytest.mark.slow
def test_collect_keeps_the_small_files_and_no_checkpoint(collected):
    root, dest = collected
    for run in ("proposed_0", "proposed_1", "comp1_0", "comp1_1"):
        names = {p.name for p in (dest / run).iterdir()}
        assert names == {"config.yaml", "metrics.csv", "provenance.yaml", RunDir.EPISODES, RunDir.STEPS}, run
    df = tables.load(dest)
    assert set(df["view"]) == {"real", "shuffled", "zeroed"}
    assert len(df) == 4 * (3 + 1) * 4  # runs x (views of the trained network + the untrained one) x episodes
    steps = tables.load(dest, name=RunDir.STEPS)
    assert len(steps) == 4 * 2 * (T + 1)  # runs x (trained, untrained) x states t = 0..T
    # the same records as evaluating the run directly
    again = run_records(root / "proposed_1", episodes=4, seed=5)
    mine = df[df["run"] == "proposed_1"].drop(columns="run").reset_index(drop=True)
    pd.testing.assert_frame_equal(mine[again.columns], again, check_dtype=False, rtol=1e-5)


@pytest.mark.slow
def test_records_on_the_validation_worlds_are_the_trainers_final_evaluation(collected):
    """Scored on the trainer's own held-out worlds (``final_eval_seed``, ``final_eval_envs``), the
    results table's return is the ``final/return`` the trainer logged: one greedy evaluation, two paths."""
    root, _ = collected
    cfg = compose_cfg("method=proposed", "seed=0")
    table = run_records(root / "proposed_0", episodes=cfg.trainer.final_eval_envs, seed=cfg.trainer.final_eval_seed)
    logged = pd.read_csv(root / "proposed_0" / "metrics.csv")
    final = logged[logged["name"] == "final/return"]["value"].iloc[-1]
    assert table[(table["view"] == "real") & (table["policy"] == "trained")]["return"].mean() == pytest.approx(final, rel=1e-5)


@pytest.mark.slow
def test_tables_print_the_means_over_seeds_of_the_episode_means(collected):
    _, dest = collected
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "tables", str(dest)],
                         capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, out.stderr
    df = pd.concat(pd.read_csv(f) for f in dest.glob(f"*/{RunDir.EPISODES}"))
    real = df[(df["view"] == "real") & (df["policy"] == "trained")]
    for method, label in (("proposed", "Proposed"), ("comp1", "Comp1")):
        per_seed = real[real["method"] == method].groupby("seed")["return"].mean()
        row = next(line for line in out.stdout.splitlines() if line.startswith(f"| {label} | 2 |"))
        assert " / ".join(f"{v:.0f}" for v in per_seed) in row
        assert f"| {per_seed.mean():.0f} ± " in row
    # the probe's drop: the real minus the shuffled mean, seed by seed, averaged
    sh = df[(df["view"] == "shuffled") & (df["method"] == "proposed")].groupby("seed")["return"].mean()
    drop = (real[real["method"] == "proposed"].groupby("seed")["return"].mean() - sh).mean()
    comm = out.stdout[out.stdout.index("Does communication matter?"):]
    row = next(line for line in comm.splitlines() if line.startswith("| Proposed |"))
    assert f"| {drop:.1f} ± " in row
    assert "Made from:" in out.stdout
    assert out.stdout.startswith("Greedy evaluation per run: 4 episodes of seed 5 (not the test worlds); 4 runs.")  # trained only


@pytest.mark.slow
def test_the_report_of_a_collected_folder_shows_its_tables_and_figures(collected, tmp_path):
    """``results.py report`` on what ``collect`` wrote: the tables are those ``tables`` prints, every
    link is a file it drew, and Comp1's leader, which reads only its own row, is the probe's control
    (every drop exactly 0)."""
    _, dest = collected
    run = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "report", str(dest), "--out", str(tmp_path),
                          "--reps", "50"], capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    text = (tmp_path / "report.md").read_text()
    printed = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "tables", str(dest)],
                             capture_output=True, text=True, cwd=REPO).stdout
    headline = printed[printed.index("| method | seeds |"):printed.index("#### Per-agent")].strip()
    assert headline in text
    found = re.findall(r"\]\(([^)]+)\)", text)
    assert len(found) == 10 + 3 + 2 * 3 and all((tmp_path / link).is_file() for link in found)  # curves, rliable, groups
    for kind in ("served", "energy", "per_agent"):
        assert f"figures/tiny_proposed_{kind}.png" in found
    comm = text[text.index("## Does communication matter?"):]
    comp1 = next(line for line in comm.splitlines() if line.startswith("| Comp1 |"))
    assert all(c.strip() in ("0.0 ± 0.0", "-0.0 ± 0.0") for c in comp1.strip("|").split("|")[4:]), comp1
    energy = text[text.index("## Residual energy"):]
    assert "| tiny | Proposed |" in energy and "| tiny | Comp1 |" in energy  # the untrained network was collected


@pytest.mark.slow
def test_tables_of_several_folders_are_the_tables_of_their_runs_together(collected, tmp_path):
    """Proposed's runs in one folder and Comp1's in another print the sections of the folder that
    holds all four, the runs named after their folders, and each folder's commits; a method in two
    folders is refused (its seeds would be pooled across sweeps)."""
    _, dest = collected
    for m, folder in (("proposed", "a"), ("comp1", "b")):
        for s in (0, 1):
            shutil.copytree(dest / f"{m}_{s}", tmp_path / folder / f"{m}_{s}")

    def tables_of(*folders):
        return subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "tables", *map(str, folders)],
                              capture_output=True, text=True, cwd=REPO)
    one, two = tables_of(dest), tables_of(tmp_path / "a", tmp_path / "b")
    assert one.returncode == 0 and two.returncode == 0, one.stderr + two.stderr
    cut = "#### Every run"
    assert two.stdout[:two.stdout.index(cut)] == one.stdout[:one.stdout.index(cut)]
    assert "| `a/proposed_0` |" in two.stdout and "| `b/comp1_1` |" in two.stdout
    made = two.stdout[two.stdout.index("Made from:"):].splitlines()[1:]
    assert [line.split(":")[0] for line in made] == [f"- {tmp_path / 'a'}", f"- {tmp_path / 'b'}"]
    clash = tables_of(tmp_path / "a", dest)
    assert clash.returncode == 2 and f"proposed in tiny is in both {tmp_path / 'a'} and {dest}" in clash.stderr


def test_the_papers_orderings_are_tested_against_the_dueling_comp1_in_both_envs():
    """Runs of Comp1 with its dueling Q-network are named ``comp1_dueling``, apart from a plain DQN's:
    each of the paper's orderings of the return with Comp1 in it is tested against them too, in
    POMDP and in FOMDP, and the rest of a claim's row is the plain Comp1's claim."""
    rows = [dict(env=env, method=m, seed=s, run=f"{env}_{m}_{s}", view="real", episode=0, support_rate=0.9, **{"return": r + s})
            for env in ("pomdp", "fomdp") for m, r in (("proposed", 1000.0), ("comp1_dueling", 950.0), ("comp2", 990.0))
            for s in range(3)]
    out = "\n".join(tables.claims(pd.DataFrame(rows)))
    for env in ("POMDP", "FOMDP"):
        claimed = [c for c in paper.CLAIMS if c.env == env.lower() and c.metric == "return" and "comp1" in (c.higher, c.lower)]
        assert claimed
        for c in claimed:
            names = [label_of("comp1_dueling") if m == "comp1" else label_of(m) for m in (c.higher, c.lower)]
            assert f"| {env} | {names[0]} {c.relation} {names[1]} (return) | {c.source}; Comp1 with its dueling Q-network |" in out


@pytest.mark.slow
def test_tables_of_an_empty_folder_fail_clearly(tmp_path):
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "tables", str(tmp_path)],
                         capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 2 and "no run in this folder holds episodes.csv" in out.stderr


def test_seeds_for_a_gap_against_the_t_quantiles():
    # pooled s = 10: n = 3 gives 2 * 4.303 * 10 / 1.732 = 49.7 > 20; n = 5 gives 2 * 2.776 * 10 / 2.236 = 24.8;
    # n = 6: 2 * 2.571 * 10 / 2.449 = 21.0; n = 7: 2 * 2.447 * 10 / 2.646 = 18.5 <= 20
    from uavmarl.evaluation.stats import seeds_for_gap

    assert tables.GAP == 20
    assert seeds_for_gap([0.0, 10.0, 20.0], [5.0, 15.0, 25.0], tables.GAP) == "7"
    assert seeds_for_gap([1.0], [2.0, 3.0], tables.GAP) == "—"


def test_the_paired_view_differences_each_method_from_the_reference_seed_by_seed():
    # per run, the mean of its two episodes: Proposed 900 / 910 / 920, the variant 930 / 905 / 950 and a
    # seed 603 the reference lacks; differences +30 / -5 / +30: mean 18.33, sd 20.21, se 11.67,
    # t_{0.975, 2} = 4.303, half-width 50.2; the interval -31.9 to 68.5 holds 0
    runs = {("proposed", 600): 900, ("proposed", 601): 910, ("proposed", 602): 920,
            ("variant", 600): 930, ("variant", 601): 905, ("variant", 602): 950, ("variant", 603): 990}
    df = pd.DataFrame([{"env": "pomdp", "method": m, "seed": seed, "run": f"{m}_seed{seed}", "view": "real",
                        "episode": e, "return": ret + (10 if e else -10)} for (m, seed), ret in runs.items() for e in (0, 1)])
    shown.forget()
    remember(("proposed", "pomdp"))  # the reference by its label; the variant, unknown, by its name
    [row] = [line for line in tables.paired(df) if line.startswith("| POMDP")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1:6] == ["variant − Proposed", "3", "+30 / -5 / +30", "+18.3", "± 50.2"]
    assert cells[7:] == ["-5", "not separated at 3 seeds (within ± 69 at 95 %)"]
    assert tables.paired(df[df["method"] == "variant"])[0].startswith("(no method beside")


@pytest.mark.slow
def test_a_run_records_its_commit_and_versions(collected):
    root, _ = collected
    p = yaml.safe_load((root / "proposed_0" / "provenance.yaml").read_text())
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    assert p["commit"] == (head or None)
    assert isinstance(p["dirty"], bool) or p["commit"] is None
    assert p["versions"]["torch"] == torch.__version__
    import tensordict
    import torchrl
    assert p["versions"]["torchrl"] == torchrl.__version__ and p["versions"]["tensordict"] == tensordict.__version__


def test_provenance_outside_git_has_no_commit(tmp_path):
    p = provenance(tmp_path)
    assert p["commit"] is None and p["dirty"] is None


DOC_BLOCK = re.compile(r"<!-- results: ([^>]+?) -->\n(.*?)<!-- /results -->", re.S)


@pytest.mark.slow
def test_docs_quote_what_the_results_folders_print(capsys, monkeypatch):
    """Every ``<!-- results: ARGS -->`` block in docs/ (``tables results/NAME [--only ...]``,
    ``studies results/tuning/optuna.db``, ``map``, ``budget``) is exactly what ``scripts/results.py ARGS`` prints."""
    blocks = [(doc, *m.groups()) for doc in sorted((REPO / "docs").glob("*.md")) for m in DOC_BLOCK.finditer(doc.read_text())]
    if not blocks:
        pytest.skip("no doc quotes a results folder")
    monkeypatch.chdir(REPO)
    for doc, args, text in blocks:
        code = run_script("results", *args.split())
        out = capsys.readouterr()
        assert code == 0, out.err
        assert text.strip() == out.out.strip(), f"{doc.name}: the block of {args} is not what it prints now"


@pytest.mark.slow
def test_collect_leaves_out_a_run_that_did_not_finish(collected, tmp_path):
    root, _ = collected
    sweep = tmp_path / "sweep"
    shutil.copytree(root / "comp1_0", sweep / "cut")
    lines = (sweep / "cut" / "metrics.csv").read_text().splitlines()
    (sweep / "cut" / "metrics.csv").write_text("\n".join(x for x in lines if not x.startswith("8,")) + "\n")  # no last step
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "results.py"), "collect", str(sweep), str(tmp_path / "res"),
                          "--episodes", "2"], capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert "cut: not finished, left out" in out.stderr
    assert not (tmp_path / "res" / "cut").exists()


def test_collect_keeps_a_run_that_played_the_test_worlds_itself(tmp_path, capsys):
    """A BenchMARL run (no uavmarl checkpoint; its own episodes.csv and steps.csv of the test worlds, as
    scripts/run_benchmarl.py writes them) is kept as it is; one of other worlds is named and left out."""
    from uavmarl.envs.rollout import TEST_SEED

    def benchmarl_run(name: str, worlds_seed: int, views=("real",)) -> None:
        d = tmp_path / "sweep" / name
        d.mkdir(parents=True)
        (d / "config.yaml").write_text("seed: 3\nenv:\n  name: pomdp\n  obs_radius_m: 2100\nmethod:\n  name: benchmarl_mappo\n"
                                       "  label: MAPPO as run\n  color: '#332288'\n  framework: benchmarl\ntrainer:\n  episodes: 16\n")
        (d / "metrics.csv").write_text("step,name,value\n8,train/return,1\n16,train/return,2\n")
        labels = dict(policy="trained", env="pomdp", method="benchmarl_mappo", seed=3, actor="mappo", learns=True,
                      worlds_seed=worlds_seed, checkpoint_episodes=16)
        pd.DataFrame([{"episode": e, "view": v, "return": 100.0 + e, **labels} for v in views for e in range(4)]).to_csv(
            d / RunDir.EPISODES, index=False)
        pd.DataFrame([{"view": "real", "t": t, "served_by_agents": 1.0, "served_by_nonagents": 0.0, "energy": 1.0, **labels}
                      for t in range(3)]).to_csv(d / RunDir.STEPS, index=False)

    benchmarl_run("mappo", TEST_SEED)
    benchmarl_run("elsewhere", 7, views=("real", "zeroed"))  # 4 worlds, each in two views
    assert run_script("results", "collect", str(tmp_path / "sweep"), str(tmp_path / "res"), "--episodes", "4") == 0
    printed = capsys.readouterr().err
    assert "mappo: return 101.5 on 4 worlds" in printed
    assert f"elsewhere: left out (its own episodes.csv holds 4 worlds of seed 7, not 4 of seed {TEST_SEED})" in printed
    assert sorted(p.name for p in (tmp_path / "res").iterdir()) == ["mappo"]
    df = tables.load(tmp_path / "res")
    assert df["return"].tolist() == [100.0, 101.0, 102.0, 103.0] and set(df["method"]) == {"benchmarl_mappo"}
    assert label_of("benchmarl_mappo") == "MAPPO as run"  # the run's own word, not configs/benchmarl/labels.yaml


def test_a_view_names_and_colours_a_run_by_its_own_config_only(tmp_path):
    """A run's label, colour and radius are what its config.yaml records (here not what configs/ says);
    a run that records none is shown by its name, said once per method; another label of the same
    method is said and the first kept."""
    import shutil

    from uavmarl.evaluation.shown import colour_of, radius_of

    src = REPO / "results" / "map_heard_quick_r700"
    for i, seed in enumerate((500, 501, 502)):
        run = shutil.copytree(src / f"ctde_dnn_seed{seed}", tmp_path / "res" / f"ctde_dnn_seed{seed}")
        text = (run / "config.yaml").read_text()
        text = text.replace("  label: CTDE-DNN\n", "" if i == 0 else f"  label: CTDE-DNN {i}\n")
        (run / "config.yaml").write_text(text.replace("obs_radius_m: 700.0", "obs_radius_m: 650.0"))
    with pytest.warns(UserWarning) as said:
        tables.load(tmp_path / "res")
    said = [str(w.message) for w in said]
    assert len(said) == 2 and "records no method.label: ctde_dnn is shown by its name" in said[0]
    assert "method.label 'CTDE-DNN 2' differs from 'CTDE-DNN 1' of another run of ctde_dnn" in said[1]
    assert (label_of("ctde_dnn"), colour_of("ctde_dnn"), radius_of("pomdp_r700")) == ("CTDE-DNN 1", "#E69F00", 650.0)
    assert (label_of("no_such_method"), colour_of("no_such_method")) == ("no_such_method", None)
    with pytest.raises(ValueError, match="no run read records the visibility radius of env 'pomdp'"):
        radius_of("pomdp")


def test_every_run_in_results_records_a_label_and_a_colour_blind_safe_colour():
    """Each run of results/ names its method and colours it from the palette, and the methods of one
    results folder (drawn together by its report) stay distinct for colour-blind readers; so do the
    colours that configs/ gives new runs."""
    from omegaconf import OmegaConf

    from uavmarl.evaluation.style import PALETTE, confusable

    folders: dict[str, dict[str, str]] = {}
    for path in (REPO / "results").glob("*/*/config.yaml"):
        method = yaml.load(path.read_text(), Loader=yaml.CSafeLoader)["method"]
        assert method.get("label") and method.get("color") in PALETTE, path
        folders.setdefault(path.parts[-3], {})[method["name"]] = method["color"]
    assert len(folders) >= 30
    for folder, colours in folders.items():
        assert confusable(colours.values()) == [] and len(set(colours.values())) == len(colours), folder
    shipped = [OmegaConf.load(p).color for p in (REPO / "configs" / "method").glob("*.yaml")]
    shipped += [v["color"] for v in OmegaConf.load(REPO / "configs" / "benchmarl" / "labels.yaml").values()]
    assert len(shipped) >= 30 and set(shipped) <= set(PALETTE)
