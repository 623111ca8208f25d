"""The TorchRL env: specs, observations, resets, termination, seeding and input errors."""
from __future__ import annotations

import pytest
import torch
from conftest import SPEC, ObsLayout
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from uavmarl.envs import UAVBSEnv
from uavmarl.schema import CONFIG_DIR

L, H = SPEC["map_size"], SPEC["max_alt"]
SCALE = torch.tensor([L, L, H])
FAST = {"overlap_raster_rows": 32}


def policy(E, M, seed):
    g = torch.Generator().manual_seed(seed)
    return lambda td: td.set(("agents", "action"), torch.randint(0, 7, (E, M), generator=g))


def run(env, steps, seed=0):
    return env.rollout(steps, policy=policy(env.batch_size[0], env.n_agents, seed), break_when_any_done=False)


# ----------------------------------------------------------------------------- specs
@pytest.mark.parametrize("cfg,E", [
    ({}, 4),
    ({"observability": "full"}, 4),
    ({"n_ues": 1}, 3),
    ({"n_agents": 1}, 3),
    ({"n_nonagents": 0}, 3),
    ({"n_agents": 1, "n_nonagents": 0, "n_ues": 1}, 2),
    ({"n_ues": 200}, 2),
    ({}, 1),
    ({}, 512),
    ({"obs_features": "distance", "obs_time": False, "rate_model": "mcs", "overlap": "paper_printed"}, 3),
])
def test_check_env_specs(cfg, E):
    env = UAVBSEnv(cfg, num_envs=E, seed=0)
    check_env_specs(env)
    td = env.reset()
    M = cfg.get("n_agents", 4)
    assert td["agents", "observation"].shape[:2] == (E, M)
    assert env.action_spec["agents", "action"].shape == (E, M)
    # the MARL layout: one "agents" group of batch [E, M] in every spec, the info of batch [E]
    for spec in (env.full_observation_spec, env.full_action_spec, env.full_reward_spec):
        assert spec["agents"].shape == (E, M)
    assert env.full_observation_spec["info"].shape == (E,)
    assert set(env.done_keys) == {"done", "terminated", "truncated"}
    assert env.full_observation_spec["info", "ue_service"].space.n == 4  # docs/model.md: video, gaming, web, voip


@pytest.mark.parametrize("cfg,D", [
    ({}, 185),
    ({"obs_features": "distance"}, 3 + 1 + 6 * 3 + 25 * 4 + 1),
    ({"obs_time": False}, 184),
    ({"obs_features": "distance", "obs_time": False}, 3 + 1 + 6 * 3 + 25 * 4),
    ({"n_ues": 10, "n_agents": 2, "n_nonagents": 1}, 3 + 1 + 2 * 5 + 10 * 6 + 1),
    ({"n_agents": 1, "n_nonagents": 0, "n_ues": 1}, 3 + 1 + 0 + 6 + 1),
])
def test_observation_size(cfg, D):
    env = UAVBSEnv(dict(cfg, **FAST), num_envs=2, seed=0)
    M = cfg.get("n_agents", 4)
    assert env.observation_spec["agents", "observation"].shape == (2, M, D)
    obs = env.reset()["agents", "observation"]
    assert obs.shape == (2, M, D) and obs.dtype == torch.float32


# ----------------------------------------------------------------------------- observation content
def _nearest_first(vis, rel):
    """``[E, N]`` UE order per env, by hand: visible before unseen, then horizontal distance, then index."""
    d2 = rel[..., 0] ** 2 + rel[..., 1] ** 2
    return torch.tensor([sorted(range(vis.shape[1]), key=lambda n: (not bool(vis[e, n]), float(d2[e, n]), n))
                         for e in range(vis.shape[0])])


