"""FLOP counts of the actors (docs/model.md "Networks", paper Table V): per-method sums, the analytic
2·Σ in·out of each dense layer, read off the real modules, and scaling with the number of agents."""
from __future__ import annotations

import pytest
import torch
from repo import run_script

from uavmarl.benchmarks import flops as F
from uavmarl.envs.config import load_env_config
from uavmarl.envs.observation import obs_dim
from uavmarl.models.nets import build_actor_net, build_q_net

A = 7  # hover, +-x, +-y, +-z (docs/model.md §2.2)


@pytest.fixture(scope="module")
def report():
    return F.measure()


@pytest.fixture(scope="module")
def actors():
    return {m: F.load_method_config(m).actor for m in ("proposed", "comp1", "comp2")}


def _weights(net):
    """``{name: (out, in)}`` of every dense layer of a one-agent TorchRL multi-agent net."""
    out = {}
    for key, p in net.params.items(True, True):
        if key[-1] == "weight":
            assert p.shape[0] == 1  # one agent
            out[".".join(key[:-1])] = tuple(p.shape[1:])
    return out


def test_comp2_inherits_proposed(actors):
    comp2 = F.load_method_config("comp2")
    assert comp2.name == "comp2" and comp2.algorithm == "ctde_sac"
    assert actors["comp2"].actor == "commnet"
    assert {k: v for k, v in actors["comp2"].items() if k != "actor"} == \
        {k: v for k, v in actors["proposed"].items() if k != "actor"}


def test_defaults_are_the_env_defaults(report):
    env = load_env_config()
    assert (report.n_agents, report.n_nonagents, report.n_ues) == (env.n_agents, env.n_nonagents, env.n_ues)
    assert report.obs_dim == obs_dim(env) == 3 + 1 + (env.n_agents + env.n_nonagents - 1) * 5 + env.n_ues * 6 + 1
    assert report.n_actions == A


def test_method_totals_are_per_agent_sums(report):
    r, M = report.rows, report.n_agents
    for attr in ("flops", "params"):
        dnn, comm = getattr(r["DNN"], attr), getattr(r["CommNet"], attr)
        assert getattr(r["Proposed"], attr) == comm + (M - 1) * dnn
        assert getattr(r["Comp2"], attr) == M * comm


def test_dnn_equals_analytic_of_its_layers(report, actors):
    D, actor = report.obs_dim, actors["comp1"]
    net, x = F._single("dnn", actor, D, A, report.n_agents)
    layers = list(_weights(net).values())
    dims = [D] + [actor.num_cells] * actor.depth + [A]
    assert layers == [(o, i) for i, o in zip(dims, dims[1:])]  # 6 dense layers D -> 64 x5 -> 7
    from_module = 2 * sum(o * i for o, i in layers)
    assert F.count_flops(net, x) == from_module == F.dnn_analytic_flops(D, A, actor.depth, actor.num_cells)
    assert report.rows["DNN"].flops == from_module == report.rows["DNN"].analytic
    assert from_module == 2 * (D * 64 + 4 * 64 * 64 + 64 * 7)  # written out for the default sizes
    assert report.rows["DNN"].params == sum(o * i + o for o, i in layers)


def test_commnet_equals_analytic_of_its_layers(report, actors):
    D, M, actor = report.obs_dim, report.n_agents, actors["comp2"]
    H = actor.num_cells
    net, x = F._single("commnet", actor, D, A, M)
    layers = _weights(net)
    comm = [v for k, v in layers.items() if k.startswith("comm.")]
    assert layers["encoder"] == (H, D)
    assert comm == [(H, 2 * H)] * (actor.depth - 1)
    assert layers["head"] == (A, M * H)
    assert len(layers) == actor.depth + 1
    # encoder and communication layers run on each of the M agent rows, the head once
    from_module = 2 * (M * D * H + M * sum(o * i for o, i in comm) + M * H * A)
    assert F.count_flops(net, x) == from_module == F.commnet_analytic_flops(D, A, M, actor.depth, H)
    assert report.rows["CommNet"].flops == from_module == report.rows["CommNet"].analytic
    assert report.rows["CommNet"].params == sum(o * i + o for o, i in layers.values())


@pytest.mark.parametrize("name, method", [("Proposed", "proposed"), ("Comp1", "comp1"), ("Comp2", "comp2")])
def test_method_rows_are_the_real_actor(report, actors, name, method):
    M, D = report.n_agents, report.obs_dim
    if method == "comp1":  # the Q-network it acts with, dueling by default
        assert F.load_method_config("comp1").dueling
        net = build_q_net(actors[method], D, A, M, dueling=True, device="cpu", use_td_params=False)
    else:
        net = build_actor_net(actors[method], D, A, M, device="cpu", use_td_params=False)
    assert F.count_flops(net, torch.zeros(1, M, D)) == report.rows[name].flops
    assert F.count_params(net) == report.rows[name].params


