"""The critics of ``method.critic`` (uavmarl/models/critics.py): what each advantage reads, the
attention critic's masking and flat parameters, the heard advantage's messages against the
CommNet's equations, the residual trunk written out by hand, and the schema's refusals.

The dependence tests change one agent's observation and look at the action *gaps* of ``Q_m``
(``Q_m(a) - Q_m(0)``), which only the advantage moves (docs/model.md, "Critics")."""
from __future__ import annotations

import pytest
import torch
from omegaconf import OmegaConf
from test_learning import make_method

from uavmarl.models import build_actor_net, build_critic_net
from uavmarl.models.critics import AttentionCritic, ResidualMLP, message_widths
from uavmarl.schema.method import CriticConfig

D, H, A, K = 6, 8, 7, 3


def critic_cfg(**kw):
    base = dict(trunk="dueling", advantage="own", depth=3, num_cells=H, activation="relu", init="xavier", layer_norm=False,
                residual=False, heads=2)
    return OmegaConf.create({**base, **kw})


def actor_cfg(actor: str):
    return OmegaConf.create(dict(actor=actor, depth=3, num_cells=H, activation="relu", init="xavier", share_params=False, message_dim=K))


def gaps(q: torch.Tensor) -> torch.Tensor:
    return q - q[..., :1]


def moved(obs: torch.Tensor, k: int) -> torch.Tensor:
    other = obs.clone()
    other[..., k, :] += 1.0
    return other


@pytest.mark.parametrize("cfg", [dict(advantage="all_per_agent"), dict(trunk="attention"), dict(advantage="all", layer_norm=True, residual=True),
                                 dict(advantage="all_per_agent", layer_norm=True, residual=True)])
def test_crediting_critics_rank_each_agents_actions_from_every_row(cfg):
    M = 3
    torch.manual_seed(0)
    net = build_critic_net(critic_cfg(**cfg), D, A, M, device="cpu").double()
    obs = torch.randn(4, M, D, dtype=torch.float64)
    with torch.no_grad():
        out = net(obs)
        assert out.shape == (4, M, A)
        for k in range(M):
            after = net(moved(obs, k))
            for m in range(M):
                assert not torch.allclose(gaps(after[:, m]), gaps(out[:, m])), f"A_{m} ignores agent {k}'s row"
        # equal rows for every agent: the agents' rows still differ (their own nets, heads or identities)
        same = net(torch.randn(1, 1, D, dtype=torch.float64).expand(4, M, D))
    assert not torch.allclose(same[:, 0], same[:, 1])


def test_all_per_agent_has_one_mlp_per_agent_of_the_own_row_critics_size_over_every_row():
    """Capacity against input: ``all_per_agent`` is the own-row critic with ``M·D`` inputs per MLP."""
    M = 4
    count = lambda net: sum(p.numel() for p in net.parameters())  # noqa: E731
    own = build_critic_net(critic_cfg(advantage="own"), D, A, M, device="cpu")
    per_agent = build_critic_net(critic_cfg(advantage="all_per_agent"), D, A, M, device="cpu")
    assert count(per_agent) - count(own) == M * (M * D - D) * H  # only the first layer's inputs grow


def test_attention_critic_attends_only_to_the_others_and_stays_flat_as_M_grows():
    torch.manual_seed(1)
    net = AttentionCritic(critic_cfg(trunk="attention"), D, A, 2, device="cpu").double()
    obs = torch.randn(5, 2, D, dtype=torch.float64)
    # with M = 2 each agent attends to the one other agent: weight 1, so x_m = v_{other}, and agent m's
    # head input is [e_m, v_other]; written out from the weights
    ident = torch.eye(2, dtype=torch.float64).expand(5, 2, 2)
    e = torch.relu(net.encoder[0](torch.cat([obs, ident], -1)))
    v = e @ net.qkv.weight[2 * H:].T
    want = net.head(torch.cat([e, v.flip(-2)], -1))
    torch.testing.assert_close(net(obs), want)
    count = lambda M: sum(p.numel() for p in AttentionCritic(critic_cfg(trunk="attention"), D, A, M, device="cpu").parameters())  # noqa: E731
    assert count(8) - count(4) == 4 * H  # only the one-hot identity's encoder weights


def test_residual_trunk_by_hand_has_the_plain_mlps_parameters():
    torch.manual_seed(2)
    net = ResidualMLP(D, A, depth=3, num_cells=H, activation_class=torch.nn.ReLU, layer_norm=False).double()
    x = torch.randn(4, D, dtype=torch.float64)
    h = torch.relu(net.inp(x))
    for block in net.blocks:
        h = h + torch.relu(block(h))
    torch.testing.assert_close(net(x), net.out(h))
    plain = build_critic_net(critic_cfg(trunk="shared"), D, A, 2, device="cpu")
    residual = build_critic_net(critic_cfg(trunk="shared", residual=True), D, A, 2, device="cpu")
    assert sum(p.numel() for p in plain.parameters()) == sum(p.numel() for p in residual.parameters())


def test_layer_norm_keeps_its_unit_gain_under_xavier_init():
    net = build_critic_net(critic_cfg(advantage="all", layer_norm=True, residual=True), D, A, 3, device="cpu")
    gains = [p for name, p in net.named_parameters() if "norms" in name and name.endswith("weight")]
    assert gains and all(torch.equal(g, torch.ones_like(g)) for g in gains)


