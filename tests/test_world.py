"""World dynamics and service: invariants over random rollouts and hand-built states."""
from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from conftest import HOVER_DROP, MOVE_DROP, SPEC, grid_areas, ref_links, shared_scope, spec_noise_dbm, spec_pathloss

from uavmarl.envs import UAVBSEnv

L = SPEC["map_size"]
LEVELS = SPEC["levels"]
STEP_M = SPEC["speed"] * SPEC["dt"]  # 900 m
UE_STEP_MAX = 3.0 / 3.6 * SPEC["dt"]  # 37.5 m
TAN = math.tan(math.radians(SPEC["beamwidth"] / 2))
NONAGENT_XY = [(L / 2 + 3000 * math.cos(math.radians(a)), L / 2 + 3000 * math.sin(math.radians(a))) for a in (90, 210, 330)]
M, K, N = 4, 3, 25


def random_policy(E, M, seed):
    g = torch.Generator().manual_seed(seed)

    def policy(td):
        return td.set(("agents", "action"), torch.randint(0, 7, (E, M), generator=g))

    return policy


def rollout(cfg, E, steps, seed):
    env = UAVBSEnv(cfg, num_envs=E, seed=seed)
    return env, env.rollout(steps, policy=random_policy(E, env.n_agents, seed + 1), break_when_any_done=False)


def expected_agent_pos_batched(pos, action):
    """docs/model.md §2.2 motion written from scratch: +-900 m in x or y clamped to the map, or one
    altitude level up or down clamped to the level range. ``pos [..., 3]``, ``action [...]``."""
    table = torch.tensor([(0, 0, 0), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], dtype=pos.dtype)
    d = table[action]
    levels = torch.tensor(LEVELS, dtype=pos.dtype)
    lvl = (pos[..., 2:3] - levels).abs().argmin(-1)
    assert ((pos[..., 2] - levels[lvl]).abs() < 1e-3).all()  # agents are always on a level
    new_lvl = (lvl + d[..., 2].long()).clamp(0, len(LEVELS) - 1)
    xy = (pos[..., :2] + d[..., :2] * STEP_M).clamp(0.0, L)
    return torch.cat([xy, levels[new_lvl].unsqueeze(-1)], dim=-1)


@pytest.fixture(scope=shared_scope, params=[{}, {"battery_mah": 3000.0}], ids=["default_battery", "small_battery"])
def long_rollout(request):
    """E = 64 worlds, 200 random steps (5 episodes) with the automatic reset."""
    cfg = dict(request.param, overlap_raster_rows=64)
    env, td = rollout(cfg, E=64, steps=200, seed=123)
    return env, td, request.param


# ----------------------------------------------------------------------------- long rollouts
def test_rollout_shapes_and_finite(long_rollout):
    env, td, _ = long_rollout
    assert td.batch_size == (64, 200)
    for key, value in td.items(include_nested=True, leaves_only=True):
        if value.dtype.is_floating_point:
            assert torch.isfinite(value).all(), key


def test_energy_drop_is_hover_or_move_power(long_rollout):
    env, td, param = long_rollout
    battery_j = param.get("battery_mah", 5870.0) * 1e-3 * 3600.0 * 15.2
    hover = HOVER_DROP * SPEC["battery_j"] / battery_j
    move = MOVE_DROP * SPEC["battery_j"] / battery_j
    e0, e1 = td["info", "energy"], td["next", "info", "energy"]
    p0, p1 = td["info", "uav_pos"][..., :M, :], td["next", "info", "uav_pos"][..., :M, :]
    actions = td["agents", "action"]
    assert (e1 <= e0).all()
    assert ((e1 >= 0) & (e1 <= 1)).all()
    moved = (p1 != p0).any(-1)
    want = torch.where(e0 > 0, (e0 - torch.where(moved, move, hover)).clamp_min(0.0), e0)
    torch.testing.assert_close(e1, want, rtol=0, atol=2e-6)
    # positions follow docs/model.md §2.2 exactly, and "moved" is exactly "the clamped target differs"
    target = expected_agent_pos_batched(p0, actions)
    target = torch.where((e0 > 0).unsqueeze(-1), target, p0)
    torch.testing.assert_close(p1, target, rtol=0, atol=1e-3)
    assert (moved == (target != p0).any(-1)).all()
    clamped = (actions != 0) & (e0 > 0) & ~moved
    assert clamped.sum() > 100  # the rollout does exercise clamped moves (charged as hovering above)
    if param:  # the small battery empties within the episode
        assert (e1 == 0).any()


