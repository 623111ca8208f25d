"""End-to-end training on a tiny world: outputs (TensorBoard, metrics.csv, checkpoints),
learning, resume after a crash, seeding, config errors and the command-line script.

Every run here is 12 episodes = 3 iterations of 4 worlds, on a 3-agent world of 8 steps.
"""
from __future__ import annotations

import copy
import csv
import math
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf
from repo import REPO
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from torchrl.envs.utils import ExplorationType, set_exploration_type

import uavmarl.training.loop as loop
from uavmarl.envs import UAVBSEnv
from uavmarl.methods import build_method
from uavmarl.training import train
from uavmarl.training.factory import load_trained

METHODS = ("proposed", "comp1", "comp2", "random")
LEARNING = ("proposed", "comp1", "comp2")
NUM_ENVS, EPISODES = 4, 12
STEPS = [4, 8, 12]  # episodes so far at each of the 3 iterations
TINY = [
    f"num_envs={NUM_ENVS}", f"trainer.episodes={EPISODES}", "trainer.updates_per_batch=2", "trainer.batch_size=16",
    "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
    "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1",
    "env.n_ues=5", "env.n_agents=3", "env.n_nonagents=1", "env.episode_steps=8",
]


def compose_cfg(*overrides: str, tiny: bool = True):
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        return compose("config", overrides=[*(TINY if tiny else []), *overrides])