def test_heard_critic_of_a_method_without_messages_is_the_own_row_critic():
    M = 4
    torch.manual_seed(3)
    own = build_critic_net(critic_cfg(advantage="own"), D, A, M, device="cpu", actor=actor_cfg("dnn"))
    torch.manual_seed(3)
    heard = build_critic_net(critic_cfg(advantage="heard"), D, A, M, device="cpu", actor=actor_cfg("dnn"))
    assert message_widths(actor_cfg("dnn"), M) == [0] * M
    obs = torch.randn(5, M, D)
    torch.testing.assert_close(heard(obs), own(obs), rtol=0, atol=0)


def test_leaders_message_is_the_mean_of_the_others_final_hidden_states():
    M = 3
    torch.manual_seed(4)
    net = build_actor_net(actor_cfg("leader_commnet"), D, A, M, device="cpu").double()
    obs = torch.randn(2, M, D, dtype=torch.float64)
    with net.leader.params[0].to_module(net.leader._empty_net):
        h = net.leader._empty_net.hidden(obs)  # [2, M, H]
    msgs = net.messages(obs)
    assert msgs.shape == (2, M, H)
    torch.testing.assert_close(msgs[:, -1], h[:, :-1].mean(-2))  # the leader, row M-1, hears rows 0..M-2
    assert torch.equal(msgs[:, :-1], torch.zeros_like(msgs[:, :-1]))  # the DNN followers hear nothing


def test_broadcast_followers_hear_the_leaders_message_and_comp2_agents_their_own_commnets():
    M = 3
    torch.manual_seed(5)
    bc = build_actor_net(actor_cfg("leader_broadcast"), D, A, M, device="cpu").double()
    obs = torch.randn(2, M, D, dtype=torch.float64)
    u = torch.tanh(bc.leader(obs)[..., A:])  # [2, 1, K]
    torch.testing.assert_close(bc.messages(obs)[:, :-1, :K], u.expand(2, M - 1, K))
    comp2 = build_actor_net(actor_cfg("commnet"), D, A, M, device="cpu").double()
    msgs = comp2.messages(obs)
    for m in range(M):
        with comp2.params[m].to_module(comp2._empty_net):
            h = comp2._empty_net.hidden(obs)
        torch.testing.assert_close(msgs[:, m], (h.sum(-2) - h[:, m]) / (M - 1))


def test_heard_advantage_reads_the_message_only_where_the_actor_hears():
    M = 3
    cfg = actor_cfg("leader_commnet")
    net = build_critic_net(critic_cfg(advantage="heard"), D, A, M, device="cpu", actor=cfg).double()
    obs, msgs = torch.randn(4, M, D, dtype=torch.float64), torch.randn(4, M, H, dtype=torch.float64)
    other = msgs + 1.0
    with torch.no_grad():
        before, after = net(obs, msgs), net(obs, other)
    torch.testing.assert_close(gaps(after[:, :-1]), gaps(before[:, :-1]))  # the followers' advantages: own rows only
    assert not torch.allclose(gaps(after[:, -1]), gaps(before[:, -1]))  # the leader's: its message


def test_heard_update_gives_the_critic_detached_messages():
    """Under ``advantage: heard`` an update writes what the actors hear into the sample, at s and s',
    and the critic's TD loss sends no gradient into the actor."""
    from test_learning import ACTION, REWARD, TERMINATED, hand_batch
    _cfg, env, method = make_method("method=proposed", "method.critic.advantage=heard")
    assert method.hears and ("agents", "messages") in method.loss.qvalue_network.in_keys
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    with torch.no_grad():
        want = method.actor_net.messages(batch.get(("agents", "observation")))  # the actor before the step
    method.update(batch)
    torch.testing.assert_close(batch.get(("agents", "messages")), want)
    assert batch.get(("next", "agents", "messages")).shape == batch.get(("agents", "messages")).shape
    method.loss.zero_grad()
    method.loss(batch)["loss_qvalue"].backward()
    assert all(p.grad is None or not p.grad.any() for p in method.loss.actor_network_params.values(True, True))


@pytest.mark.parametrize("fields,named", [
    (dict(trunk="shared", advantage="heard"), "method.critic.advantage"),
    (dict(trunk="attention", heads=3), "method.critic.heads"),
    (dict(trunk="attention", depth=1), "method.critic.depth"),
    (dict(advantage="everything"), "method.critic.advantage"),
])
def test_bad_critic_settings_name_the_field(fields, named):
    with pytest.raises(ValueError) as info:
        CriticConfig(**{**critic_cfg(), **fields})
    assert str(info.value).startswith(f"{named}: "), str(info.value)


def test_a_method_that_hears_nothing_learns_the_same_under_heard_as_under_own():
    """CTDE-DNN under ``advantage: heard`` is CTDE-DNN under ``own``: the same critic and the same
    updates, value for value (so the heard critic costs it nothing by construction)."""
    from test_learning import ACTION, REWARD, TERMINATED, hand_batch

    losses = {}
    for advantage in ("own", "heard"):
        torch.manual_seed(7)
        _cfg, env, method = make_method("method=ctde_dnn", f"method.critic.advantage={advantage}")
        assert not method.hears
        batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
        losses[advantage] = [method.update(batch.clone()) for _ in range(3)]
    assert losses["heard"] == losses["own"]