def test_discharged_agents_do_nothing(long_rollout):
    env, td, param = long_rollout
    nxt = td["next"]
    if not param:  # docs/model.md §2.3: 40 steps of moving use about 95 % of the default battery
        assert (nxt["info", "energy"] > 0.04).all()
        return
    dead = td["info", "energy"] == 0  # dead before the step
    assert dead.sum() > 100
    p0, p1 = td["info", "uav_pos"][..., :M, :], nxt["info", "uav_pos"][..., :M, :]
    assert (p0 == p1).all(-1)[dead].all()
    dead_after = nxt["info", "energy"] == 0
    assert (nxt["agents", "reward"].squeeze(-1)[dead_after] == 0).all()
    assert not nxt["info", "uav_active"][..., :M][dead_after].any()
    serving = nxt["info", "serving_uav"]
    by_m = serving.unsqueeze(-1) == torch.arange(M)  # [E, T, N, M]
    assert not (by_m & dead_after.unsqueeze(-2)).any()


def test_ues_walk_slowly_inside_the_map(long_rollout):
    env, td, _ = long_rollout
    u0, u1 = td["info", "ue_pos"], td["next", "info", "ue_pos"]
    step = (u1[..., :2] - u0[..., :2]).norm(dim=-1)
    assert step.max() <= UE_STEP_MAX + 1e-3
    assert step.max() > 0.95 * UE_STEP_MAX
    # speed ~ U[0, 3 km/h]: mean step 18.75 m (reflection at the edge only shortens it a little)
    assert step.mean().item() == pytest.approx(UE_STEP_MAX / 2, abs=0.5)
    # every world draws its own steps: UE n's step lengths in two worlds differ (reflection aside)
    assert ((step[0] - step[1]).abs() > 0.01).float().mean() > 0.9
    assert (u1[..., 2] == u0[..., 2]).all()
    assert ((u1[..., :2] >= 0) & (u1[..., :2] <= L)).all()
    assert (td["info", "ue_service"] == td["next", "info", "ue_service"]).all()


def test_ue_headings_are_uniform(long_rollout):
    """docs/model.md: a UE walks in a direction drawn uniformly on [0, 2 pi): away from the edges (no
    reflection) each quadrant takes a quarter of the steps and the mean step is about 0."""
    env, td, _ = long_rollout
    u0, u1 = td["info", "ue_pos"][..., :2], td["next", "info", "ue_pos"][..., :2]
    inside = ((u0 > UE_STEP_MAX) & (u0 < L - UE_STEP_MAX)).all(-1) & ((u1 - u0).norm(dim=-1) > 0)
    d = (u1 - u0)[inside]  # [S, 2] metres
    n = d.shape[0]
    assert n > 100_000
    quarter = torch.stack([(d[:, 0] > 0) & (d[:, 1] > 0), (d[:, 0] < 0) & (d[:, 1] > 0),
                           (d[:, 0] < 0) & (d[:, 1] < 0), (d[:, 0] > 0) & (d[:, 1] < 0)]).float().mean(1)
    assert (quarter - 0.25).abs().max() <= 4 * math.sqrt(0.25 * 0.75 / n)
    # a uniform heading with speed ~ U[0, v]: each coordinate has mean 0 and sd v dt / sqrt(6)
    assert d.mean(0).abs().max() <= 4 * (UE_STEP_MAX / math.sqrt(6)) / math.sqrt(n)


