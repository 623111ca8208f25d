"""The PettingZoo ParallelEnv over one world: PettingZoo's own API and seed tests, spaces,
agreement with UAVBSEnv step by step, infos, episode end, bad input, rendering and TorchRL's
PettingZooWrapper."""
from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest
import torch
from tensordict import TensorDict

pytest.importorskip("pettingzoo")

from conftest import SPEC  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from uavmarl.envs import UAVBSEnv  # noqa: E402
from uavmarl.envs.pettingzoo import UAVBSParallelEnv  # noqa: E402

FAST = {"overlap_raster_rows": 32}
INFO_KEYS = {"ue_pos", "uav_pos", "energy", "uav_active", "ue_service", "serving_uav", "rate_mbps", "qos",
             "support_rate", "overlap", "step"}


def random_actions(env, rng):
    return {a: int(rng.integers(0, 7)) for a in env.agents}


@pytest.mark.parametrize("cfg", [FAST, {**FAST, "observability": "full"},
                                 {**FAST, "obs_features": "distance", "obs_time": False, "n_agents": 2, "n_ues": 5}])
def test_pettingzoo_api_test(cfg):
    parallel_api_test(UAVBSParallelEnv(cfg, seed=0), num_cycles=100)


def test_pettingzoo_seed_test():
    parallel_seed_test(lambda: UAVBSParallelEnv(FAST), num_cycles=100)


def test_seed_gives_the_same_episode_and_other_seeds_differ():
    env = UAVBSParallelEnv(FAST)
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    c, _ = env.reset(seed=4)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not all(np.array_equal(a[k], c[k]) for k in a)


def test_agents_and_spaces():
    env = UAVBSParallelEnv({**FAST, "n_agents": 3, "n_ues": 10})
    assert env.possible_agents == ["uav_0", "uav_1", "uav_2"]
    assert env.agents == []  # until reset
    D = 3 + 1 + (3 + 3 - 1) * 5 + 10 * 6 + 1
    for a in env.possible_agents:
        box, disc = env.observation_space(a), env.action_space(a)
        assert box.shape == (D,) and box.dtype == np.float32
        assert disc.n == 7
    env.reset(seed=0)
    assert env.agents == env.possible_agents
    assert env.state_space.shape == (3 * D,)


@pytest.mark.parametrize("cfg", [{}, {"obs_features": "distance"}, {"observability": "full", "ue_placement": "uniform"}])
def test_observations_stay_inside_their_box_over_whole_episodes(cfg):
    env = UAVBSParallelEnv({**FAST, **cfg})
    rng = np.random.default_rng(0)
    for seed in range(2):
        obs, _ = env.reset(seed=seed)
        while True:
            for a, o in obs.items():
                assert o.dtype == np.float32
                assert env.observation_space(a).contains(o), (a, cfg)
            assert env.state_space.contains(env.state())
            np.testing.assert_array_equal(env.state(), np.concatenate([obs[a] for a in env.possible_agents]))
            if not env.agents:
                break
            obs, *_ = env.step(random_actions(env, rng))


def test_matches_uavbs_env_step_by_step():
    """Same seed and actions: the PettingZoo env and UAVBSEnv(num_envs=1) give the same
    observations, rewards and world, step by step."""
    pz, ref = UAVBSParallelEnv(FAST), UAVBSEnv(FAST, num_envs=1, seed=0)
    obs, infos = pz.reset(seed=11)
    ref.set_seed(11)
    td = ref.reset()
    rng = np.random.default_rng(1)
    for _ in range(SPEC["T"]):
        for m, a in enumerate(pz.possible_agents):
            np.testing.assert_array_equal(obs[a], td["agents", "observation"][0, m].numpy())
        np.testing.assert_array_equal(infos["uav_0"]["uav_pos"], td["info", "uav_pos"][0].numpy())
        actions = random_actions(pz, rng)
        obs, rew, term, trunc, infos = pz.step(actions)
        act = torch.tensor([[actions[a] for a in pz.possible_agents]])
        td = ref.step(TensorDict({"agents": TensorDict({"action": act}, batch_size=(1, 4))}, batch_size=(1,)))["next"]
        for m, a in enumerate(pz.possible_agents):
            assert rew[a] == pytest.approx(float(td["agents", "reward"][0, m, 0]), rel=0, abs=0)
        assert all(term[a] == bool(td["terminated"][0, 0]) for a in term)