def _check_observation(obs, info, full, offset=True, time=True, nearest=True):
    E, M, _ = obs.shape
    J = info["uav_pos"].shape[1]
    K, N = J - M, info["ue_pos"].shape[1]
    lay = ObsLayout(M, K, N, offset=offset, time=time)
    assert obs.shape[-1] == lay.D
    uav, ue, act, serving = info["uav_pos"], info["ue_pos"], info["uav_active"], info["serving_uav"]
    torch.testing.assert_close(lay.own_pos(obs), uav[:, :M] / SCALE)
    torch.testing.assert_close(lay.own_energy(obs), info["energy"])
    if time:
        torch.testing.assert_close(lay.t(obs), (info["step"].float() / SPEC["T"]).expand(E, M))
    ub, eb = lay.uav_block(obs), lay.ue_block(obs)
    n_hidden = n_seen = 0
    for m in range(M):
        others = [j for j in range(J) if j != m]
        rel = uav[:, others] - uav[:, m:m + 1]
        vis = torch.ones(E, J - 1, dtype=torch.bool) if full else rel[..., :2].norm(dim=-1) <= SPEC["obs_radius"]
        pos = rel / SCALE if offset else rel.norm(dim=-1, keepdim=True) / L
        want = torch.cat([pos, vis.unsqueeze(-1).float(), act[:, others].unsqueeze(-1).float()], -1) * vis.unsqueeze(-1)
        torch.testing.assert_close(ub[:, m], want, atol=1e-6, rtol=1e-5)
        rel = ue - uav[:, m:m + 1]
        vis = torch.ones(E, N, dtype=torch.bool) if full else rel[..., :2].norm(dim=-1) <= SPEC["obs_radius"]
        pos = rel / SCALE if offset else rel.norm(dim=-1, keepdim=True) / L
        flags = torch.stack([vis, serving >= 0, serving == m], -1).float()
        want = torch.cat([pos, flags], -1) * vis.unsqueeze(-1)
        order = _nearest_first(vis, rel) if nearest else torch.arange(N).expand(E, N)
        want = want.gather(1, order.unsqueeze(-1).expand_as(want))
        torch.testing.assert_close(eb[:, m], want, atol=1e-6, rtol=1e-5)
        # served-by-me flag, read straight from the observation, matches info (for visible UEs)
        me_flag = eb[:, m, :, -1] == 1
        assert (me_flag == ((serving == m) & vis).gather(1, order)).all()
        n_hidden += (~vis).sum().item()
        n_seen += vis.sum().item()
    return n_hidden, n_seen


@pytest.mark.parametrize("observability", ["partial", "full"])
def test_observation_content_over_a_rollout(observability):
    env = UAVBSEnv(dict(observability=observability, **FAST), num_envs=16, seed=1)
    td = run(env, 45, seed=2)
    hidden = seen = 0
    for t in (0, 7, 20, 39, 40, 44):
        for src in (td[:, t], td[:, t]["next"]):
            h, s = _check_observation(src["agents", "observation"], src["info"], full=observability == "full")
            hidden, seen = hidden + h, seen + s
    assert seen > 0
    if observability == "full":
        assert hidden == 0
    else:
        assert hidden > 0  # POMDP does hide far UEs and UAVs


def test_pomdp_hidden_entities_are_all_zero():
    env = UAVBSEnv(dict(FAST, obs_ue_order="index"), num_envs=8, seed=3)
    td = env.reset()
    lay = ObsLayout(4, 3, 25)
    obs, info = td["agents", "observation"], td["info"]
    ue_block = lay.ue_block(obs)  # [E, M, N, 6]
    d = (info["ue_pos"].unsqueeze(1)[..., :2] - info["uav_pos"][:, :4].unsqueeze(2)[..., :2]).norm(dim=-1)
    far = d > SPEC["obs_radius"]
    assert far.any() and (~far).any()
    assert (ue_block[far] == 0).all()
    assert (ue_block[~far][:, 3] == 1).all()  # visible flag
    # non-agents are 3000 m from the agents at the centre: hidden at reset
    na = lay.uav_block(obs)[:, :, 3:]  # others of each agent: 3 agents, then 3 non-agents
    assert (na == 0).all()
    # nearest-first order: the same entries, the visible ones first
    nearest = ObsLayout(4, 3, 25).ue_block(UAVBSEnv(FAST, num_envs=8, seed=3).reset()["agents", "observation"])
    n_seen = (~far).sum(-1, keepdim=True)  # [E, M, 1]
    assert torch.equal(nearest[..., 3] == 1, torch.arange(25) < n_seen)
    assert (nearest[torch.arange(25).expand_as(far) >= n_seen] == 0).all()
    fomdp = UAVBSEnv(dict(FAST, observability="full"), num_envs=8, seed=3).reset()["agents", "observation"]
    na_full = lay.uav_block(fomdp)[:, :, 3:]
    assert (na_full[..., 3] == 1).all() and (na_full[..., 4] == 1).all()


