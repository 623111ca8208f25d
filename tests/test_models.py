"""Networks: CommNet against a hand-written per-agent loop, its structure (no communication
with one agent, permutation equivariance, gradient flow), per-agent parameters, the
dependence structure of each method's actor and of the critic, and Xavier init.

References are written here from docs/model.md "Networks", reading only the modules' weights.
"""
from __future__ import annotations

import math

import pytest
import torch
from omegaconf import OmegaConf

from uavmarl.models import CommNet, MultiAgentCommNet, build_actor_net, build_critic_net

D, H, A = 6, 8, 7  # small observation, hidden and action sizes keep every test instant


def model_cfg(actor="commnet", depth=3, num_cells=H, init="xavier", activation="relu", trunk="shared", advantage="actor",
              share_params=False):
    return OmegaConf.create(dict(actor=actor, depth=depth, num_cells=num_cells, activation=activation, init=init, trunk=trunk,
                                 advantage=advantage, share_params=share_params))


def relu(x):
    return torch.clamp(x, min=0.0)


def linear(w, b, x):
    """``w @ x + b`` for one vector, written out as a sum over input units."""
    return torch.stack([sum(w[r, i] * x[i] for i in range(x.shape[0])) + b[r] for r in range(w.shape[0])])


def ref_commnet(p: dict[str, torch.Tensor], obs: torch.Tensor, comm_layers: int) -> torch.Tensor:
    """docs/model.md "Networks" CommNet for one sample ``obs [M, D]`` from weights ``p`` (names as ``CommNet``'s),
    one agent at a time: h_j = ReLU(enc(o_j)); c_j = mean_{j' != j} h_j' (0 if M = 1);
    h_j = ReLU(f([h_j, c_j])); out = head(concat_j h_j)."""
    M = obs.shape[0]
    h = [relu(linear(p["encoder.weight"], p["encoder.bias"], obs[j])) for j in range(M)]
    for layer in range(comm_layers):
        w, b = p[f"comm.{layer}.weight"], p[f"comm.{layer}.bias"]
        new = []
        for j in range(M):
            others = [h[k] for k in range(M) if k != j]
            c = sum(others) / len(others) if others else torch.zeros_like(h[j])
            new.append(relu(linear(w, b, torch.cat([h[j], c]))))
        h = new
    return linear(p["head.weight"], p["head.bias"], torch.cat(h))


def commnet64(M, comm_layers=2, seed=0):
    torch.manual_seed(seed)
    return CommNet(M, D, A, num_cells=H, comm_layers=comm_layers).double()


def single_params(net: CommNet) -> dict[str, torch.Tensor]:
    return {k: v.detach() for k, v in net.named_parameters()}


def agent_params(net: MultiAgentCommNet, i: int) -> dict[str, torch.Tensor]:
    return {k: v.detach() for k, v in net.params[i].flatten_keys(".").items()}


# ---------------------------------------------------------------- CommNet equations


@pytest.mark.parametrize("M,comm_layers", [(2, 1), (3, 2), (4, 3)])
def test_commnet_matches_hand_written_loop(M, comm_layers):
    net = commnet64(M, comm_layers, seed=M)
    obs = torch.randn(5, M, D, dtype=torch.float64)
    out = net(obs)
    assert out.shape == (5, A)
    p = single_params(net)
    for b in range(obs.shape[0]):
        torch.testing.assert_close(out[b], ref_commnet(p, obs[b], comm_layers), rtol=0, atol=1e-12)


def test_commnet_extra_batch_dims():
    net = commnet64(3)
    obs = torch.randn(2, 4, 3, D, dtype=torch.float64)
    out = net(obs)
    assert out.shape == (2, 4, A)
    torch.testing.assert_close(out[1, 2], ref_commnet(single_params(net), obs[1, 2], 2), rtol=0, atol=1e-12)


