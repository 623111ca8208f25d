"""README, "Extending": a new off-policy algorithm in three files, as a user would add one.

Here the three are this test module (the ``Method`` subclass and its config class), a YAML in a
config folder of its own, and the ``register`` call; ``train`` then runs it through the shared loop,
checkpoint and evaluation like a shipped method. The toy is a Q-learner whose agents share one
network (its YAML's ``actor.share_params: true``), small enough to read at a glance."""
from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import pytest
import torch
from hydra import compose, initialize_config_dir
from tensordict.nn import TensorDictModule
from torchrl.modules import QValueModule, SafeSequential
from torchrl.objectives import DQNLoss

from uavmarl.evaluation.records import evaluate
from uavmarl.methods import method_class
from uavmarl.methods.base import OffPolicyMethod
from uavmarl.models.nets import build_q_net
from uavmarl.schema import CONFIG_DIR, METHODS, register
from uavmarl.schema.method import OffPolicyConfig
from uavmarl.training import train

OBS, VALUE, CHOSEN = ("agents", "observation"), ("agents", "action_value"), ("agents", "chosen_action_value")


@dataclasses.dataclass(kw_only=True)
class SharedQConfig(OffPolicyConfig):
    """The toy's config: the off-policy fields, and the Method it configures."""

    method_class: ClassVar[str] = "test_extending:SharedQ"


class SharedQ(OffPolicyMethod):
    """One Q-network for every agent, TorchRL's ``DQNLoss`` with a TD(0) target."""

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


YAML = """defaults:
  - /schema/method/shared_q@_here_
  - _self_

name: shared_q
label: "Shared Q (toy)"
algorithm: shared_q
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


@pytest.fixture
def registered(tmp_path, monkeypatch):
    monkeypatch.setitem(METHODS, "shared_q", SharedQConfig)
    register("shared_q", SharedQConfig)
    (tmp_path / "configs" / "method").mkdir(parents=True)
    (tmp_path / "configs" / "method" / "shared_q.yaml").write_text(YAML)
    return tmp_path


def test_a_registered_method_is_built_from_its_config_class(registered):
    assert method_class("shared_q") is SharedQ
    assert {method_class(a).__name__ for a in ("ctde_sac", "iql", "random")} == {"CTDEActorCritic", "IndependentQLearning", "Method"}
    with pytest.raises(ValueError, match="method.algorithm must be one of"):
        method_class("qmix")


def test_a_new_method_trains_checkpoints_and_evaluates_through_the_shared_loop(registered):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        cfg = compose("config", overrides=["method=shared_q", f"hydra.searchpath=[file://{registered / 'configs'}]",
                                           f"hydra.run.dir={registered / 'run'}", *TINY])
    assert cfg.method.algorithm == "shared_q" and cfg.method.actor.num_cells == 16
    run_dir = registered / "run"
    result = train(cfg, run_dir=run_dir)
    assert math.isfinite(result["final/return"])
    assert (run_dir / "checkpoints" / "last.pt").is_file()
    state = torch.load(run_dir / "checkpoints" / "last.pt", weights_only=True)
    assert state["episodes"] == 12
    records = evaluate([run_dir], episodes=2, seed=1, untrained=False)
    assert not len(records.skipped) and set(records.episodes["method"]) == {"shared_q"}
    assert records.episodes["return"].notna().all()