@pytest.mark.parametrize("observability", ["partial", "full"])
def test_observation_distance_features_no_time(observability):
    env = UAVBSEnv(dict(FAST, observability=observability, obs_features="distance", obs_time=False, obs_ue_order="index"),
                   num_envs=8, seed=4)
    td = run(env, 10, seed=5)
    for t in (0, 9):
        src = td[:, t]["next"]
        _check_observation(src["agents", "observation"], src["info"], full=observability == "full", offset=False, time=False,
                           nearest=False)


def test_time_feature_is_t_over_T():
    env = UAVBSEnv(dict(FAST, episode_steps=5), num_envs=2, seed=0)
    td = run(env, 7)
    assert td["agents", "observation"][..., -1][0, :, 0].tolist() == pytest.approx([0, 0.2, 0.4, 0.6, 0.8, 0, 0.2])
    assert td["next", "agents", "observation"][..., -1][0, :, 0].tolist() == pytest.approx([0.2, 0.4, 0.6, 0.8, 1.0, 0.2, 0.4])


# ----------------------------------------------------------------------------- episodes
def test_done_exactly_at_episode_steps():
    env = UAVBSEnv(FAST, num_envs=3, seed=0)
    td = env.reset()
    assert not td["done"].any() and not td["terminated"].any() and not td["truncated"].any()
    for t in range(1, 41):
        td = env.step(td.set(("agents", "action"), torch.zeros(3, 4, dtype=torch.int64)))
        nxt = td["next"]
        assert (nxt["done"] == (t == 40)).all(), t
        assert (nxt["terminated"] == (t == 40)).all(), t
        assert not nxt["truncated"].any()
        assert nxt["done"].shape == (3, 1) and nxt["done"].dtype == torch.bool
        td = env.step_mdp(td)


def test_rollout_two_episodes_with_auto_reset():
    env = UAVBSEnv(FAST, num_envs=4, seed=0)
    td = run(env, 85)
    assert td.batch_size == (4, 85)
    done = td["next", "done"].squeeze(-1)
    assert done[:, [39, 79]].all() and done.sum().item() == 4 * 2
    steps = td["info", "step"].squeeze(-1)
    assert (steps[:, 40] == 0).all() and (steps[:, 80] == 0).all()
    assert (td["next", "info", "step"].squeeze(-1) == torch.arange(85) % 40 + 1).all()
    # after the auto-reset: full batteries, agents back at the start, all non-agents working
    for t in (40, 80):
        s = td[:, t]["info"]
        assert (s["energy"] == 1).all() and s["uav_active"].all()
        assert (s["uav_pos"][:, :4] == torch.tensor([3000.0, 3000.0, 1500.0])).all()
    # the episode before ran down the batteries
    assert (td[:, 39]["next", "info", "energy"] < 0.8).all()