def test_commnet_one_agent_has_no_communication():
    net = commnet64(1, comm_layers=3, seed=3)
    obs = torch.randn(6, 1, D, dtype=torch.float64)
    p = single_params(net)
    for b in range(obs.shape[0]):
        # the same net with the c half of every communication layer's input zeroed, by hand
        h = relu(p["encoder.weight"] @ obs[b, 0] + p["encoder.bias"])
        for layer in range(3):
            w = p[f"comm.{layer}.weight"]
            h = relu(w @ torch.cat([h, torch.zeros(H, dtype=torch.float64)]) + p[f"comm.{layer}.bias"])
        expected = p["head.weight"] @ h + p["head.bias"]
        torch.testing.assert_close(net(obs[b : b + 1])[0], expected, rtol=0, atol=1e-12)
    # and the c half of the weights is then irrelevant: scrambling it changes nothing
    before = net(obs)
    with torch.no_grad():
        for f in net.comm:
            f.weight[:, H:] = torch.randn_like(f.weight[:, H:]) * 10
    torch.testing.assert_close(net(obs), before, rtol=0, atol=0)


def test_commnet_communication_is_used_with_several_agents():
    """Counterpart of the M = 1 test: with M > 1 the c half of the weights matters."""
    net = commnet64(3)
    obs = torch.randn(4, 3, D, dtype=torch.float64)
    before = net(obs)
    with torch.no_grad():
        net.comm[0].weight[:, H:] += 1.0
    assert not torch.allclose(net(obs), before)


@pytest.mark.parametrize("M", [2, 3, 5])
def test_commnet_hidden_is_permutation_equivariant(M):
    net = commnet64(M, comm_layers=3, seed=10 + M)
    obs = torch.randn(7, M, D, dtype=torch.float64)
    hidden = net.hidden(obs)
    assert hidden.shape == (7, M, H)
    g = torch.Generator().manual_seed(M)
    for _ in range(5):
        perm = torch.randperm(M, generator=g)
        torch.testing.assert_close(net.hidden(obs[:, perm]), hidden[:, perm], rtol=0, atol=1e-12)
    # and the agents' hidden states are not all equal (equivariance is not trivial)
    assert not torch.allclose(hidden[:, 0], hidden[:, 1])


def test_commnet_gradients_reach_every_input_agent_and_parameter():
    M = 4
    net = commnet64(M, comm_layers=3, seed=1)
    obs = torch.randn(8, M, D, dtype=torch.float64, requires_grad=True)
    weights = torch.randn(8, A, dtype=torch.float64)
    (net(obs) * weights).sum().backward()
    for j in range(M):
        assert obs.grad[:, j].abs().sum() > 0, f"no gradient reaches agent {j}'s observation"
    for name, p in net.named_parameters():
        assert p.grad is not None and p.grad.abs().sum() > 0, name


def test_commnet_output_of_each_agent_row_reaches_each_output():
    """Every output unit depends on every agent's observation (the head reads all h_j)."""
    M = 3
    net = commnet64(M)
    obs = torch.randn(M, D, dtype=torch.float64)
    jac = torch.autograd.functional.jacobian(lambda o: net(o), obs)  # [A, M, D]
    for j in range(M):
        assert (jac[:, j].abs().sum(-1) > 0).all()


# ---------------------------------------------------------------- MultiAgentCommNet


def make_macommnet(n_agents, n_input_agents, comm_layers=2, seed=0, share_params=False):
    torch.manual_seed(seed)
    return MultiAgentCommNet(D, A, n_agents, n_input_agents=n_input_agents, share_params=share_params,
                             num_cells=H, comm_layers=comm_layers).double()


def test_multiagent_commnet_unshared_matches_each_agents_commnet():
    M = 3
    net = make_macommnet(M, M, seed=4)
    obs = torch.randn(5, M, D, dtype=torch.float64)
    out = net(obs)
    assert out.shape == (5, M, A)
    for i in range(M):
        p = agent_params(net, i)
        # a stand-alone CommNet with agent i's weights
        single = CommNet(M, D, A, num_cells=H, comm_layers=2).double()
        single.load_state_dict(p)
        torch.testing.assert_close(out[:, i], single(obs), rtol=0, atol=1e-12)
        for b in range(2):
            torch.testing.assert_close(out[b, i], ref_commnet(p, obs[b], 2), rtol=0, atol=1e-12)


