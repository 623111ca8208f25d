"""Communication: the broadcast leader (``leader_broadcast``: the followers read the leader's message),
and how listening is measured (``uavmarl.evaluation.records``): what the leader hears under an
intervention, the causal influence of Lowe et al. (2019) against hand-computed values, and the
probe's controls."""
from __future__ import annotations

import math

import pytest
import torch
from omegaconf import OmegaConf
from torch import nn

from uavmarl.evaluation.records import causal_influence, heard_logits
from uavmarl.models import build_actor_net, build_critic_net

D, H, A, K = 6, 8, 7, 3


def model_cfg(actor: str, **kw):
    return OmegaConf.create(dict(actor=actor, depth=3, num_cells=H, activation="relu", init="xavier", share_params=False,
                                 message_dim=K, trunk="dueling", advantage="actor", **kw))


def net_of(actor: str, M: int = 4, seed: int = 0) -> nn.Module:
    torch.manual_seed(seed)
    return build_actor_net(model_cfg(actor), D, A, M, device="cpu").double()


def test_broadcast_followers_hear_every_observation_through_the_message():
    M = 4
    net, obs = net_of("leader_broadcast", M), torch.randn(5, M, D, dtype=torch.float64)
    assert net(obs).shape == (5, M, A)
    assert net.leader.n_agent_outputs == A + K and net.followers.n_agent_inputs == D + K
    for k in range(M):  # any agent's observation reaches every follower (through the leader) and the leader
        other = obs.clone()
        other[:, k] += 1.0
        before, after = net(obs), net(other)
        assert all(not torch.allclose(after[:, i], before[:, i]) for i in range(M))


def test_broadcast_message_is_the_leaders_tanh_outputs_appended_to_each_follower():
    M = 3
    net, obs = net_of("leader_broadcast", M), torch.randn(2, M, D, dtype=torch.float64)
    out = net.leader(obs)  # [2, 1, A + K]
    message = torch.tanh(out[..., A:])
    followers = net.followers(torch.cat([obs[:, :-1], message.expand(2, M - 1, K)], -1))
    torch.testing.assert_close(net(obs), torch.cat([followers, out[..., :A]], -2), rtol=0, atol=0)


def test_broadcast_followers_train_the_leader_end_to_end():
    net, obs = net_of("leader_broadcast"), torch.randn(5, 4, D, dtype=torch.float64)
    net(obs)[:, :-1].sum().backward()  # the followers' logits only
    leader_grads = [p.grad for p in net.leader.parameters()]
    assert leader_grads and all(g is not None and g.abs().sum() > 0 for g in leader_grads)


def test_a_leader_without_message_leaves_the_followers_deaf():
    net, obs = net_of("leader_commnet"), torch.randn(5, 4, D, dtype=torch.float64)
    heard = torch.randn_like(obs)
    torch.testing.assert_close(net(obs, heard=heard)[:, :-1], net(obs)[:, :-1], rtol=0, atol=0)
    assert not torch.allclose(net(obs, heard=heard)[:, -1], net(obs)[:, -1])
    torch.testing.assert_close(net(obs, heard=obs), net(obs), rtol=0, atol=0)


@pytest.mark.parametrize("actor,central", [("leader_broadcast", [True] * 4), ("leader_commnet", [False] * 3 + [True])])
def test_the_critic_advantage_of_actor_reads_what_the_broadcast_actors_read(actor, central):
    cfg = model_cfg(actor)
    critic = build_critic_net(cfg, D, A, 4, device="cpu", actor=cfg)
    assert [(kind, g.stop - g.start) for _, kind, g, _ in critic.groups] == [("own", central.count(False)), ("all", central.count(True))][
        central[0]:]


