"""The episode metrics (uavmarl.envs.metrics) recounted by hand, entry by entry, from a real
rollout of a tiny world; the greedy rollout (uavmarl.envs.rollout) acts deterministically and
without gradients."""
from __future__ import annotations

import pytest
import torch
from conftest import shared_scope
from torchrl.envs.utils import ExplorationType, exploration_type

from uavmarl.envs import UAVBSEnv
from uavmarl.envs.metrics import episode_means, episode_metrics, episode_values, served_by
from uavmarl.envs.rollout import greedy_episodes

E, T, M, N = 3, 4, 2, 6
# a battery of 500 mAh empties within the episode, and a non-agent fails at p = 0.5 per step: the
# counts at t = T are exercised (at seed 12 each changes after the second step and on the last)
CFG = {"n_ues": N, "n_agents": M, "n_nonagents": 1, "episode_steps": T, "nonagent_failure_prob": 0.5, "battery_mah": 500.0}


@pytest.fixture(scope=shared_scope)
def rollout():
    env = UAVBSEnv(CFG, num_envs=E, seed=12)
    torch.manual_seed(0)
    return env.rollout(T, break_when_any_done=False)  # uniform random actions


def test_every_episode_value_by_hand(rollout):
    v = episode_values(rollout, M)
    info, reward = rollout["next", "info"], rollout["next", "agents", "reward"][..., 0]  # [E, T, M]
    for e in range(E):
        serving = info["serving_uav"][e]  # [T, N]
        assert v["return"][e].item() == pytest.approx(sum(reward[e, t, m].item() for t in range(T) for m in range(M)), rel=1e-6)
        for m in range(M):
            assert v["return_agent"][e, m].item() == pytest.approx(sum(reward[e, t, m].item() for t in range(T)), rel=1e-6)
            qos = sum(info["qos"][e, t, n].item() for t in range(T) for n in range(N) if serving[t, n].item() == m)
            assert v["qos_agent"][e, m].item() == pytest.approx(qos, rel=1e-5, abs=1e-6)
        assert v["support_rate"][e].item() == pytest.approx(sum(info["support_rate"][e, t, 0].item() for t in range(T)) / T, rel=1e-6)
        assert v["overlap"][e].item() == pytest.approx(sum(info["overlap"][e, t, 0].item() for t in range(T)) / T, rel=1e-6)
        assert v["qos_total"][e].item() == pytest.approx(sum(info["qos"][e, t].sum().item() for t in range(T)) / T, rel=1e-5)
        by_agents = [sum(0 <= serving[t, n].item() < M for n in range(N)) for t in range(T)]
        by_nonagents = [sum(serving[t, n].item() >= M for n in range(N)) for t in range(T)]
        assert v["served_by_agents"][e].item() == pytest.approx(sum(by_agents) / T)
        assert v["served_by_nonagents"][e].item() == pytest.approx(sum(by_nonagents) / T)
        energy = info["energy"][e]  # [T, M]
        assert v["energy_mean"][e].item() == pytest.approx(energy.double().mean().item(), rel=1e-6)
        assert v["energy_final"][e].item() == pytest.approx(sum(energy[T - 1, m].item() for m in range(M)) / M, rel=1e-6)
        assert v["discharged"][e].item() == sum(energy[T - 1, m].item() <= 0 for m in range(M))
        failed = sum(not info["uav_active"][e, T - 1, j].item() for j in range(M, M + 1))
        assert v["nonagent_failures"][e].item() == failed
    # each count is exercised: UEs served by the non-agent, agents that run empty and a non-agent
    # that fails during the episode, so that a count taken at another step than t = T differs
    active = info["uav_active"]
    assert v["served_by_nonagents"].sum() > 0
    assert (info["energy"][:, 1] <= 0).sum() < v["discharged"].sum() < E * M
    assert (~active[:, 1, M:]).sum() < v["nonagent_failures"].sum()
    assert (info["energy"][:, T - 2] <= 0).sum() < v["discharged"].sum()
    assert (~active[:, T - 2, M:]).sum() < v["nonagent_failures"].sum()


def test_means_and_the_whole_episode_check(rollout):
    v = episode_values(rollout, M)
    means = episode_means(v)
    assert set(means) == {k for k in v if k not in ("return_agent", "qos_agent")} | {f"return_agent{m}" for m in range(M)}
    for k in ("return", "support_rate", "discharged"):
        assert means[k] == pytest.approx(v[k].float().mean().item())
    for m in range(M):
        assert means[f"return_agent{m}"] == pytest.approx(v["return_agent"][:, m].mean().item())
    assert episode_metrics(rollout, M) == means
    with pytest.raises(ValueError, match="^episode_metrics needs one whole episode per row"):
        episode_metrics(rollout[:, :-1], M)  # rows cut before their end
    twice = rollout.clone()
    twice["next", "done"][:, 1] = True  # every row ends with done but holds another
    with pytest.raises(ValueError, match="^episode_metrics needs one whole episode per row"):
        episode_metrics(twice, M)


def test_served_by_splits_agents_nonagents_and_none():
    agents, nonagents = served_by(torch.tensor([-1, 0, 1, 2, 3]), 2)
    assert agents.tolist() == [False, True, True, False, False]
    assert nonagents.tolist() == [False, False, False, True, True]


def test_greedy_episodes_act_deterministically_without_gradients():
    env = UAVBSEnv(CFG, num_envs=E, seed=5)
    seen = []

    def policy(td):
        seen.append((exploration_type(), torch.is_grad_enabled()))
        return td.set(env.action_key, torch.zeros(E, M, dtype=torch.int64))

    ro = greedy_episodes(env, policy)
    assert ro.batch_size == torch.Size([E, T]) and bool(ro["next", "done"][:, -1].all())
    assert seen == [(ExplorationType.DETERMINISTIC, False)] * T