def test_multiagent_commnet_unshared_has_per_agent_parameters():
    M = 3
    net = make_macommnet(M, M, seed=5)
    for name, p in net.params.items(True, True):
        assert p.shape[0] == M, name
        for i in range(1, M):
            assert not torch.equal(p[0], p[i]), name
    # identical observation rows still give different outputs per agent (own weights)
    row = torch.randn(1, 1, D, dtype=torch.float64)
    out = net(row.expand(4, M, D))
    for i in range(M):
        for k in range(i + 1, M):
            assert not torch.allclose(out[:, i], out[:, k]), (i, k)


def test_multiagent_commnet_gradients_reach_every_agents_parameters():
    M = 3
    net = make_macommnet(M, M, seed=6)
    obs = torch.randn(8, M, D, dtype=torch.float64, requires_grad=True)
    (net(obs) * torch.randn(8, M, A, dtype=torch.float64)).sum().backward()
    for j in range(M):
        assert obs.grad[:, j].abs().sum() > 0
    for name, p in net.named_parameters():
        assert p.grad is not None, name
        for i in range(M):
            assert p.grad[i].abs().sum() > 0, (name, i)


def test_multiagent_commnet_rejects_wrong_shape():
    net = make_macommnet(2, 3)
    with pytest.raises(ValueError):
        net(torch.randn(4, 2, D, dtype=torch.float64))


# ---------------------------------------------------------------- actors: dependence structure


def changes(net, obs, k):
    """Outputs before and after changing agent ``k``'s observation only."""
    other = obs.clone()
    other[..., k, :] += torch.randn_like(other[..., k, :])
    with torch.no_grad():
        return net(obs), net(other)


@pytest.mark.parametrize("M", [2, 4])
def test_leader_commnet_followers_see_only_themselves_leader_sees_all(M):
    torch.manual_seed(M)
    net = build_actor_net(model_cfg("leader_commnet"), D, A, M, device="cpu").double()
    obs = torch.randn(3, M, D, dtype=torch.float64)
    assert net(obs).shape == (3, M, A)
    for k in range(M):
        before, after = changes(net, obs, k)
        for i in range(M - 1):  # followers
            if i == k:
                assert not torch.allclose(after[:, i], before[:, i]), f"follower {i} ignores its own obs"
            else:
                assert torch.equal(after[:, i], before[:, i]), f"follower {i} depends on agent {k}'s obs"
        assert not torch.allclose(after[:, M - 1], before[:, M - 1]), f"leader ignores agent {k}'s obs"


def test_leader_commnet_leader_is_a_commnet_over_all_observations():
    M = 3
    torch.manual_seed(0)
    net = build_actor_net(model_cfg("leader_commnet", depth=3), D, A, M, device="cpu").double()
    obs = torch.randn(2, M, D, dtype=torch.float64)
    out = net(obs)
    p = agent_params(net.leader, 0)
    for b in range(2):
        torch.testing.assert_close(out[b, M - 1], ref_commnet(p, obs[b], comm_layers=2), rtol=0, atol=1e-12)


def test_leader_commnet_with_one_agent():
    torch.manual_seed(0)
    net = build_actor_net(model_cfg("leader_commnet"), D, A, 1, device="cpu").double()
    obs = torch.randn(3, 1, D, dtype=torch.float64)
    assert net(obs).shape == (3, 1, A)


def test_dnn_actor_has_no_cross_agent_dependence():
    M = 3
    torch.manual_seed(1)
    net = build_actor_net(model_cfg("dnn"), D, A, M, device="cpu").double()
    obs = torch.randn(3, M, D, dtype=torch.float64)
    for k in range(M):
        before, after = changes(net, obs, k)
        for i in range(M):
            if i == k:
                assert not torch.allclose(after[:, i], before[:, i])
            else:
                assert torch.equal(after[:, i], before[:, i]), (i, k)


def test_commnet_actor_every_agent_depends_on_every_observation():
    M = 3
    torch.manual_seed(2)
    net = build_actor_net(model_cfg("commnet"), D, A, M, device="cpu").double()
    obs = torch.randn(3, M, D, dtype=torch.float64)
    for k in range(M):
        before, after = changes(net, obs, k)
        for i in range(M):
            assert not torch.allclose(after[:, i], before[:, i]), (i, k)