def test_episode_ends_after_episode_steps_and_then_needs_reset():
    env = UAVBSParallelEnv({**FAST, "episode_steps": 7})
    env.reset(seed=0)
    for t in range(1, 8):
        obs, rew, term, trunc, infos = env.step({a: 0 for a in env.agents})
        assert set(obs) == set(rew) == set(term) == set(trunc) == set(infos) == set(env.possible_agents)
        assert all(term.values()) == (t == 7)
        assert not any(trunc.values())
        assert infos["uav_0"]["step"] == t
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    env.reset()
    assert env.agents == env.possible_agents


def test_infos_hold_the_world_the_same_for_every_agent():
    env = UAVBSParallelEnv(FAST)
    _, infos = env.reset(seed=5)
    rng = np.random.default_rng(2)
    for _ in range(5):
        _, rewards, _, _, infos = env.step(random_actions(env, rng))
    i0 = infos["uav_0"]
    assert set(i0) == INFO_KEYS
    for a in env.possible_agents[1:]:
        assert all(np.array_equal(i0[k], infos[a][k]) for k in INFO_KEYS)
        assert infos[a]["ue_pos"] is not i0["ue_pos"]  # each agent its own copy
    assert i0["ue_pos"].shape == (25, 3) and i0["uav_pos"].shape == (7, 3) and i0["energy"].shape == (4,)
    assert i0["uav_active"].dtype == np.bool_ and i0["serving_uav"].dtype == np.int64
    assert isinstance(i0["support_rate"], float) and isinstance(i0["overlap"], float) and i0["step"] == 5
    assert i0["support_rate"] == pytest.approx(float((i0["serving_uav"] >= 0).mean()))
    # an agent's reward is 0 when it serves nobody, positive when it serves someone
    for m, a in enumerate(env.possible_agents):
        serves = bool((i0["serving_uav"] == m).any())
        assert (rewards[a] > 0) == serves


@pytest.mark.parametrize("bad,match", [
    ({"uav_0": 0, "uav_1": 0, "uav_2": 0}, "missing"),
    ({"uav_0": 0, "uav_1": 0, "uav_2": 0, "uav_3": 0, "uav_9": 0}, "unknown"),
    ({"uav_0": 7, "uav_1": 0, "uav_2": 0, "uav_3": 0}, "0..6"),
    ({"uav_0": -1, "uav_1": 0, "uav_2": 0, "uav_3": 0}, "0..6"),
    ({"uav_0": 1.5, "uav_1": 0, "uav_2": 0, "uav_3": 0}, "integer"),
    ({"uav_0": "up", "uav_1": 0, "uav_2": 0, "uav_3": 0}, "integer"),
])
def test_bad_actions_are_refused(bad, match):
    env = UAVBSParallelEnv(FAST)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(bad)
    env.step({a: np.int64(1) for a in env.agents})  # NumPy integers, as Discrete.sample() gives, are fine


def test_render_draws_the_map():
    env = UAVBSParallelEnv(FAST, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (480, 480, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 10  # a drawing, not a blank canvas
    for _ in range(3):
        env.step({a: 1 for a in env.agents})  # every agent moves +x
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(first, later)


def test_render_mode_checks():
    with pytest.raises(ValueError, match="render_mode"):
        UAVBSParallelEnv(FAST, render_mode="human")
    env = UAVBSParallelEnv(FAST)
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("render_mode" in str(w.message) for w in caught)


@pytest.mark.parametrize("group_map", [None, {"agents": ["uav_0", "uav_1", "uav_2", "uav_3"]}])
def test_torchrl_pettingzoo_wrapper(group_map):
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper
    from torchrl.envs.utils import check_env_specs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # TorchRL warns that it is tested with one PettingZoo version
        env = PettingZooWrapper(UAVBSParallelEnv(FAST, seed=0), group_map=group_map, return_state=True)
    group = "uav" if group_map is None else "agents"
    assert env.group_map == {group: ["uav_0", "uav_1", "uav_2", "uav_3"]}
    check_env_specs(env)
    td = env.rollout(SPEC["T"], break_when_any_done=False)
    assert td[group, "observation"].shape == (SPEC["T"], 4, 185)
    assert td["next", group, "reward"].shape == (SPEC["T"], 4, 1)
    assert td["next", "done"][:, 0].tolist() == [False] * (SPEC["T"] - 1) + [True]
    support = td["next", group, "info", "support_rate"][:, 0]
    served = (td["next", group, "info", "serving_uav"][:, 0] >= 0).float().mean(-1)
    torch.testing.assert_close(support, served)


def test_module_does_not_import_the_evaluation_code():
    code = ("import sys, uavmarl.envs.pettingzoo; "
            "bad = [m for m in sys.modules if m.startswith(('uavmarl.evaluation', 'matplotlib'))]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