def test_partial_reset():
    env = UAVBSEnv(dict(FAST, nonagent_failure_prob=0.3), num_envs=4, seed=0)
    td = env.reset()
    for _ in range(6):
        td = env.step_mdp(env.step(td.set(("agents", "action"), torch.randint(1, 7, (4, 4)))))
    before = td.clone()
    assert not before["info", "uav_active"][[1, 3], 4:].all()  # the kept envs have failed non-agents
    mask = torch.tensor([[True], [False], [True], [False]])
    out = env.reset(td.set("_reset", mask))
    keep = [1, 3]
    for key in (("info", "uav_pos"), ("info", "ue_pos"), ("info", "energy"), ("info", "step"), ("info", "uav_active"),
                ("info", "serving_uav"), ("info", "ue_service"), ("agents", "observation")):
        assert torch.equal(out[key][keep], before[key][keep]), key
    assert (out["info", "step"][keep] == 6).all()
    # TorchRL merges the returned td with the old one for unreset envs, so also check the world itself
    w = env.world
    for name, key in (("uav_pos", "uav_pos"), ("ue_pos", "ue_pos"), ("energy", "energy"), ("ue_service", "ue_service")):
        assert torch.equal(getattr(w, name)[keep], before["info", key][keep]), name
    assert torch.equal(w.nonagent_ok[keep], before["info", "uav_active"][keep, 4:])
    assert (w.step[keep] == 6).all()
    assert (out["info", "step"][[0, 2]] == 0).all() and (env.world.step[[0, 2]] == 0).all()
    assert (out["info", "energy"][[0, 2]] == 1).all()
    assert (out["info", "uav_pos"][[0, 2], :4] == torch.tensor([3000.0, 3000.0, 1500.0])).all()
    assert not torch.equal(out["info", "ue_pos"][[0, 2]], before["info", "ue_pos"][[0, 2]])
    # stepping on continues the kept envs' episodes: they end 34 steps later, the reset ones 40
    td = out
    for t in range(1, 41):
        td = env.step(td.set(("agents", "action"), torch.zeros(4, 4, dtype=torch.int64)))
        if t == 1:  # failed non-agents of the kept envs stay failed
            assert not (td["next", "info", "uav_active"][keep, 4:] & ~before["info", "uav_active"][keep, 4:]).any()
        d = td["next", "done"].squeeze(-1)
        if t == 34:
            assert d.tolist() == [False, True, False, True]
        elif t == 40:
            assert d.tolist() == [True, False, True, False]
        else:
            assert not d[[0, 2]].any() and (t > 34 or not d.any())
        td = env.step_mdp(td)
        if t == 34:
            td = env.reset(td.set("_reset", torch.tensor([[False], [True], [False], [True]])))


def test_partial_reset_with_no_envs_selected_changes_nothing():
    env = UAVBSEnv(FAST, num_envs=3, seed=0)
    td = env.reset()
    td = env.step_mdp(env.step(td.set(("agents", "action"), torch.full((3, 4), 1))))
    before = td.clone()
    out = env.reset(td.set("_reset", torch.zeros(3, 1, dtype=torch.bool)))
    assert torch.equal(out["info", "uav_pos"], before["info", "uav_pos"])
    assert (env.world.step == 1).all()


def test_same_seed_same_outputs_different_seed_differs():
    def go(seed):
        env = UAVBSEnv(FAST, num_envs=8, seed=seed)
        return run(env, 50, seed=99)  # same action stream

    a, b, c = go(17), go(17), go(18)
    for key, value in a.items(include_nested=True, leaves_only=True):
        assert torch.equal(value, b[key]), key
    assert not torch.equal(a["info", "ue_pos"], c["info", "ue_pos"])
    assert not torch.equal(a["next", "agents", "reward"], c["next", "agents", "reward"])


def test_set_seed_reseeds_the_world():
    env = UAVBSEnv(FAST, num_envs=4, seed=0)
    env.set_seed(3)
    a = env.reset()["info", "ue_pos"]
    env.step(env.reset().set(("agents", "action"), torch.zeros(4, 4, dtype=torch.int64)))
    env.set_seed(3)
    b = env.reset()["info", "ue_pos"]
    other = UAVBSEnv(FAST, num_envs=4, seed=1)
    other.set_seed(3)
    assert torch.equal(a, b) and torch.equal(a, other.reset()["info", "ue_pos"])
    env.set_seed(4)
    assert not torch.equal(a, env.reset()["info", "ue_pos"])