def read_csv(run_dir: Path) -> list[tuple[int, str, str]]:
    with open(run_dir / "metrics.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["step", "name", "value"]
    return [(int(s), n, v) for s, n, v in rows[1:]]


def as_dict(rows, *, skip_time: bool = True) -> dict[tuple[int, str], str]:
    """``(step, name) -> value string``; ``time/`` (wall-clock rates) are not reproducible."""
    return {(s, n): v for s, n, v in rows if not (skip_time and n.startswith("time/"))}


def tb_steps(run_dir: Path) -> dict[str, list[int]]:
    """Steps of every scalar tag, as TensorBoard shows them (purged events dropped)."""
    acc = EventAccumulator(str(run_dir / "tb"), size_guidance={"scalars": 0})
    acc.Reload()
    return {tag: [e.step for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


def load_ckpt(run_dir: Path) -> dict:
    return torch.load(run_dir / "checkpoints" / "last.pt", map_location="cpu", weights_only=True)


def train_spied(cfg, run_dir: Path):
    """``train``, also returning a copy of the method's state as built (before any update)."""
    built = {}
    real = loop.build_method

    def spy(*args, **kwargs):
        method = real(*args, **kwargs)
        built["state"] = copy.deepcopy(method.state_dict())
        return method

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(loop, "build_method", spy)
        final = train(cfg, run_dir)
    return final, built["state"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One tiny run of every method (seed 0): ``method -> (run_dir, final metrics, initial state)``."""
    root = tmp_path_factory.mktemp("runs")
    out = {}
    for m in METHODS:
        final, init = train_spied(compose_cfg(f"method={m}"), root / m)
        out[m] = (root / m, final, init)
    return out


# ---------------------------------------------------------------- end-to-end outputs


@pytest.mark.parametrize("method", METHODS)
def test_tiny_run_writes_tensorboard_csv_and_checkpoint(runs, method):
    run_dir, final, _ = runs[method]
    assert list((run_dir / "tb").glob("events.out.tfevents.*"))
    tb = tb_steps(run_dir)
    tags = ["train/return", "train/support_rate", "eval/return", "eval/support_rate"]
    if method != "random":
        tags.append("train/epsilon")
    else:
        assert "train/epsilon" not in tb  # no exploration to report
    for tag in tags:  # eval also at step 0, the untrained policy
        assert tb.get(tag) == ([0] + STEPS if tag.startswith("eval/") else STEPS), (tag, tb.get(tag))

    rows = read_csv(run_dir)
    names = {n for _, n, _ in rows}
    assert any(n.startswith("train/") for n in names) and any(n.startswith("eval/") for n in names)
    for s in STEPS:  # eval_every=1: train and eval metrics at every iteration
        assert (s, "train/return") in as_dict(rows) and (s, "eval/return") in as_dict(rows)
    assert sorted({s for s, _, _ in rows}) == [0] + STEPS
    assert {n for s, n, _ in rows if s == 0} == {n for s, n, _ in rows if s == 4 and n.startswith("eval/")}
    for (s, n), v in Counter((s, n) for s, n, _ in rows).items():
        assert v == 1, f"{n} logged {v} times at step {s}"
    assert set(tb) == names  # TensorBoard and CSV carry the same scalars

    # the returned metrics are the last logged ones, and for a learner its final/return is the
    # greedy return of the checkpointed policy on the held-out worlds, summed from raw rewards
    last = {n: float(v) for s, n, v in rows if s == STEPS[-1]}
    assert set(final) == set(last)
    for n, v in final.items():
        assert math.isclose(v, last[n], rel_tol=1e-5, abs_tol=1e-8) or (math.isnan(v) and math.isnan(last[n])), n
    if method in LEARNING:
        cfg, trained, _ = load_trained(run_dir)
        held_out = UAVBSEnv(cfg.env, num_envs=cfg.trainer.final_eval_envs, seed=cfg.trainer.final_eval_seed)
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            rollout = held_out.rollout(held_out.cfg.episode_steps, trained.eval_policy, break_when_any_done=False)
        raw = rollout["next", "agents", "reward"].sum((1, 2, 3)).mean().item()
        assert final["final/return"] == pytest.approx(raw, rel=1e-5)

    ck = load_ckpt(run_dir)
    assert ck["iteration"] == 3 and ck["episodes"] == EPISODES
    saved = OmegaConf.create(ck["config"])
    assert saved.method.name == method and saved.trainer.episodes == EPISODES
    assert OmegaConf.load(run_dir / "config.yaml").method.name == method
    assert not list((run_dir / "checkpoints").glob("*.tmp"))  # atomic write left no temporary


@pytest.mark.parametrize("method", LEARNING)
def test_learning_methods_update_parameters_after_warmup(runs, method):
    run_dir, _, init = runs[method]
    after = load_ckpt(run_dir)["method"]["loss"]
    trained = [k for k in init["loss"] if k.split(".")[0] in
               ("actor_network_params", "qvalue_network_params", "value_network_params")]
    assert trained
    for k in trained:
        assert not torch.equal(init["loss"][k], after[k]), f"{k} did not change"
    # soft targets (the default) move a fraction tau towards the online net at every update:
    # they leave their initial values but stay apart from the online net
    targets = [k for k in init["loss"] if k.startswith("target_") and k.endswith(("weight", "bias"))]
    assert targets and load_ckpt(run_dir)["config"].count("target_update: soft") == 1
    for k in targets:
        online = after[k.replace("target_", "", 1)]
        assert not torch.equal(init["loss"][k], after[k]), f"{k} did not move"
        assert not torch.equal(online, after[k]), f"{k} was copied, not blended"

    rows = as_dict(read_csv(run_dir))
    losses = {s for (s, n) in rows if n.startswith("loss/")}
    assert losses == {8, 12}  # warmup_episodes=4: the first update comes after episode 4
    # exploration anneals linearly from eps_init to eps_end over eps_anneal_fraction of the run's
    # frames, then stays at eps_end
    cfg = OmegaConf.create(load_ckpt(run_dir)["config"])
    m, steps_per_episode = cfg.method, cfg.env.episode_steps
    anneal = max(1, int(m.eps_anneal_fraction * EPISODES * steps_per_episode))
    for s in STEPS:
        done = min(1.0, s * steps_per_episode / anneal)
        assert math.isclose(float(rows[(s, "train/epsilon")]), m.eps_init + (m.eps_end - m.eps_init) * done, abs_tol=1e-6)
    assert math.isclose(float(rows[(STEPS[-1], "train/epsilon")]), m.eps_end, abs_tol=1e-6)


def test_random_method_has_no_learning_state(runs):
    run_dir, _, init = runs["random"]
    assert init == {} and load_ckpt(run_dir)["method"] == {}
    assert not any(n.startswith("loss/") for _, n, _ in read_csv(run_dir))


# ---------------------------------------------------------------- target-network schedule


def target_pairs(method):
    """(online, target) parameter TensorDicts of the method's value/critic network."""
    loss = method.loss
    if hasattr(loss, "target_qvalue_network_params"):
        return loss.qvalue_network_params, loss.target_qvalue_network_params
    return loss.value_network_params, loss.target_value_network_params


def copy_steps(method, n_updates):
    """Update indices (1-based) after which the target equals the (perturbed) online net."""
    online, target = target_pairs(method)
    hits = []
    for i in range(1, n_updates + 1):
        with torch.no_grad():
            for p in online.values(True, True):
                p.add_(1.0)  # stands in for an optimiser step
        method.target_updater.step()
        if all(torch.equal(a, b) for a, b in zip(online.values(True, True), target.values(True, True))):
            hits.append(i)
    return hits


def small_method(method_name):
    cfg = compose_cfg(f"method={method_name}", "method.target_update=hard", "method.target_update_episodes=8")
    env = UAVBSEnv(cfg.env, num_envs=NUM_ENVS, seed=0)
    # 4 episodes and 2 updates per batch: 8 episodes are 4 updates
    return build_method(cfg.method, env, total_frames=96, episodes_per_batch=NUM_ENVS, updates_per_batch=2)


@pytest.mark.parametrize("method_name", ["proposed", "comp1"])
def test_hard_target_copy_every_target_update_episodes(method_name):
    torch.manual_seed(0)
    assert copy_steps(small_method(method_name), 12) == [4, 8, 12]


def test_target_schedule_survives_a_checkpoint(tmp_path):
    torch.manual_seed(0)
    first = small_method("comp1")
    assert copy_steps(first, 3) == []
    torch.save(first.state_dict(), tmp_path / "m.pt")
    second = small_method("comp1")
    second.load_state_dict(torch.load(tmp_path / "m.pt", weights_only=True))
    assert copy_steps(second, 5) == [1, 5]  # updates 4 and 8 of the whole run


# ---------------------------------------------------------------- seeds


@pytest.mark.slow
def test_same_seed_same_metrics_different_seed_different(runs, tmp_path):
    reference = as_dict(read_csv(runs["proposed"][0]))
    train(compose_cfg("method=proposed", "seed=0"), tmp_path / "same")
    assert as_dict(read_csv(tmp_path / "same")) == reference

    train(compose_cfg("method=proposed", "seed=1"), tmp_path / "other")
    other = as_dict(read_csv(tmp_path / "other"))
    assert set(other) == set(reference)
    for s in STEPS:
        assert other[(s, "train/return")] != reference[(s, "train/return")]
        assert other[(s, "eval/return")] != reference[(s, "eval/return")]


def test_train_seconds_sum_the_iterations_that_fps_timed(runs):
    """``time/train_s``: the seconds of collection and updates so far, the clock of the
    equal-wall-time comparisons; the checkpoint keeps it, so that a resumed run goes on counting."""
    run_dir, _, _ = runs["proposed"]
    got = as_dict(read_csv(run_dir), skip_time=False)
    cfg = OmegaConf.load(run_dir / "config.yaml")
    frames, total = cfg.num_envs * cfg.env.episode_steps, 0.0
    for s in STEPS:
        total += frames / float(got[(s, "time/fps")])
        assert float(got[(s, "time/train_s")]) == pytest.approx(total, rel=1e-4)
    assert load_ckpt(run_dir)["train_s"] == pytest.approx(total, rel=1e-4)


# ---------------------------------------------------------------- resume


def test_resume_after_crash_finishes_the_run_without_lost_or_repeated_steps(runs, tmp_path, monkeypatch):
    """Crash run B after it logged iteration 3 but before its checkpoint (so metrics.csv and
    TensorBoard hold step 12 and last.pt holds iteration 2), then resume it."""
    uninterrupted = runs["proposed"][0]
    run_b = tmp_path / "b"
    real_save = loop.save_checkpoint

    def save_then_crash(state, path):
        if state["iteration"] == 3:
            raise KeyboardInterrupt("simulated crash")
        real_save(state, path)

    monkeypatch.setattr(loop, "save_checkpoint", save_then_crash)
    with pytest.raises(KeyboardInterrupt):
        train(compose_cfg("method=proposed"), run_b)
    monkeypatch.setattr(loop, "save_checkpoint", real_save)
    assert load_ckpt(run_b)["iteration"] == 2
    assert 12 in {s for s, _, _ in read_csv(run_b)}  # the crashed iteration was logged
    assert tb_steps(run_b)["train/return"] == STEPS

    # resume from the run directory alone: the checkpoint's config sets the total (the
    # default trainer here would be 4096 episodes of 64 worlds) and the output directory; the
    # command line gave only resume= (as Hydra's task overrides would say)
    elsewhere = tmp_path / "not_used"
    final = train(compose_cfg(f"resume={run_b}", tiny=False), elsewhere, overrides=[f"resume={run_b}"])
    assert not elsewhere.exists()
    ck = load_ckpt(run_b)
    assert ck["iteration"] == 3 and ck["episodes"] == EPISODES

    rows = read_csv(run_b)
    counts = Counter((s, n) for s, n, _ in rows)
    assert sorted({s for s, _ in counts}) == [0] + STEPS
    assert all(v == 1 for v in counts.values()), [k for k, v in counts.items() if v > 1]
    ref = as_dict(read_csv(uninterrupted))
    got = as_dict(rows)
    assert set(got) == set(ref)  # every metric at every step, none lost
    # rows before the checkpoint are kept as written (B equals the uninterrupted run there)
    assert {k: v for k, v in got.items() if k[0] <= 8} == {k: v for k, v in ref.items() if k[0] <= 8}
    # the exploration schedule is restored from the checkpoint, not restarted, and so is the training clock
    assert got[(12, "train/epsilon")] == ref[(12, "train/epsilon")]
    clock = as_dict(rows, skip_time=False)
    assert float(clock[(12, "time/train_s")]) > float(clock[(8, "time/train_s")]) > 0
    assert math.isclose(final["train/return"], float(got[(12, "train/return")]), rel_tol=1e-5)

    tb = tb_steps(run_b)  # the purged step-12 events of the crashed run are not shown
    assert set(tb) == {n for _, n, _ in rows}
    for tag, steps in tb.items():
        assert steps == sorted(s for s, n, _ in rows if n == tag), (tag, steps)
    assert tb["train/return"] == STEPS and tb["loss/loss_actor"] == [8, 12]

    with pytest.raises(ValueError, match="already finished"):
        train(compose_cfg(f"resume={run_b}"), elsewhere)


# ---------------------------------------------------------------- config errors


@pytest.mark.parametrize("overrides,error,field", [
    (["method.lr=-1"], ValueError, "method.lr"),
    (["method=comp1", "method.lr=0"], ValueError, "method.lr"),
    (["method.algorithm=foo"], ValueError, "method.algorithm"),
    (["method.actor.actor=transformer"], ValueError, "method.actor.actor"),
    (["trainer.episodes=0"], ValueError, "trainer.episodes"),
    (["trainer.buffer_size=8"], ValueError, "trainer.buffer_size"),  # batch_size is 16
    (["resume=/nonexistent/uavmarl/run"], FileNotFoundError, "resume"),
    (["env.rate_model=foo"], ValueError, "env.rate_model"),
    (["num_envs=0"], ValueError, "num_envs"),
])
def test_bad_config_fails_before_any_work(overrides, error, field, tmp_path, monkeypatch):
    def no_env(*args, **kwargs):
        raise AssertionError("an env was built before the config was checked")

    monkeypatch.setattr(loop, "UAVBSEnv", no_env)
    with pytest.raises(error) as info:
        train(compose_cfg(*overrides), tmp_path / "run")
    assert field in str(info.value)
    assert not (tmp_path / "run").exists()


def test_unknown_method_is_a_hydra_error_naming_method():
    with pytest.raises(ConfigCompositionException, match="method"):
        compose_cfg("method=foo")


# ---------------------------------------------------------------- command line


@pytest.mark.slow
def test_train_script_runs_with_overrides(tmp_path):
    out_dir = tmp_path / "hydra_run"
    env = dict(os.environ, OMP_NUM_THREADS="1", HYDRA_FULL_ERROR="1")
    proc = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "train.py"), "method=proposed", *TINY, f"hydra.run.dir={out_dir}"],
        capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"run written to {out_dir}" in proc.stdout
    held_out = float(next(v for s, n, v in read_csv(out_dir) if n == "final/return"))
    row = next(line.split() for line in proc.stdout.splitlines() if line.strip().startswith("return "))
    assert float(row[-1]) == pytest.approx(held_out, rel=1e-3)  # the table's held-out return is the logged one
    assert f"tensorboard --logdir {out_dir}" in proc.stdout
    assert sorted({s for s, _, _ in read_csv(out_dir)}) == [0] + STEPS
    assert load_ckpt(out_dir)["episodes"] == EPISODES


def test_checkpoint_without_buffer_is_small_and_its_resume_says_it_is_not_exact(tmp_path, capsys):
    """``trainer.checkpoint_buffer=false``: no buffer directory beside ``last.pt``, which names none;
    a resume from it refills the buffer and says that the run is not the uninterrupted one."""
    run = tmp_path / "run"
    train(compose_cfg("method=proposed", "trainer.checkpoint_buffer=false", "trainer.final_eval_envs=0",
                      "trainer.episodes=8"), run)
    ckpt = load_ckpt(run)
    assert ckpt["buffer"] is None
    assert not [p for p in (run / "checkpoints").iterdir() if p.name.startswith("buffer")]
    train(compose_cfg("method=proposed", "trainer.checkpoint_buffer=false", "trainer.final_eval_envs=0",
                      "trainer.episodes=12", f"resume={run}"), tmp_path / "elsewhere", overrides=["trainer.episodes=12"])
    assert "it restarts empty, so the resumed run is not the uninterrupted one" in capsys.readouterr().out
    assert load_ckpt(run)["episodes"] == 12


def test_an_older_checkpoints_config_is_upgraded_to_a_valid_one():
    """A config written before ``method.critic.advantage`` and ``method.actor.share_params``
    existed and while ``env.interferer_boresight`` did: the added fields get the values those
    runs had in effect, the removed one goes, and the result validates."""
    from omegaconf import open_dict

    from uavmarl.training.checkpoint import upgrade_config
    from uavmarl.training.config import validate_train_config

    old = OmegaConf.create(OmegaConf.to_yaml(compose_cfg("method=proposed", "method.critic.advantage=actor")))
    with open_dict(old):
        del old.method.critic["advantage"], old.method.actor["share_params"]
        old.env.interferer_boresight = "nadir"
    with pytest.raises(ValueError):
        validate_train_config(old)
    new = upgrade_config(old)
    assert new.method.critic.advantage == "own" and new.method.actor.share_params is False
    assert "interferer_boresight" not in new.env
    validate_train_config(new)
    assert "double_dqn" not in new.method and "dueling" not in new.method  # independent-Q-learning fields: not given to the actor-critic


@pytest.mark.parametrize("method", ["proposed", "comp1"])
def test_an_older_config_gets_each_added_field_that_its_schema_has_and_no_other(method):
    """A config from before CrossQ, resets, precision and time budgets: each field its algorithm's
    schema has comes back with the value such runs had (no CrossQ, no resets, fp32, no time budget);
    Comp1's independent Q-learning, which has resets but no critic, gets no ``crossq``."""
    from omegaconf import open_dict

    from uavmarl.training.checkpoint import upgrade_config
    from uavmarl.training.config import validate_train_config

    old = OmegaConf.create(OmegaConf.to_yaml(compose_cfg(f"method={method}")))
    with open_dict(old):
        for node, key in ((old.method, "crossq"), (old.method, "reset_every"), (old.trainer, "precision"),
                          (old.trainer, "max_minutes"), (old.method.get("critic", {}), "batch_renorm")):
            node.pop(key, None)
    new = upgrade_config(old)
    assert new.method.reset_every == 0 and new.trainer.precision == "fp32" and new.trainer.max_minutes is None
    assert ("crossq" in new.method) == (method == "proposed")
    if method == "proposed":
        assert new.method.crossq is False and new.method.critic.batch_renorm is False
    validate_train_config(new)


def test_an_older_comp1_config_gets_plain_dqn():
    """A Comp1 config from before ``method.double_dqn`` and ``method.dueling``: upgraded to the plain
    DQN target and Q-network those runs had."""
    from omegaconf import open_dict

    from uavmarl.training.checkpoint import upgrade_config
    from uavmarl.training.config import validate_train_config

    old = OmegaConf.create(OmegaConf.to_yaml(compose_cfg("method=comp1")))
    with open_dict(old):
        del old.method["double_dqn"], old.method["dueling"]
    with pytest.raises(ValueError, match="double_dqn"):
        validate_train_config(old)
    new = upgrade_config(old)
    assert new.method.double_dqn is False and new.method.dueling is False
    validate_train_config(old)