def test_actor_depth_gives_depth_plus_one_dense_layers():
    """docs/model.md "Networks": depth 5 -> 6 dense layers (5 hidden + output) for both DNN and CommNet."""
    torch.manual_seed(0)
    for actor in ("dnn", "commnet"):
        net = build_actor_net(model_cfg(actor, depth=5, num_cells=64), D, A, 3, device="cpu")
        weights = [k for k, _ in net.params.items(True, True) if k[-1] == "weight"]
        assert len(weights) == 6, (actor, weights)


def test_unknown_actor_raises():
    with pytest.raises(ValueError, match="actor"):
        build_actor_net(model_cfg("transformer"), D, A, 3, device="cpu")


# ---------------------------------------------------------------- critic


@pytest.mark.parametrize("trunk", ["shared", "per_agent"])
def test_critic_rows_are_per_agent_and_centralised(trunk):
    M = 3
    torch.manual_seed(3)
    net = build_critic_net(model_cfg(trunk=trunk), D, A, M, device="cpu").double()
    obs = torch.randn(4, M, D, dtype=torch.float64)
    out = net(obs)
    assert out.shape == (4, M, A)
    for i in range(M):
        for k in range(i + 1, M):
            assert not torch.allclose(out[:, i], out[:, k]), f"critic rows {i} and {k} are equal"
    # identical observation rows: rows still differ (per-agent heads or nets, not a copied output)
    same = net(torch.randn(1, 1, D, dtype=torch.float64).expand(4, M, D))
    assert not torch.allclose(same[:, 0], same[:, 1])
    for k in range(M):
        before, after = changes(net, obs, k)
        for i in range(M):
            assert not torch.allclose(after[:, i], before[:, i]), f"Q_{i} ignores agent {k}'s obs"


def test_joint_action_critic_reads_the_others_actions_not_its_own():
    """``Q_m(o_1..o_M, a_{-m}, .)``: row m changes with any other agent's action and with every
    observation, never with agent m's own action (it scores all of them)."""
    M = 3
    torch.manual_seed(4)
    net = build_critic_net(model_cfg(trunk="joint_action"), D, A, M, device="cpu").double()
    obs = torch.randn(5, M, D, dtype=torch.float64)
    action = torch.randint(0, A, (5, M))
    out = net(obs, action)
    assert out.shape == (5, M, A)
    for k in range(M):
        moved = action.clone()
        moved[:, k] = (moved[:, k] + 1) % A
        after = net(obs, moved)
        for i in range(M):
            if i == k:
                torch.testing.assert_close(after[:, i], out[:, i])
            else:
                assert not torch.allclose(after[:, i], out[:, i]), f"Q_{i} ignores agent {k}'s action"
        obs_k = obs.clone()
        obs_k[:, k] += 1.0
        assert all(not torch.allclose(net(obs_k, action)[:, i], out[:, i]) for i in range(M))


@pytest.mark.parametrize("advantage,actor,central", [
    ("own", "commnet", [False, False, False]),
    ("all", "dnn", [True, True, True]),
    ("actor", "leader_commnet", [False, False, True]),
    ("actor", "commnet", [True, True, True]),
    ("actor", "dnn", [False, False, False]),
])
def test_dueling_critic_advantage_reads_what_it_is_told(advantage, actor, central):
    """``Q_m = V_m(o_1..o_M) + A_m(x_m, .) - mean A_m``: every observation moves Q_m; another agent's
    observation changes Q_m's action differences exactly when A_m reads every observation
    (``advantage: all``, or ``actor`` for an agent whose actor is a CommNet), the own one always."""
    M = 3
    torch.manual_seed(5)
    net = build_critic_net(model_cfg(trunk="dueling", advantage=advantage), D, A, M, device="cpu", actor=model_cfg(actor)).double()
    obs = torch.randn(4, M, D, dtype=torch.float64)
    out = net(obs)
    assert out.shape == (4, M, A)
    torch.testing.assert_close(out.mean(-1), net.value(obs).squeeze(-1))  # the advantage is centred
    gaps = lambda q: q - q[..., :1]  # noqa: E731
    for k in range(M):
        before, after = changes(net, obs, k)
        for i in range(M):
            assert not torch.allclose(after[:, i], before[:, i]), f"Q_{i} ignores agent {k}'s obs"
            if i == k or central[i]:
                assert not torch.allclose(gaps(after[:, i]), gaps(before[:, i])), f"A_{i} ignores agent {k}'s obs"
            else:
                torch.testing.assert_close(gaps(after[:, i]), gaps(before[:, i]))


