"""The results table: one row per greedy evaluation episode of a run, for each view the leader has
of the other agents. Every headline table (``uavmarl.evaluation.tables``) is a view of it.

The **protocol** separates choosing from reporting: the trainer's ``final/*`` worlds
(``trainer.final_eval_seed``) are the *validation* set, the objective of tuning and of every
decision; the *test* worlds (:data:`TEST_SEED`, :data:`TEST_EPISODES`) are evaluated only by
``scripts/results.py collect`` for the tables that are reported, and by nothing else.

The **leader-view probe** asks whether the leader (agent ``M - 1``, the CommNet of Proposed) uses
what it hears. At every step the followers act on the real observations; the leader acts on a
view in which the other agents' rows ``o_0..o_{M-2}`` are

- ``real``: unchanged;
- ``shuffled``: those of another world of the batch (world ``e`` sees world ``e - 1``'s, a
  whole coherent world, never its own);
- ``zeroed``: zero (what an agent out of range looks like in the observation).

Its own row is always real. An actor that reads only its own observation (a DNN leader,
Comp1) is unchanged by construction: a control. ``leader_changed`` is the fraction of an
episode's steps where the leader's greedy action under the view differs from the one it would
take on the real observations in the same state.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import torch
from omegaconf import OmegaConf
from tensordict import TensorDictBase

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.rollout import greedy_episodes
from uavmarl.evaluation.episodes import RANDOM_SEED_OFFSET, UniformRandomPolicy
from uavmarl.evaluation.loading import load_trained_checkpoint, untrained_like
from uavmarl.training.checkpoint import CHECKPOINT
from uavmarl.methods import Method
from uavmarl.envs.metrics import episode_values

TEST_SEED = 20261218  # the test worlds: reported, never tuned on
TEST_EPISODES = 200
VIEWS = ("real", "shuffled", "zeroed")
OBS, ACTION, LOGITS = ("agents", "observation"), ("agents", "action"), ("agents", "logits")
COLUMNS = ("return", "support_rate", "qos_total", "overlap", "energy_final", "served_by_agents")


def leader_view(obs: torch.Tensor, view: str) -> torch.Tensor:
    """The leader's view ``[E, M, D]`` of observations ``obs [E, M, D]`` (module docstring)."""
    if view == "real":
        return obs
    others = obs[:, :-1]
    others = others.roll(1, dims=0) if view == "shuffled" else torch.zeros_like(others)
    return torch.cat([others, obs[:, -1:]], dim=1)


class LeaderViewPolicy:
    """``policy`` for the followers, ``policy`` on :func:`leader_view` for the leader (agent ``M - 1``);
    records per step whether the leader's action differs from its action on the real view, and
    each agent's policy entropy on the real view (nats; for a policy that outputs ``logits``)."""

    def __init__(self, policy, view: str):
        if view not in VIEWS:
            raise ValueError(f"view: must be one of {list(VIEWS)}, got {view!r}")
        self.policy, self.view, self.changed, self.entropy = policy, view, [], []

    def __call__(self, td: TensorDictBase) -> TensorDictBase:
        out = self.policy(td.clone(False))
        action = out.get(ACTION)
        if LOGITS in out.keys(True):
            logp = torch.log_softmax(out.get(LOGITS), -1)
            self.entropy.append(-(logp.exp() * logp).sum(-1))  # [E, M]
        if self.view != "real":
            seen = td.clone(False)
            seen.set(OBS, leader_view(td.get(OBS), self.view))
            lead = self.policy(seen).get(ACTION)[..., -1]
            self.changed.append(lead != action[..., -1])
            action = torch.cat([action[..., :-1], lead.unsqueeze(-1)], dim=-1)
        else:
            self.changed.append(torch.zeros_like(action[..., -1], dtype=torch.bool))
        td.set(ACTION, action)
        return td


def episode_records(cfg, method: Method, *, episodes: int, seed: int, view: str = "real", device: str = "cpu") -> pd.DataFrame:
    """One greedy episode of ``method`` in each of ``episodes`` worlds ``UAVBSEnv(cfg.env, seed=seed)``
    with the leader's ``view``: one row per episode with ``episode``, ``view``, :data:`COLUMNS`,
    ``return_agent{m}``, ``entropy_agent{m}`` (the policy's mean entropy over the steps, nats; NaN
    without logits: Comp1, the references) and ``leader_changed``. A method without a policy
    (random) takes uniform random actions, seeded as in
    :func:`uavmarl.evaluation.episodes.greedy_rollout`, and has only the ``real`` view."""
    if method.eval_policy is None and view != "real":
        raise ValueError(f"view={view!r}: {cfg.method.name} has no policy to give a view to")
    if view != "real" and episodes < 2:
        raise ValueError(f"view={view!r} needs at least 2 episodes (worlds to take the others' rows from)")
    env = UAVBSEnv(cfg.env, num_envs=episodes, device=device, seed=seed)
    base = method.eval_policy or UniformRandomPolicy(env.n_agents, seed=seed + RANDOM_SEED_OFFSET, device=env.device)
    policy = LeaderViewPolicy(base, view)
    rollout = greedy_episodes(env, policy)
    values = episode_values(rollout, env.n_agents)
    rows = {"episode": range(episodes), "view": view}
    rows.update({k: values[k].cpu().numpy() for k in COLUMNS})
    for m, col in enumerate(values["return_agent"].T):
        rows[f"return_agent{m}"] = col.cpu().numpy()
    entropy = torch.stack(policy.entropy, 1).mean(1) if policy.entropy else torch.full((episodes, env.n_agents), float("nan"))
    for m, col in enumerate(entropy.T):
        rows[f"entropy_agent{m}"] = col.cpu().numpy()
    rows["leader_changed"] = torch.stack(policy.changed, 1).float().mean(1).cpu().numpy()
    return pd.DataFrame(rows)


def run_records(run_dir: Path, *, episodes: int = TEST_EPISODES, seed: int = TEST_SEED, device: str = "cpu") -> pd.DataFrame:
    """The records of a run's last checkpoint: every view for a learning method, ``real`` alone
    for a reference policy; with the run's ``env``, ``method``, ``seed`` and ``actor`` columns."""
    run_dir = Path(run_dir)
    if (run_dir / CHECKPOINT).exists():
        cfg, method, _ = load_trained_checkpoint(run_dir, device=device)
    else:  # a reference policy that never wrote a checkpoint
        cfg = OmegaConf.load(run_dir / "config.yaml")
        method = untrained_like(cfg, device=device)
    views = VIEWS if method.learns else ("real",)
    table = pd.concat([episode_records(cfg, method, episodes=episodes, seed=seed, view=v, device=device) for v in views],
                      ignore_index=True)
    actor = cfg.method.actor.actor if "actor" in cfg.method else cfg.method.algorithm
    return table.assign(env=cfg.env.name, method=cfg.method.name, seed=int(cfg.seed), actor=actor, worlds_seed=seed)