def test_nonagents_fixed_and_fail_at_three_percent(long_rollout):
    env, td, _ = long_rollout
    want = torch.tensor([[x, y, 2500.0] for x, y in NONAGENT_XY])
    for key in (("info", "uav_pos"), ("next", "info", "uav_pos")):
        torch.testing.assert_close(td[key][..., M:, :], want.expand_as(td[key][..., M:, :]), rtol=0, atol=1e-2)
    ok0, ok1 = td["info", "uav_active"][..., M:], td["next", "info", "uav_active"][..., M:]
    assert not (ok1 & ~ok0).any()  # never recovers within an episode
    trials = ok0.sum().item()
    fails = (ok0 & ~ok1).sum().item()
    p = 0.03
    std = math.sqrt(p * (1 - p) / trials)
    assert abs(fails / trials - p) <= 4 * std
    # each episode starts with every non-agent working
    assert td["info", "uav_active"][..., M:][td["info", "step"].squeeze(-1) == 0].all()


def test_reward_recomputed_from_info(long_rollout):
    env, td, _ = long_rollout
    nxt = td["next"]
    info = nxt["info"]
    serving, rate, q, svc = info["serving_uav"], info["rate_mbps"], info["qos"], info["ue_service"]
    served = serving >= 0
    assert (rate[~served] == 0).all() and (q[~served] == 0).all()
    # QoS from the rate: video sigmoid, log for the others
    q_want = torch.where(svc == 0, 1 / (1 + torch.exp(-0.01 * (rate - 1024.0))), torch.log(rate + 1))
    torch.testing.assert_close(q[served], q_want[served], rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(info["support_rate"].squeeze(-1), served.float().mean(-1), rtol=0, atol=1e-6)
    # the server is always an active UAV
    act = info["uav_active"]
    assert act.gather(-1, serving.clamp_min(0))[served].all()
    r_u = ((serving.unsqueeze(-1) == torch.arange(M)) * q.unsqueeze(-1)).sum(-2)
    want = info["energy"] * r_u * info["support_rate"] / (1 + info["overlap"])
    torch.testing.assert_close(nxt["agents", "reward"].squeeze(-1), want, rtol=1e-5, atol=1e-6)
    assert ((info["overlap"] >= 0) & (info["overlap"] <= 1)).all()
    assert (nxt["agents", "reward"] >= 0).all()


def test_step_counter_and_info_carry_over(long_rollout):
    env, td, _ = long_rollout
    t0, t1 = td["info", "step"], td["next", "info", "step"]
    assert (t1 == t0 + 1).all()
    steps = torch.arange(200)
    assert (t0.squeeze(-1) == steps % 40).all()
    # when not done, the next root state is the previous "next" state
    not_done = ~td["next", "done"][:, :-1].squeeze(-1)
    for key in ("uav_pos", "ue_pos", "energy", "uav_active", "serving_uav"):
        a, b = td["next", "info", key][:, :-1], td["info", key][:, 1:]
        assert (a == b)[not_done].all(), key


def test_links_against_python_reference(long_rollout):
    """The batched association, SINR, rate, QoS and support rate against a loop in math."""
    env, td, _ = long_rollout
    g = torch.Generator().manual_seed(5)
    info = td["next", "info"]
    for _ in range(12):
        e, t = torch.randint(0, 64, (1,), generator=g).item(), torch.randint(0, 200, (1,), generator=g).item()
        s = info[e, t]
        ref = ref_links(s["ue_pos"], s["uav_pos"], s["uav_active"], s["ue_service"], s["energy"])
        assert s["serving_uav"].tolist() == ref["serving"]
        assert s["rate_mbps"].tolist() == pytest.approx(ref["rate"], rel=1e-4, abs=1e-4)
        assert s["qos"].tolist() == pytest.approx(ref["qos"], rel=1e-4, abs=1e-5)
        assert s["support_rate"].item() == pytest.approx(ref["support"], abs=1e-6)
        want_r = [s["energy"][m].item() * ref["r_u"][m] * ref["support"] / (1 + s["overlap"].item()) for m in range(M)]
        assert td["next", "agents", "reward"][e, t].squeeze(-1).tolist() == pytest.approx(want_r, rel=1e-4, abs=1e-6)


def test_world_overlap_against_brute_force():
    env, td = rollout({}, E=4, steps=30, seed=7)  # default raster rows
    info = td["next", "info"]
    for e, t in [(0, 0), (1, 10), (2, 20), (3, 29), (0, 29)]:
        s = info[e, t]
        pos, act = s["uav_pos"], s["uav_active"]
        each, union, _ = grid_areas(pos[:, :2].tolist(), (pos[:, 2] * TAN).tolist(), act.tolist(), L, n=1000)
        w = 0.0 if sum(each) == 0 else 1 - union / sum(each)
        assert abs(s["overlap"].item() - w) <= 0.03


def test_paper_printed_overlap_in_world():
    env = UAVBSEnv({"overlap": "paper_printed"}, num_envs=2, seed=3)
    s = env.reset()["info"][0]
    pos, act = s["uav_pos"], s["uav_active"]
    _, union, inter = grid_areas(pos[:, :2].tolist(), (pos[:, 2] * TAN).tolist(), act.tolist(), L, n=1000)
    # at reset the three non-agents' disks do not all meet: omega = 1 - 0 / union = 1
    assert inter == 0.0
    assert s["overlap"].item() == pytest.approx(1 - inter / union, abs=0.03)


@pytest.mark.parametrize("opts", [{"pattern_log": "ln"}, {"rate_model": "mcs", "tx_power_dbm": 45.0}])
def test_links_options_against_reference(opts):
    env, td = rollout(dict(opts, overlap_raster_rows=32), E=4, steps=12, seed=9)
    info = td["next", "info"]
    log = math.log if opts.get("pattern_log") == "ln" else math.log10
    n_positive = 0
    for e in range(4):
        for t in (0, 5, 11):
            s = info[e, t]
            ref = ref_links(s["ue_pos"], s["uav_pos"], s["uav_active"], s["ue_service"], s["energy"],
                            rate_model=opts.get("rate_model", "shannon"), pattern_log=log, p_tx=opts.get("tx_power_dbm", 24.0))
            assert s["serving_uav"].tolist() == ref["serving"]
            assert s["rate_mbps"].tolist() == pytest.approx(ref["rate"], rel=1e-4, abs=1e-4)
            n_positive += sum(r > 0 for r in ref["rate"])
    assert n_positive > 0


def test_mcs_default_link_budget_gives_rate_zero():
    """docs/model.md [D-8]: with the paper's link budget, MCS0 does not close at 1500-2500 m."""
    env = UAVBSEnv({"rate_model": "mcs"}, num_envs=8, seed=0)
    info = env.reset()["info"]
    served = info["serving_uav"] >= 0
    assert served.any()
    assert (info["rate_mbps"] == 0).all()
    assert (info["qos"][served & (info["ue_service"] != 0)] == 0).all()


# ----------------------------------------------------------------------------- hand-built states
def _one_link_env(**extra):
    cfg = dict(n_agents=1, n_nonagents=0, n_ues=1, **extra)
    return UAVBSEnv(cfg, num_envs=1, seed=0)


@pytest.mark.parametrize("alt,rate", [(1500.0, 31.5), (2000.0, None), (2500.0, 11.4)])
def test_rate_straight_below_uav_in_world(alt, rate):
    env = _one_link_env()
    w = env.world
    w.ue_pos = torch.tensor([[[1234.0, 4321.0, 0.0]]])
    w.uav_pos = torch.tensor([[[1234.0, 4321.0, alt]]])
    out = w.links()
    assert out["serving"].tolist() == [[0]]
    p_rx = 19 + 24 + 3 - spec_pathloss(alt)
    exact = 2160 * math.log2(1 + 10 ** ((p_rx - spec_noise_dbm()) / 10))
    assert out["rate"].item() == pytest.approx(exact, rel=1e-4)
    if rate is not None:
        assert out["rate"].item() == pytest.approx(rate, abs=0.1)


def test_coverage_edge_and_ue_altitude_in_world():
    env = UAVBSEnv(dict(n_agents=1, n_nonagents=0, n_ues=4), num_envs=1, seed=0)
    w = env.world
    r0 = 1500 * TAN
    w.uav_pos = torch.tensor([[[3000.0, 3000.0, 1500.0]]])
    w.ue_pos = torch.tensor([[[3000.0 + r0 - 1.0, 3000.0, 0.0],   # just inside
                              [3000.0 + r0 + 1.0, 3000.0, 0.0],   # just outside
                              [3000.0, 3000.0 + 1100.0, 0.0],     # inside at altitude 0 ...
                              [3000.0, 3000.0 + 1100.0, 300.0]]])  # ... outside at 300 m (radius 1007 m)
    assert w.links()["serving"].tolist() == [[0, -1, 0, -1]]


def test_interference_from_a_colocated_agent():
    env = UAVBSEnv(dict(n_agents=2, n_nonagents=0, n_ues=1), num_envs=1, seed=0)
    w = env.world
    w.ue_pos = torch.tensor([[[3000.0, 3000.0, 0.0]]])
    w.uav_pos = torch.tensor([[[3000.0, 3000.0, 1500.0], [3000.0, 3000.0, 1500.0]]])
    out = w.links()
    assert out["serving"].tolist() == [[0]]  # tie goes to the lowest index
    pl = spec_pathloss(1500.0)
    sig, interf = 10 ** ((19 + 24 + 3 - pl) / 10), 10 ** ((19 + 24 - pl) / 10)  # main lobe, no G_rx
    want = 2160 * math.log2(1 + sig / (10 ** (spec_noise_dbm() / 10) + interf))
    assert out["rate"].item() == pytest.approx(want, rel=1e-4)
    w.energy = torch.tensor([[1.0, 0.0]])  # a discharged agent neither serves nor interferes
    alone = w.links()["rate"].item()
    assert alone == pytest.approx(2160 * math.log2(1 + sig / 10 ** (spec_noise_dbm() / 10)), rel=1e-4)
    assert alone > out["rate"].item()
    w.energy = torch.tensor([[0.0, 1.0]])
    assert w.links()["serving"].tolist() == [[1]]


def test_reset_state_matches_spec():
    env = UAVBSEnv(num_envs=16, seed=1)
    info = env.reset()["info"]
    want_agents = torch.tensor([3000.0, 3000.0, 1500.0]).expand(16, M, 3)
    torch.testing.assert_close(info["uav_pos"][:, :M], want_agents)
    want_na = torch.tensor([[x, y, 2500.0] for x, y in NONAGENT_XY]).expand(16, K, 3)
    torch.testing.assert_close(info["uav_pos"][:, M:], want_na, rtol=0, atol=1e-2)
    assert (info["energy"] == 1).all() and info["uav_active"].all() and (info["step"] == 0).all()
    ue = info["ue_pos"]
    assert ((ue[..., :2] >= 0) & (ue[..., :2] <= L)).all()
    assert ((ue[..., 2] >= 0) & (ue[..., 2] <= 2500)).all()
    assert ((info["ue_service"] >= 0) & (info["ue_service"] <= 3)).all()


def test_ue_placement_statistics():
    env = UAVBSEnv(dict(n_ues=50, overlap_raster_rows=16), num_envs=1024, seed=2)
    ue = env.reset()["info", "ue_pos"].reshape(-1, 3)
    d = (ue[:, :2] - L / 2).norm(dim=-1)
    # distance ~ Exp(3000) redrawn off-map: below 3000 m the redraw does not matter, so
    # P(d <= 1000) / P(d <= 2000) = (1 - e^{-1/3}) / (1 - e^{-2/3})
    c1, c2 = (d <= 1000).sum().item(), (d <= 2000).sum().item()
    ratio = (1 - math.exp(-1 / 3)) / (1 - math.exp(-2 / 3))
    assert c1 / c2 == pytest.approx(ratio, abs=5 * math.sqrt(ratio * (1 - ratio) / c2))
    # uniform heading
    assert (ue[:, 0] > L / 2).float().mean().item() == pytest.approx(0.5, abs=0.012)
    assert (ue[:, 1] > L / 2).float().mean().item() == pytest.approx(0.5, abs=0.012)
    # altitude ~ Exp(20 m)
    n = ue.shape[0]
    assert ue[:, 2].mean().item() == pytest.approx(20.0, abs=5 * 20 / math.sqrt(n))
    assert (ue[:, 2] <= 20.0).float().mean().item() == pytest.approx(1 - math.exp(-1), abs=0.012)
    svc = env.world.ue_service.reshape(-1)
    for s in range(4):
        assert (svc == s).float().mean().item() == pytest.approx(0.25, abs=0.012)


def test_uniform_ue_placement():
    env = UAVBSEnv(dict(n_ues=50, ue_placement="uniform", overlap_raster_rows=16), num_envs=1024, seed=2)
    ue = env.reset()["info", "ue_pos"].reshape(-1, 3)
    assert ((ue[:, :2] >= 0) & (ue[:, :2] <= L)).all()
    for axis in (0, 1):
        assert (ue[:, axis] < 1500).float().mean().item() == pytest.approx(0.25, abs=0.012)
        assert (ue[:, axis] < 4500).float().mean().item() == pytest.approx(0.75, abs=0.012)


def test_served_counts_at_t0():
    """docs/model.md §2.1: about 12-13 UEs served by agents and 8-9 by non-agents at t = 0."""
    env = UAVBSEnv(dict(overlap_raster_rows=16), num_envs=2048, seed=4)
    s = env.reset()["info", "serving_uav"]
    by_agents = ((s >= 0) & (s < M)).sum(-1).float().mean().item()
    by_nonagents = (s >= M).sum(-1).float().mean().item()
    assert 12.0 <= by_agents <= 13.0
    assert 8.0 <= by_nonagents <= 9.0
    # the agents' count in closed form: a UE within (1500 - h) tan 40 of the centre is served
    # by agent 0 (always stronger than a non-agent there); P(in map) over a uniform heading
    th = np.linspace(0, 2 * np.pi, 200001)[:-1]
    p_in = np.mean(1 - np.exp(-3000 / np.maximum(np.abs(np.cos(th)), np.abs(np.sin(th))) / 3000))
    h = np.linspace(0, 1500, 150001)
    p_cov = np.trapezoid((1 - np.exp(-(1500 - h) * TAN / 3000)) * np.exp(-h / 20) / 20, h)
    assert by_agents == pytest.approx(25 * p_cov / p_in, abs=0.25)
    # all agents start together: ties go to agent 0
    assert not ((s >= 1) & (s < M)).any()


def test_clamped_moves_are_hovering():
    env = UAVBSEnv(dict(overlap_raster_rows=16), num_envs=2, seed=0)
    td = env.reset()
    # agent 0: -z at the lowest level; 1: +x to the edge; 2: +z to the top; 3: -y to the edge
    act = torch.tensor([6, 1, 5, 4]).expand(2, 4)
    x1 = [3000.0, 3900.0, 4800.0, 5700.0, 6000.0, 6000.0]
    z2 = [1500.0, 2000.0, 2500.0, 2500.0, 2500.0, 2500.0]
    y3 = [3000.0, 2100.0, 1200.0, 300.0, 0.0, 0.0]
    energy = torch.ones(4, dtype=torch.float64)
    for k in range(1, 6):
        td = env.step(td.set(("agents", "action"), act.clone()))
        nxt = td["next"]
        pos = nxt["info", "uav_pos"][0, :M]
        assert pos[0].tolist() == pytest.approx([3000.0, 3000.0, 1500.0])
        assert pos[1].tolist() == pytest.approx([x1[k], 3000.0, 1500.0])
        assert pos[2].tolist() == pytest.approx([3000.0, 3000.0, z2[k]])
        assert pos[3].tolist() == pytest.approx([3000.0, y3[k], 1500.0])
        moved = [False, x1[k] != x1[k - 1], z2[k] != z2[k - 1], y3[k] != y3[k - 1]]
        energy -= torch.tensor([MOVE_DROP if m else HOVER_DROP for m in moved], dtype=torch.float64)
        torch.testing.assert_close(nxt["info", "energy"][0].double(), energy, rtol=0, atol=1e-5)
        torch.testing.assert_close(nxt["info", "energy"][1], nxt["info", "energy"][0])
        td = env.step_mdp(td)


def test_zero_energy_agent_is_inert():
    env = UAVBSEnv(dict(overlap_raster_rows=16), num_envs=8, seed=5)
    td = env.reset()
    env.world.energy[:, 0] = 0.0
    for _ in range(5):
        td = env.step(td.set(("agents", "action"), torch.full((8, 4), 3)))
        nxt = td["next"]
        assert (nxt["info", "uav_pos"][:, 0] == torch.tensor([3000.0, 3000.0, 1500.0])).all()
        assert (nxt["info", "energy"][:, 0] == 0).all()
        assert (nxt["agents", "reward"][:, 0] == 0).all()
        assert not nxt["info", "uav_active"][:, 0].any()
        assert not (nxt["info", "serving_uav"] == 0).any()
        assert (nxt["agents", "observation"][:, 0, 3] == 0).all()  # own energy feature
        td = env.step_mdp(td)
    assert (td["info", "uav_pos"][:, 1, 1] == 6000.0).all()  # a charged agent did move (+y, to the edge)


def test_tiny_battery_empties_in_one_step():
    env = UAVBSEnv(dict(battery_mah=1.0, overlap_raster_rows=16), num_envs=8, seed=6)
    td = env.reset()
    td = env.step(td.set(("agents", "action"), torch.full((8, 4), 1)))
    nxt = td["next"]
    assert (nxt["info", "energy"] == 0).all()
    assert (nxt["agents", "reward"] == 0).all()
    assert not ((nxt["info", "serving_uav"] >= 0) & (nxt["info", "serving_uav"] < M)).any()
    pos1 = nxt["info", "uav_pos"][:, :M].clone()
    assert (pos1[..., 0] == 3900.0).all()  # the first step was taken with charge left
    td = env.step(env.step_mdp(td).set(("agents", "action"), torch.full((8, 4), 1)))
    assert (td["next", "info", "uav_pos"][:, :M] == pos1).all()
    assert (td["next", "agents", "reward"] == 0).all()


def test_nonagent_failure_prob_extremes():
    for p, alive in ((0.0, True), (1.0, False)):
        env = UAVBSEnv(dict(nonagent_failure_prob=p, overlap_raster_rows=16), num_envs=16, seed=7)
        td = env.rollout(3, policy=random_policy(16, 4, 0))
        assert (td["next", "info", "uav_active"][..., M:] == alive).all()
        if not alive:  # failed non-agents serve nobody
            assert not (td["next", "info", "serving_uav"] >= M).any()


def test_nonagent_radius_off_map_is_rejected():
    with pytest.raises(ValueError, match="nonagent_radius_m"):
        UAVBSEnv(dict(nonagent_radius_m=4000.0), num_envs=1)


def test_nonagent_posts_within_the_tolerance_are_snapped_onto_the_map():
    # posts at 0 and 180 degrees on a circle 0.9 mm wider than the map: inside the schema's 1 mm
    # rounding tolerance, they sit on the map's edges x = L and x = 0
    env = UAVBSEnv(dict(n_nonagents=2, nonagent_radius_m=L / 2 + 9e-4, nonagent_first_angle_deg=0.0), num_envs=1)
    x = env.reset()["info", "uav_pos"][0, M:, 0]
    assert x.tolist() == [L, 0.0]
