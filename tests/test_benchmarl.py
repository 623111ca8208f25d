"""The BenchMARL task (BenchMARL 1.5.2, torchrl 0.11): the env under this torchrl, the task's
specs and transforms, config errors, and tiny experiments whose run directory holds the test-world
tables that collect keeps.
Runs in the BenchMARL venv (README, "BenchMARL and PettingZoo"); skipped elsewhere."""
from __future__ import annotations

import json
import math
import os
import socket
import subprocess

import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict

pytest.importorskip("benchmarl")

from torchrl.envs import TransformedEnv  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from uavmarl.envs import UAVBSEnv  # noqa: E402
from uavmarl.envs.rollout import TEST_EPISODES, TEST_SEED  # noqa: E402
from uavmarl.evaluation.runs import load_run  # noqa: E402
from uavmarl.integrations import benchmarl as bm  # noqa: E402

T, M = 40, 4
# a few seconds each: 2 iterations of 8 worlds x 1 episode, evaluated on 4 worlds after each
TINY_ON = dict(max_n_frames=640, on_policy_collected_frames_per_batch=320, on_policy_n_envs_per_worker=8,
               evaluation_interval=320, evaluation_episodes=4, on_policy_n_minibatch_iters=2, on_policy_minibatch_size=160)
TINY_OFF = dict(max_n_frames=640, off_policy_collected_frames_per_batch=320, off_policy_n_envs_per_worker=8,
                evaluation_interval=320, evaluation_episodes=4, off_policy_n_optimizer_steps=2, off_policy_train_batch_size=64)


def test_env_runs_under_this_torchrl():
    env = UAVBSEnv({"overlap_raster_rows": 32}, num_envs=3, seed=0)
    check_env_specs(env)
    td = env.rollout(T, break_when_any_done=False)
    assert td["next", "done"][:, -1].all() and not td["next", "done"][:, :-1].any()


@pytest.mark.parametrize("name,full", [("POMDP", False), ("FOMDP", True)])
def test_task_specs_and_transforms(name, full):
    task = bm.UAVBSTask[name].get_from_yaml()
    assert task.config["env"] == name.lower()
    assert task.env_config()["observability"] == ("full" if full else "partial")
    env = task.get_env_fun(num_envs=5, continuous_actions=False, seed=0, device="cpu")()
    assert env.batch_size == (5,)
    tenv = TransformedEnv(env, task.get_env_transforms(env)[0])
    check_env_specs(tenv)
    assert task.group_map(tenv) == {"agents": [f"agent_{m}" for m in range(M)]}
    assert task.max_steps(tenv) == T
    obs = task.observation_spec(tenv)
    assert set(obs.keys(True, True)) == {("agents", "observation")}
    assert obs["agents", "observation"].shape == (M, 185)
    act = task.action_spec(tenv)["agents", "action"]
    assert act.shape == (M,) and act.space.n == 7
    kept = set(tenv.rollout(3)["next", "info"].keys())
    assert kept == set(bm.METRIC_INFO_KEYS) and "ue_pos" not in kept
    assert not task.supports_continuous_actions() and task.supports_discrete_actions()
    with pytest.raises(ValueError, match="discrete"):
        task.get_env_fun(num_envs=1, continuous_actions=True, seed=0, device="cpu")


@pytest.mark.parametrize("config,match", [
    ({"env": "pomdp", "colour": 1}, "unknown key"),
    ({"env": "nowhere"}, "configs/env"),
    ({"env": "pomdp", "keep_info": ["support_rate", "altitude"]}, "altitude"),
    ({"env": "pomdp", "env_overrides": {"n_uavs": 3}}, "n_uavs"),
    ({"env": "pomdp", "env_overrides": {"n_ues": 0}}, "n_ues"),
])
def test_task_config_errors_name_the_field(config, match):
    with pytest.raises(ValueError, match=match):
        bm.UAVBSTask.POMDP.get_task(config=config).env_config()


def test_batch_metrics_of_batches_that_cut_episodes():
    """Rows that are not whole episodes: only the return, from the agents' episode_reward at each done."""
    E, S = 2, 6
    done = torch.zeros(E, S, 1, dtype=torch.bool)
    done[0, 2] = done[1, 4] = True
    ep = torch.arange(E * S * M, dtype=torch.float32).reshape(E, S, M, 1)
    batch = TensorDict({"next": {"done": done, "agents": TensorDict({"episode_reward": ep}, batch_size=(E, S, M))}},
                       batch_size=(E, S))
    out = bm.batch_metrics(batch, M, episode_steps=3)
    assert out == {"return": pytest.approx((ep[0, 2].sum() + ep[1, 4].sum()).item() / 2)}
    done[:] = False
    assert bm.batch_metrics(batch, M, episode_steps=3) == {}