def test_env_seed_is_independent_of_global_rng():
    torch.manual_seed(0)
    a = UAVBSEnv(FAST, num_envs=4, seed=5).reset()["info", "ue_pos"]
    torch.manual_seed(1)
    torch.rand(10)
    b = UAVBSEnv(FAST, num_envs=4, seed=5).reset()["info", "ue_pos"]
    assert torch.equal(a, b)
    c = UAVBSEnv(FAST, num_envs=4).reset()["info", "ue_pos"]  # seed=None draws a fresh one
    assert not torch.equal(a, c)


# ----------------------------------------------------------------------------- bad inputs
@pytest.fixture
def env4():
    env = UAVBSEnv(FAST, num_envs=4, seed=0)
    return env, env.reset()


@pytest.mark.parametrize("value", [7, -1, 100])
def test_action_out_of_range(env4, value):
    env, td = env4
    a = torch.zeros(4, 4, dtype=torch.int64)
    a[2, 1] = value
    with pytest.raises(ValueError, match=r"action'\) must lie in 0\.\.6 \(0 hover"):
        env.step(td.set(("agents", "action"), a))


def test_action_float_dtype(env4):
    env, td = env4
    with pytest.raises(ValueError, match="action"):
        env.step(td.set(("agents", "action"), torch.zeros(4, 4)))


def test_action_bool_dtype(env4):
    env, td = env4
    with pytest.raises(ValueError, match="action"):
        env.step(td.set(("agents", "action"), torch.zeros(4, 4, dtype=torch.bool)))


def test_action_wrong_shape(env4):
    env, td = env4
    with pytest.raises(ValueError, match="action"):
        env.step(td.set(("agents", "action"), torch.zeros(4, 4, 1, dtype=torch.int64)))
    bad = TensorDict({"agents": TensorDict({"action": torch.zeros(4, 3, dtype=torch.int64)}, batch_size=[4])}, batch_size=[4])
    with pytest.raises(ValueError, match="action"):
        env.step(bad)


def test_action_that_is_not_a_tensor(env4):
    env, td = env4
    with pytest.raises(ValueError, match=r"must be an integer tensor of shape \[4, 4\], got NonTensorData$"):
        env.step(td.set(("agents", "action"), "hover"))


def test_action_int32_is_accepted(env4):
    env, td = env4
    out = env.step(td.set(("agents", "action"), torch.full((4, 4), 1, dtype=torch.int32)))
    assert (out["next", "info", "uav_pos"][:, :4, 0] == 3900.0).all()


def test_missing_action(env4):
    env, td = env4
    with pytest.raises((KeyError, ValueError), match="action"):
        env.step(td.exclude(("agents", "action")))


def test_the_default_is_one_world_and_a_seedless_reseed_draws_new_worlds():
    assert UAVBSEnv().batch_size == (1,)
    env = UAVBSEnv(FAST, num_envs=2, seed=0)
    worlds = []
    for _ in range(2):
        env.set_seed(None)
        worlds.append(env.reset()["info", "ue_pos"])
    assert not torch.equal(*worlds)


def test_an_env_yaml_as_loaded_and_interpolations_are_taken():
    # a file of configs/env/ read without Hydra still holds its defaults list
    raw = OmegaConf.load(CONFIG_DIR / "env" / "fomdp.yaml")
    assert "defaults" in raw and UAVBSEnv(raw).cfg.observability == "full"
    assert UAVBSEnv(OmegaConf.create({"n_agents": 3, "n_nonagents": "${n_agents}"})).cfg.n_nonagents == 3


@pytest.mark.parametrize("num_envs", [0, -3, 2.0, True])
def test_bad_num_envs(num_envs):
    with pytest.raises(ValueError, match="num_envs"):
        UAVBSEnv(num_envs=num_envs)


@pytest.mark.parametrize("cfg,field", [
    ({"rate_model": "ber"}, "rate_model"),
    ({"n_ues": 0}, "n_ues"),
    ({"altitude_levels_m": [1500.0, 3000.0]}, "altitude_levels_m"),
    ({"no_such_key": 1}, "no_such_key"),
])
def test_env_rejects_bad_config(cfg, field):
    with pytest.raises(ValueError, match=field):
        UAVBSEnv(cfg, num_envs=2)