def test_comp1_is_m_dueling_dnns(report):
    # each agent's last layer has 64 x (7 advantages + 1 state value) weights instead of 64 x 7
    M = report.n_agents
    assert report.rows["Comp1"].flops == M * (report.rows["DNN"].flops + 2 * 64)
    assert report.rows["Comp1"].params == M * (report.rows["DNN"].params + 64 + 1)


def test_plain_comp1_is_m_dnns(tmp_path):
    import shutil
    shutil.copytree(F.METHOD_DIR, tmp_path, dirs_exist_ok=True)
    comp1 = tmp_path / "comp1.yaml"
    comp1.write_text(comp1.read_text().replace("dueling: true", "dueling: false"))
    r = F.measure(method_dir=tmp_path)
    assert r.rows["Comp1"].flops == r.n_agents * r.rows["DNN"].flops
    assert r.rows["Comp1"].params == r.n_agents * r.rows["DNN"].params


def test_scaling_with_agents_at_fixed_obs_size(actors):
    D = 100
    def per_agent(kind, M):
        return F.count_flops(*F._single(kind, actors["comp1" if kind == "dnn" else "comp2"], D, A, M))
    def method(m, M):
        return F.count_flops(build_actor_net(actors[m], D, A, M, device="cpu", use_td_params=False), torch.zeros(1, M, D))
    assert per_agent("dnn", 2) == per_agent("dnn", 4)          # a DNN sees its own observation only
    assert per_agent("commnet", 4) == 2 * per_agent("commnet", 2)  # every layer is linear in M
    assert method("comp1", 4) == 2 * method("comp1", 2)
    assert method("comp2", 4) == 4 * method("comp2", 2)        # M CommNets, each linear in M
    assert method("proposed", 4) - method("proposed", 2) == per_agent("commnet", 4) - per_agent("commnet", 2) + 2 * per_agent("dnn", 2)


def test_scaling_with_agents_through_the_env(report):
    small = F.measure(n_agents=2)
    assert small.obs_dim == report.obs_dim - 2 * 5  # two fewer other UAVs in each observation
    assert report.rows["DNN"].flops - small.rows["DNN"].flops == 2 * 64 * 10
    for r in (small, report):
        M, D = r.n_agents, r.obs_dim
        assert r.rows["CommNet"].flops == 2 * M * (D * 64 + 4 * 128 * 64 + 64 * A)
        assert r.rows["Comp2"].flops == M * r.rows["CommNet"].flops


def test_single_agent_proposed_is_one_commnet():
    r = F.measure(n_agents=1)
    assert r.rows["Proposed"].flops == r.rows["CommNet"].flops == r.rows["Comp2"].flops
    assert r.rows["Comp1"].flops == r.rows["DNN"].flops + 2 * 64  # the dueling Q-network's state value


def test_mismatch_raises(monkeypatch):
    monkeypatch.setattr(F, "dnn_analytic_flops", lambda *a: 0)
    with pytest.raises(RuntimeError, match="analytic"):
        F.measure()


def test_paper_values_compose():
    p = F.PAPER_FLOPS
    assert p["Proposed"] == p["CommNet"] + 3 * p["DNN"]
    assert (p["Comp1"], p["Comp2"]) == (4 * p["DNN"], 4 * p["CommNet"])
    assert round(100 * (p["Proposed"] / p["Comp1"] - 1), 1) == 249.5
    assert round(100 * (p["Comp2"] / p["Proposed"] - 1), 1) == 214.2


def test_script_writes_doc(tmp_path, capsys):
    out = tmp_path / "flops.md"
    assert run_script("bench", "flops", "--n-agents", "2", "--output", str(out)) == 0
    printed = capsys.readouterr().out
    assert "| Comp2 |" in printed and "obs_dim=175" in printed
    text = out.read_text()
    assert "python scripts/bench.py flops --n-agents 2 --output" in text and "FlopCounterMode" in text


def test_broadcast_costs_the_message_on_the_leaders_head_and_the_followers_inputs(report):
    # K message values: the leader's head M*H -> 7 + K (2 M H K more) and each follower's first layer
    # D + K -> H (2 K H more each): 2*4*64*16 + 3*2*16*64 = 14,336 FLOPs beyond Proposed
    M, H, K = report.n_agents, report.num_cells, 16
    assert report.rows["Broadcast"].flops - report.rows["Proposed"].flops == 2 * M * H * K + (M - 1) * 2 * K * H == 14_336
    assert report.rows["Broadcast"].params - report.rows["Proposed"].params == M * H * K + K + (M - 1) * K * H
