"""README, "Extending": a new algorithm from the command line, as the guide says and as a user would
follow it. Two files are written to a folder of the user's own: the module (its ``Method`` subclass,
its config class and the ``register`` call) and its YAML, which names the module. Then
``scripts/train.py method=shared_q`` trains it through the shared loop, checkpoint and evaluation
like a shipped method, and ``scripts/results.py collect`` scores it from another folder. The toy is
a Q-learner whose agents share one network, small enough to read at a glance."""
from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from repo import REPO

from uavmarl.methods import method_class
from uavmarl.schema import METHODS
from uavmarl.schema.method import ensure_registered

MODULE = '''"""A toy: one Q-network for every agent, TorchRL's DQNLoss with a TD(0) target."""
import dataclasses
from typing import ClassVar

from tensordict.nn import TensorDictModule
from torchrl.modules import QValueModule, SafeSequential
from torchrl.objectives import DQNLoss

from uavmarl.methods.base import OffPolicyMethod
from uavmarl.models.nets import build_q_net
from uavmarl.schema import register
from uavmarl.schema.method import OffPolicyConfig

OBS, VALUE, CHOSEN = ("agents", "observation"), ("agents", "action_value"), ("agents", "chosen_action_value")


@dataclasses.dataclass(kw_only=True)
class SharedQConfig(OffPolicyConfig):
    method_class: ClassVar[str] = "shared_q:SharedQ"


class SharedQ(OffPolicyMethod):
    def __init__(self, cfg, env, **kwargs):
        super().__init__(cfg, env, **kwargs)
        net = build_q_net(cfg.actor, self.obs_dim, self.n_actions, self.n_agents, dueling=False, device=env.device)
        qnet = SafeSequential(
            TensorDictModule(net, in_keys=[OBS], out_keys=[VALUE]),
            QValueModule(action_value_key=VALUE, spec=env.full_action_spec_unbatched, out_keys=[env.action_key, VALUE, CHOSEN]))
        self.loss = DQNLoss(qnet, delay_value=True, action_space=env.full_action_spec_unbatched["agents", "action"])
        self.loss.set_keys(action_value=VALUE, action=env.action_key, value=CHOSEN, reward=env.reward_key,
                           done=("agents", "done"), terminated=("agents", "terminated"))
        self._finish(qnet, [{"name": "qvalue", "params": list(self.loss.value_network_params.values(True, True)), "lr": cfg.lr}])


register("shared_q", SharedQConfig)
'''
YAML = """name: shared_q
label: "Shared Q (toy)"
algorithm: shared_q
module: my_methods/shared_q.py
actor: {actor: dnn, share_params: true, depth: 2, num_cells: 16, activation: relu, init: xavier}
reward: team
reward_scale: 0.1
lr: 1.0e-3
max_grad_norm: 10.0
gamma: 0.5
n_step: 1
eps_init: 0.5
eps_end: 0.05
eps_anneal_fraction: 0.5
target_update: soft
target_update_episodes: 20
tau: 0.01
"""
TINY = ["num_envs=4", "trainer.episodes=12", "trainer.updates_per_batch=2", "trainer.batch_size=16",
        "trainer.buffer_size=1000", "trainer.warmup_episodes=4", "trainer.eval_every=1", "trainer.eval_envs=2",
        "trainer.final_eval_envs=2", "trainer.progress=false", "trainer.num_threads=1", "env.n_ues=5", "env.n_agents=3",
        "env.n_nonagents=1", "env.episode_steps=8"]


def script(name: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "scripts" / name), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env=dict(os.environ, OMP_NUM_THREADS="1"))


@pytest.fixture
def user_folder(tmp_path) -> Path:
    """The guide's two files, in a folder of the user's own."""
    (tmp_path / "my_methods").mkdir()
    (tmp_path / "my_methods" / "shared_q.py").write_text(MODULE)
    (tmp_path / "configs" / "method").mkdir(parents=True)
    (tmp_path / "configs" / "method" / "shared_q.yaml").write_text(YAML)
    return tmp_path


@pytest.mark.slow
def test_the_guide_trains_and_scores_a_new_method_from_the_command_line(user_folder):
    run_dir = user_folder / "run"
    proc = script("train.py", "method=shared_q", f"hydra.searchpath=[file://{user_folder / 'configs'}]", *TINY,
                  f"hydra.run.dir={run_dir}", cwd=user_folder)
    assert proc.returncode == 0, proc.stderr[-3000:]
    final = [float(v) for s, n, v in csv.reader(open(run_dir / "metrics.csv")) if n == "final/return"]
    assert len(final) == 1 and math.isfinite(final[0])
    assert (run_dir / "checkpoints" / "last.pt").is_file()
    # the run records where its method's code is: it is scored from another folder
    collected = script("results.py", "collect", str(run_dir), str(user_folder / "res"), "--episodes", "2", "--threads", "1",
                       cwd=REPO)
    assert collected.returncode == 0, collected.stderr[-3000:]
    rows = list(csv.DictReader(open(user_folder / "res" / "run" / "episodes.csv")))
    assert len([r for r in rows if r["view"] == "real" and r["policy"] == "trained"]) == 2 and {r["method"] for r in rows} == {"shared_q"}


@pytest.mark.slow
def test_a_module_that_does_not_register_its_algorithm_is_one_line(user_folder):
    (user_folder / "my_methods" / "shared_q.py").write_text(MODULE.replace('register("shared_q", SharedQConfig)', ""))
    proc = script("train.py", "method=shared_q", f"hydra.searchpath=[file://{user_folder / 'configs'}]", *TINY,
                  f"hydra.run.dir={user_folder / 'run'}", cwd=user_folder)
    assert proc.returncode == 2 and proc.stderr.strip() == (
        "train: error: method.module: 'my_methods/shared_q.py' registers no algorithm 'shared_q' "
        "(it should end with uavmarl.schema.register('shared_q', <its config class>))"), proc.stderr
    assert not (user_folder / "run").exists()


def test_a_missing_module_names_the_field(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for algorithm in ("toy_q", "iql"):  # a module named beside a shipped algorithm is imported too
        with pytest.raises(ValueError, match=r"^method.module: cannot import 'nowhere/x.py': FileNotFoundError"):
            ensure_registered({"algorithm": algorithm, "module": "nowhere/x.py"})
    assert "toy_q" not in METHODS


def test_the_shipped_methods_are_built_from_their_config_classes():
    assert {method_class(a).__name__ for a in ("ctde_sac", "iql", "random")} == {"CTDEActorCritic", "IndependentQLearning", "Method"}
    with pytest.raises(ValueError, match="method.algorithm must be one of"):
        method_class("qmix")