def _bench_json(run_dir):
    [path] = (run_dir / "benchmarl").glob("*/*.json")
    data = json.loads(path.read_text())
    return data["uavbs"]["pomdp"]


def _script():
    from importlib import util

    spec = util.spec_from_file_location("run_benchmarl", bm.CONFIG_DIR.parent / "scripts" / "run_benchmarl.py")
    script = util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return script


def test_script_reads_override_values_as_yaml():
    pairs = _script()._pairs(["lr=3e-4", "loggers=[csv]", "max_n_frames=640", "render=false", "sampling_device=cpu"], "-e")
    assert pairs == {"lr": 3e-4, "loggers": ["csv"], "max_n_frames": 640, "render": False, "sampling_device": "cpu"}
    with pytest.raises(SystemExit, match="KEY=VALUE"):
        _script()._pairs(["lr"], "-e")


def test_tiny_mappo_run_via_the_script_writes_its_curves_and_test_worlds(tmp_path, capsys):
    script = _script()
    frozen = tmp_path / "tuned.yaml"  # a frozen study's values, under the command line's
    frozen.write_text("params: {experiment.lr: 1.0e-4, algorithm.clip_epsilon: 0.3, model.width: 32}\n")
    args = ["--threads", "1", "--out", str(tmp_path / "run"), "--seed", "3", "--tuned", str(frozen), "-aclip_epsilon=0.1"]
    assert script.main(args + [f"-e{k}={v}" for k, v in TINY_ON.items()]) == 0
    assert "eval/return=" in capsys.readouterr().out
    run = load_run(tmp_path / "run")
    config = OmegaConf.load(tmp_path / "run" / "config.yaml")
    settings = config.trainer.experiment, config.method.benchmarl
    assert settings[0]["lr"] == 1e-4 and settings[1]["algorithm_config"]["clip_epsilon"] == 0.1
    assert settings[1]["model_config"]["num_cells"] == [32, 32]
    assert (run.method, run.env, run.seed, run.episodes) == ("benchmarl_mappo", "pomdp", 3, 640 // T)
    assert run.trained == 640 // T and not run.problems
    for prefix, steps in (("train", [8, 16]), ("eval", [0, 8, 16])):  # eval at 0: the untrained policy
        for name in ("return", "support_rate", "qos_total", "overlap", "served_by_agents", "energy_final"):
            assert sorted(run.metrics[f"{prefix}/{name}"]) == steps, (prefix, name)
    for step in (0, 8, 16):
        assert 0.0 <= run.at("eval/support_rate", step) <= 1.0
        per_agent = sum(run.at(f"eval/return_agent{m}", step) for m in range(M))
        assert run.at("eval/return", step) == pytest.approx(per_agent, rel=1e-4)
    # the training clock: the iterations' seconds (frames / fps) summed
    clock, fps = run.metrics["time/train_s"], run.metrics["time/fps"]
    assert sorted(clock) == sorted(fps) == [8, 16]
    per_iteration = 320 / fps[8], 320 / fps[16]
    assert clock[8] == pytest.approx(per_iteration[0], rel=1e-4) and clock[16] == pytest.approx(sum(per_iteration), rel=1e-4)
    # its greedy policy on the test worlds, in the tables collect writes
    import csv

    with open(tmp_path / "run" / "episodes.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == TEST_EPISODES and {r["worlds_seed"] for r in rows} == {str(TEST_SEED)}
    assert list(rows[0])[:3] == ["episode", "view", "return"] and rows[0]["method"] == "benchmarl_mappo"
    for r in rows:
        assert float(r["return"]) == pytest.approx(sum(float(r[f"return_agent{m}"]) for m in range(M)), rel=1e-4, abs=1e-3)
        assert 0.0 <= float(r["support_rate"]) <= 1.0 and r["env"] == "pomdp" and r["policy"] == "trained"
    with open(tmp_path / "run" / "steps.csv") as f:
        steps = list(csv.DictReader(f))
    assert [int(r["t"]) for r in steps] == list(range(T + 1)) and float(steps[0]["energy"]) == 1.0
    provenance = (tmp_path / "run" / "provenance.yaml").read_text()
    assert "benchmarl: 1.5.2" in provenance and "torchrl: 0.11" in provenance
    # BenchMARL's own evaluation record: its return is the mean over agents, ours the sum
    seeds = _bench_json(tmp_path / "run")["mappo"]["seed_3"]
    evals = {v["step_count"] // T: v["return"] for k, v in seeds.items() if k.startswith("step_")}
    for step, returns in evals.items():
        assert run.at("eval/return", step) == pytest.approx(M * sum(returns) / len(returns), rel=1e-4)


def test_tiny_qmix_run(tmp_path):
    final = bm.run_experiment(tmp_path / "q", algorithm="qmix", seed=1, experiment_overrides=TINY_OFF,
                              env_overrides={"n_ues": 10})
    assert math.isfinite(final["eval/return"]) and 0.0 <= final["eval/support_rate"] <= 1.0
    run = load_run(tmp_path / "q")
    assert run.method == "benchmarl_qmix" and run.trained == 16
    cfg = (tmp_path / "q" / "config.yaml").read_text()
    assert "n_ues: 10" in cfg and "benchmarl:" in cfg
    from omegaconf import OmegaConf

    method = OmegaConf.load(tmp_path / "q" / "config.yaml").method
    assert method.benchmarl.algorithm == "qmix" and "algorithm" not in method  # not one of uavmarl's own
    assert method.benchmarl.algorithm_config.mixing_embed_dim == 32
    with open(tmp_path / "q" / "episodes.csv") as f:
        assert f.readline().strip().endswith("policy,env,method,seed,actor,learns,worlds_seed,checkpoint_episodes")
        assert f.readline().strip().endswith(f"trained,pomdp+n_ues=10,benchmarl_qmix,1,qmix,True,{TEST_SEED},16")


def test_the_test_tables_are_those_of_the_same_policy_in_the_same_worlds():
    """``test_tables`` of a fixed policy (every agent hovers) equals the project's own columns of
    that policy in ``UAVBSEnv(seed=TEST_SEED)``: the worlds collect plays."""
    from tensordict.nn import TensorDictModule

    from uavmarl.envs.metrics import episode_columns, step_columns

    hover = TensorDictModule(lambda obs: torch.zeros(obs.shape[:-1], dtype=torch.long), in_keys=[("agents", "observation")],
                             out_keys=[("agents", "action")])
    env_cfg = bm.UAVBSTask.POMDP.get_from_yaml().env_config()
    episodes, steps = bm.test_tables(hover, env_cfg, episodes=3)
    rollout = UAVBSEnv(env_cfg, num_envs=3, seed=TEST_SEED).rollout(T, hover, break_when_any_done=False)
    assert episodes == {"episode": [0, 1, 2], "view": ["real"] * 3, **episode_columns(rollout, M)}
    assert steps == {"view": ["real"] * (T + 1), **step_columns(rollout, M)}


@pytest.mark.parametrize("kwargs,match", [
    (dict(algorithm="maddpg"), "continuous"),
    (dict(algorithm="nope"), "algorithm must be one of"),
    (dict(task="sparse"), "task must be one of"),
    (dict(experiment_overrides={**TINY_ON, "max_n_frames": 960, "evaluation_interval": 640}), "multiple of evaluation_interval"),
    (dict(experiment_overrides={"no_such_field": 1}), "no_such_field"),
    (dict(algorithm_overrides={"no_such_field": 1}), "no_such_field"),
    (dict(env_overrides={"n_agents": -1}), "n_agents"),
    (dict(model="transformer"), "model must be one of"),
    (dict(critic_model="transformer"), "critic model must be one of"),
    (dict(model="commnet", model_overrides={"num_cells": 0}), "num_cells"),
])
def test_bad_runs_fail_before_any_work(tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        bm.run_experiment(tmp_path / "bad", **kwargs)
    assert not (tmp_path / "bad" / "metrics.csv").exists()


def test_an_equal_budget_study_starts_from_the_defaults_and_goes_on_where_it_stopped(tmp_path):
    """Two trials of a tiny space, then a trial left running by a killed process and a restart to
    three: trial 0 is BenchMARL's defaults, every value is the trial's final/return on the
    validation worlds, the stale trial is marked failed and the finished trials are those of an
    uninterrupted study; a trial of a live process and a bad space are refused."""
    optuna = pytest.importorskip("optuna")
    from uavmarl.integrations import benchmarl_tuning as bt

    space = tmp_path / "mappo.yaml"
    space.write_text("n_trials: 2\nsampler: {seed: 0, n_startup_trials: 5}\nparams:\n"
                     "  experiment.lr: {log: [1.0e-5, 1.0e-3]}\n  algorithm.clip_epsilon: {choice: [0.1, 0.2]}\n"
                     "  model.width: {choice: [16, 256]}\n")
    db, out = tmp_path / "studies.db", tmp_path / "trials"
    quiet = dict(space_path=space, experiment_overrides=TINY_ON, log=lambda line: None)
    study = bt.tune("mappo", db, out, **quiet)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 2
    assert study.trials[0].params == {"experiment.lr": 5e-5, "algorithm.clip_epsilon": 0.2, "model.width": 256}
    for t in study.trials:
        logged = load_run(out / str(t.number))
        assert t.value == pytest.approx(logged.last("final/return"), rel=1e-5)
    gone = subprocess.Popen(["true"])
    gone.wait()
    stale = study.ask()
    stale.set_user_attr("host", socket.gethostname())
    stale.set_user_attr("pid", gone.pid)
    again = bt.tune("mappo", db, out, trials=3, **quiet)
    assert [t.state.name for t in again.trials] == ["COMPLETE", "COMPLETE", "FAIL", "COMPLETE"]
    straight = bt.tune("mappo", tmp_path / "straight.db", tmp_path / "straight", trials=3, **quiet)
    assert [t.params for t in again.trials if t.state.name == "COMPLETE"] == [t.params for t in straight.trials]
    assert len({tuple(t.params.values()) for t in straight.trials}) == 3
    live = again.ask()
    live.set_user_attr("host", socket.gethostname())
    live.set_user_attr("pid", os.getpid())
    with pytest.raises(ValueError, match=f"running in process {os.getpid()}; one process per study"):
        bt.tune("mappo", db, out, trials=4, **quiet)
    space.write_text("n_trials: 2\nparams:\n  model.width: {choice: [16, 32]}\n")
    with pytest.raises(ValueError, match="the default 256 lies outside"):
        bt.tune("mappo", tmp_path / "other.db", out, space_path=space, experiment_overrides=TINY_ON)
    space.write_text("n_trials: 2\nparams:\n  trainer.lr: {log: [1.0e-5, 1.0e-3]}\n")
    with pytest.raises(ValueError, match="trainer.lr"):
        bt.load_space("mappo", space)


def test_a_frozen_study_gives_its_best_to_the_algorithm_and_to_a_sibling(tmp_path, capsys):
    """``--freeze`` writes the best finished trial once the study has its trials; ``tuned`` turns
    it into overrides, leaving out (and naming) a field the sibling's config lacks."""
    optuna = pytest.importorskip("optuna")
    from uavmarl.integrations import benchmarl_tuning as bt

    space = tmp_path / "qmix.yaml"
    space.write_text("n_trials: 2\nparams:\n  experiment.lr: {log: [1.0e-5, 1.0e-3]}\n"
                     "  algorithm.mixing_embed_dim: {choice: [32, 64]}\n  model.width: {choice: [64, 256]}\n")
    db, frozen = tmp_path / "studies.db", tmp_path / "tuned" / "qmix.yaml"
    script = _script()
    freeze = ["--algorithm", "qmix", "--study", str(db), "--space", str(space), "--freeze", "--out", str(frozen)]
    assert script.main(freeze) == 2 and "no study ['benchmarl_qmix']" in capsys.readouterr().err
    study = optuna.create_study(study_name="benchmarl_qmix", storage=f"sqlite:///{db}", direction="maximize")
    dists = {"experiment.lr": optuna.distributions.LogUniformDistribution(1e-5, 1e-3),
             "algorithm.mixing_embed_dim": optuna.distributions.CategoricalDistribution([32, 64]),
             "model.width": optuna.distributions.CategoricalDistribution([64, 256])}
    for value, params in ((700.0, {"experiment.lr": 5e-5, "algorithm.mixing_embed_dim": 32, "model.width": 256}),
                          (900.0, {"experiment.lr": 3e-4, "algorithm.mixing_embed_dim": 64, "model.width": 64})):
        assert script.main(freeze) == 2 and f"{len(study.trials)} of 2 trials finished" in capsys.readouterr().err
        study.add_trial(optuna.trial.create_trial(value=value, params=params, distributions=dists))
    assert script.main(freeze) == 0 and f"wrote {frozen}" in capsys.readouterr().out
    best = {"experiment.lr": 3e-4, "algorithm.mixing_embed_dim": 64, "model.width": 64}
    assert OmegaConf.to_container(OmegaConf.load(frozen)) == {"study": "benchmarl_qmix", "trial": 1, "value": 900.0,
                                                              "finished": 2, "params": best}
    own = bt.tuned("qmix", frozen, log=lambda line: pytest.fail(line))
    assert own == {"experiment": {"lr": 3e-4}, "algorithm": {"mixing_embed_dim": 64}, "model": {"num_cells": [64, 64]}}
    said = []
    assert bt.tuned("vdn", frozen, log=said.append) == {**own, "algorithm": {}}
    assert said == [f"{frozen}: algorithm.mixing_embed_dim is not a field of vdn's config; left out"]
    frozen.write_text("study: x\n")
    with pytest.raises(ValueError, match="needs params"):
        bt.tuned("qmix", frozen)
    with pytest.raises(ValueError, match=r"none.yaml: no such frozen study \(configs/benchmarl/tuned/ has \[.*'mappo.yaml'"):
        bt.tuned("qmix", tmp_path / "none.yaml")


@pytest.mark.parametrize("algorithm", ["mappo", "qmix", "masac"])
def test_the_shipped_spaces_hold_every_default(algorithm):
    from uavmarl.integrations import benchmarl_tuning as bt

    space = bt.load_space(algorithm)
    # Proposed's study: 10 trials (results/tuning/optuna.db)
    assert space["n_trials"] == 10 and set(bt.defaults(algorithm, space)) == set(space["params"])


# ----------------------------------------------------------------------------- CommNet as a BenchMARL model

def commnet_model(share: bool, *, agent_dim: bool = True, centralised: bool = False, M: int = 3, D: int = 5, A: int = 7):
    from torchrl.data import Composite, Unbounded

    from uavmarl.integrations.benchmarl_commnet import CommNetConfig

    cfg = CommNetConfig(num_cells=8, comm_layers=2)
    cfg.is_critic = False
    inputs = Composite({"agents": Composite({"observation": Unbounded(shape=(M, D))}, shape=(M,))}) if agent_dim else \
        Composite({"state": Unbounded(shape=(M * D,))})  # a global state, as a critic reads it
    return cfg.get_model(input_spec=inputs,
                         output_spec=Composite({"agents": Composite({"logits": Unbounded(shape=(M, A))}, shape=(M,))}),
                         agent_group="agents", input_has_agent_dim=agent_dim, n_agents=M, centralised=centralised,
                         share_params=share, device="cpu", action_spec=None)


def logits_of(model, obs):
    return model(TensorDict({"agents": TensorDict({"observation": obs}, obs.shape[:-1])}, obs.shape[:-2]))["agents", "logits"]


def test_shared_commnet_model_is_the_commnet_of_every_row_and_permutation_equivariant():
    from uavmarl.models.commnet import CommNet

    torch.manual_seed(0)
    model, obs = commnet_model(True), torch.randn(4, 3, 5)
    net = model.net
    assert isinstance(net, CommNet) and net.per_row
    out = logits_of(model, obs)
    torch.testing.assert_close(out, net.head(net.hidden(obs)))
    perm = torch.tensor([2, 0, 1])
    torch.testing.assert_close(logits_of(model, obs[:, perm]), out[:, perm])
    for k in range(3):  # every agent's output hears every agent
        other = obs.clone()
        other[:, k] += 1.0
        assert all(not torch.allclose(logits_of(model, other)[:, m], out[:, m]) for m in range(3))


def test_unshared_commnet_model_gives_agent_m_its_own_commnets_row_m():
    torch.manual_seed(1)
    model, obs = commnet_model(False), torch.randn(4, 3, 5)
    out = logits_of(model, obs)
    assert sum(p.numel() for p in model.parameters()) == 3 * sum(p.numel() for p in commnet_model(True).parameters())
    for m in range(3):
        with model.params[m].to_module(model.net):
            torch.testing.assert_close(out[:, m], model.net(obs)[:, m])


@pytest.mark.parametrize("kwargs", [dict(agent_dim=False, centralised=True), dict(centralised=True)])
def test_commnet_model_refuses_a_global_state_or_a_centralised_critic(kwargs):
    with pytest.raises(ValueError, match="commnet model"):
        commnet_model(True, **kwargs)


def test_tiny_mappo_commnet_run_records_both_models(tmp_path):
    """MAPPO with a CommNet policy and an MLP critic: the run names the policy's model in its method
    and records both models' configs under method.benchmarl."""
    bm.run_experiment(tmp_path / "c", model="commnet", critic_model="mlp", seed=2, experiment_overrides=TINY_ON,
                      critic_model_overrides={"num_cells": [32, 32]})
    method = OmegaConf.load(tmp_path / "c" / "config.yaml").method
    assert method.name == "benchmarl_mappo_commnet" and method.label == "MAPPO + CommNet (BenchMARL)"
    assert (method.benchmarl.model, method.benchmarl.critic_model) == ("commnet", "mlp")
    assert method.benchmarl.model_config.comm_layers == 4 and method.benchmarl.critic_model_config.num_cells == [32, 32]
    assert load_run(tmp_path / "c").method == "benchmarl_mappo_commnet"