class LeaderHearsFirstFeature(nn.Module):
    """A toy actor of ``M = 2`` agents, ``D = 1``, two actions: the leader's logits are ``[o_0, 0]`` (what
    it hears of the follower), the follower's ``[0, 0]``."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        lead = torch.stack([obs[..., 0, 0], torch.zeros_like(obs[..., 0, 0])], -1)
        return torch.stack([torch.zeros_like(lead), lead], -2)


def _kl(p: list[float], q: list[float]) -> float:
    return sum(a * math.log(a / b) for a, b in zip(p, q))


def test_causal_influence_against_a_hand_computed_value():
    # three worlds whose follower reads 0, 0, ln 3: world 0 hears worlds 2 and 1 (rows ln 3 and 0), so its
    # leader's p_j are softmax([ln 3, 0]) = [3/4, 1/4] and [1/2, 1/2], the marginal [5/8, 3/8];
    # world 1 hears worlds 0 and 2 (the same pair); world 2 hears worlds 1 and 0 (both 0): no influence
    obs = torch.tensor([[[0.0], [5.0]], [[0.0], [6.0]], [[math.log(3.0)], [7.0]]], dtype=torch.float64)
    one = (_kl([0.75, 0.25], [0.625, 0.375]) + _kl([0.5, 0.5], [0.625, 0.375])) / 2
    got = causal_influence(LeaderHearsFirstFeature(), obs)
    torch.testing.assert_close(got[:, 1], torch.tensor([one, one, 0.0], dtype=torch.float64), rtol=0, atol=1e-12)
    torch.testing.assert_close(got[:, 0], torch.zeros(3, dtype=torch.float64), rtol=0, atol=0)  # the follower hears nothing


def test_heard_logits_give_the_leader_what_it_hears_and_the_followers_their_own_rows():
    net, obs = LeaderHearsFirstFeature(), torch.tensor([[[1.0], [0.0]]])
    heard = torch.tensor([[[4.0], [0.0]]])
    torch.testing.assert_close(heard_logits(net, obs, heard), torch.tensor([[[0.0, 0.0], [4.0, 0.0]]]))


@pytest.mark.parametrize("actor", ["dnn", "leader_commnet", "leader_broadcast", "commnet"])
def test_causal_influence_is_zero_where_no_one_hears_and_positive_where_one_does(actor):
    net, obs = net_of(actor, seed=1), torch.randn(16, 4, D, dtype=torch.float64)
    with torch.no_grad():
        got = causal_influence(net, obs)
    assert got.shape == (16, 4) and (got >= -1e-12).all()
    leader_hears, followers_hear = actor != "dnn", actor == "leader_broadcast"
    assert (got[:, -1].abs().max() > 1e-6) == leader_hears
    assert (got[:, :-1].abs().max() > 1e-6) == followers_hear


def test_causal_influence_needs_two_worlds():
    with pytest.raises(ValueError, match="at least 2 worlds"):
        causal_influence(LeaderHearsFirstFeature(), torch.zeros(1, 2, 1))


@pytest.mark.parametrize("actor,followers_hear", [("leader_broadcast", True), ("leader_commnet", False)])
def test_the_probe_gives_the_broadcast_followers_the_message_of_the_leaders_view(actor, followers_hear):
    from tensordict import TensorDict

    from uavmarl.evaluation.records import LeaderViewPolicy, leader_view
    obs_key, action_key = ("agents", "observation"), ("agents", "action")
    net, obs = net_of(actor, seed=2), torch.randn(64, 4, D, dtype=torch.float64)

    def greedy(td):
        return td.set(action_key, net(td.get(obs_key)).argmax(-1))

    real = LeaderViewPolicy(greedy, "real", net=net)
    acted = real(TensorDict({obs_key: obs}, batch_size=[64])).get(action_key)
    assert torch.equal(acted, net(obs).argmax(-1)) and not real.changed[0].any()
    assert real.influence[0].shape == (64, 4)
    probe = LeaderViewPolicy(greedy, "shuffled", net=net)
    acted = probe(TensorDict({obs_key: obs}, batch_size=[64])).get(action_key)
    assert torch.equal(acted, net(obs, heard=leader_view(obs, "shuffled")).argmax(-1))
    assert probe.changed[0][:, -1].any() and bool(probe.changed[0][:, :-1].any()) == followers_hear