# ---------------------------------------------------------------- Xavier init


def all_linear_weights(net):
    """(name, [n_agents, out, in] weight or [n_agents, out] bias) of every built net; a net that
    is not a multi-agent net (the shared-trunk critic) counts as one agent."""
    if hasattr(net, "params"):
        return [(".".join(k), v.detach()) for k, v in net.params.items(True, True)]
    return [(k, v.detach().unsqueeze(0)) for k, v in net.named_parameters()]


def nets_under_test(init):
    torch.manual_seed(0)
    cfg = model_cfg(num_cells=64, depth=3, init=init)
    M, D_big = 3, 185
    return {
        "dnn": build_actor_net(OmegaConf.merge(cfg, {"actor": "dnn"}), D_big, A, M, device="cpu"),
        "commnet": build_actor_net(cfg, D_big, A, M, device="cpu"),
        "leader": build_actor_net(OmegaConf.merge(cfg, {"actor": "leader_commnet"}), D_big, A, M, device="cpu").leader,
        "followers": build_actor_net(OmegaConf.merge(cfg, {"actor": "leader_commnet"}), D_big, A, M, device="cpu").followers,
        "critic": build_critic_net(cfg, D_big, A, M, device="cpu"),
        "critic_per_agent": build_critic_net(OmegaConf.merge(cfg, {"trunk": "per_agent"}), D_big, A, M, device="cpu"),
    }


def test_xavier_init_zero_biases_and_uniform_weights_in_bound():
    for label, net in nets_under_test("xavier").items():
        for name, p in all_linear_weights(net):
            if name.endswith("bias"):
                assert torch.equal(p, torch.zeros_like(p)), f"{label}.{name} not zero"
                continue
            for i, w in enumerate(p):  # each agent's own matrix
                fan_out, fan_in = w.shape
                bound = math.sqrt(6.0 / (fan_in + fan_out))
                assert w.abs().max() <= bound + 1e-7, f"{label}.{name}[{i}] outside the Xavier bound"
                if w.numel() >= 64 * 64:
                    # uniform on [-b, b]: the sample fills the range and has std b / sqrt(3)
                    # (PyTorch's default init has a much smaller bound, 1/sqrt(fan_in))
                    assert w.abs().max() > 0.95 * bound, f"{label}.{name}[{i}] not spread to the bound"
                    assert abs(float(w.std()) - bound / math.sqrt(3)) < 0.1 * bound / math.sqrt(3)
            if p.shape[0] > 1 and name.endswith("weight"):
                assert not torch.equal(p[0], p[1]), f"{label}.{name}: agents share one initialisation"


def test_default_init_is_not_xavier():
    """The ``init`` switch matters: PyTorch's default init leaves non-zero biases."""
    for label, net in nets_under_test("default").items():
        biases = [p for name, p in all_linear_weights(net) if name.endswith("bias")]
        assert any(b.abs().sum() > 0 for b in biases), label


@pytest.mark.parametrize("actor,shared_rows", [("dnn", [0, 1, 2]), ("commnet", [0, 1, 2]), ("leader_commnet", [0, 1])])
def test_share_params_gives_one_set_of_weights_to_the_agents_of_one_kind(actor, shared_rows):
    """``share_params``: agents of one kind (all of them for dnn and commnet, the followers for
    leader_commnet) compute the same function, so agents with equal inputs give equal outputs, and
    the net holds one agent's weights; without it they differ."""
    M = 3
    torch.manual_seed(6)
    obs = torch.randn(4, 1, D).expand(4, M, D)  # every agent sees the same row
    for share in (True, False):
        net = build_actor_net(model_cfg(actor, share_params=share), D, A, M, device="cpu")
        out = net(obs)
        first, *rest = shared_rows
        for r in rest:
            assert torch.allclose(out[:, r], out[:, first]) == share, (share, r)
    n = lambda share: sum(p.numel() for p in build_actor_net(model_cfg(actor, share_params=share), D, A, M, device="cpu").parameters())  # noqa: E731
    assert n(True) < n(False)
