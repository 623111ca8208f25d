"""Named scenarios (configs/env/*.yaml): each is reported under its own name, an overridden world
under a name of its own, and ``obs_radius_m`` is checked against the map and the coverage."""
from __future__ import annotations

import math
import warnings

import pytest
from hydra import compose, initialize_config_dir

from uavmarl.envs.config import load_env_config, scenario_name, scenario_values
from uavmarl.schema import CONFIG_DIR
from uavmarl.schema.env import _notice_once

RADII = sorted(p.stem for p in (CONFIG_DIR / "env").glob("pomdp_r*.yaml"))


def compose_env(*overrides: str):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        return compose("config", overrides=list(overrides)).env


@pytest.mark.parametrize("scenario", RADII)
def test_a_radius_scenario_is_the_pomdp_world_with_its_radius_and_its_own_name(scenario):
    env = compose_env(f"env={scenario}")
    assert env.name == scenario and scenario_name(env) == scenario
    assert env.obs_radius_m == float(scenario.removeprefix("pomdp_r"))
    default = scenario_values("pomdp")
    changed = {k for k, v in scenario_values(scenario).items() if default.get(k) != v}
    assert changed == {"name", "obs_radius_m"}


def test_an_overridden_world_is_named_apart_from_the_named_one():
    assert scenario_name(compose_env()) == "pomdp"
    assert scenario_name(compose_env("env.obs_radius_m=700")) == "pomdp+obs_radius_m=700.0"
    assert scenario_name(compose_env("env=fomdp", "env.n_ues=50", "env.dt_s=30")) == "fomdp+dt_s=30.0+n_ues=50"
    # a derived name names the same world again (a resumed run's saved config)
    env = compose_env("env.obs_radius_m=700")
    env.name = scenario_name(env)
    assert scenario_name(env) == "pomdp+obs_radius_m=700.0"


def test_a_name_without_a_file_is_kept():
    values = {**scenario_values("pomdp"), "name": "pomdp_m8_n50", "n_agents": 8}
    assert scenario_name(values) == "pomdp_m8_n50"


@pytest.mark.parametrize("radius", [8485.29, 1e6])
def test_a_radius_that_sees_the_whole_map_is_refused_naming_the_field(radius):
    # the 6 km map's diagonal is 6000 sqrt(2) = 8485.28 m
    with pytest.raises(ValueError, match=r"^env\.obs_radius_m: .*sees the whole map \(its diagonal is 8485 m\).*env=fomdp"):
        load_env_config({"obs_radius_m": radius})
    assert load_env_config({"obs_radius_m": radius, "observability": "full"}).obs_radius_m == radius
    assert load_env_config({"obs_radius_m": 8485.0}).obs_radius_m == 8485.0


def _notices(radius: float, **more) -> list[str]:
    _notice_once.cache_clear()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_env_config({"obs_radius_m": radius, **more})
        load_env_config({"obs_radius_m": radius, **more})  # checked twice, told once
    return [str(w.message) for w in caught]


def test_a_radius_below_every_coverage_radius_gets_one_notice_naming_the_field():
    # coverage radius over a UE on the ground: 1500 tan 40 deg = 1258.6 m at the lowest level, 2097.7 m at 2500 m
    assert 1500 * math.tan(math.radians(40)) == pytest.approx(1258.6, abs=0.1)
    (notice,) = _notices(700.0)
    assert notice.startswith("env.obs_radius_m=700 m is below every coverage radius (1259-2098 m")
    assert _notices(1259.0) == [] and _notices(2100.0) == []
    assert len(_notices(1300.0, altitude_levels_m=[2000.0, 2500.0])) == 1  # 2000 tan 40 = 1678 m


def test_the_leaders_higher_post_gives_agent_m_minus_1_its_own_levels():
    import torch

    from uavmarl.envs import UAVBSEnv
    env = UAVBSEnv(scenario_values("pomdp_leader_high"), num_envs=2, seed=0)
    world = env.world
    assert world.uav_pos[:, :4, 2].tolist() == [[1500.0, 1500.0, 1500.0, 2500.0]] * 2  # level 0 of each
    pos = world.uav_pos[:, :4]
    heights = []
    for action in (5, 5, 5, 6):  # up, up, up (held at the top), down
        pos, _ = world.move_agents(pos, world.energy, torch.full((2, 4), action))
        heights.append(pos[0, :, 2].tolist())
    assert heights == [[2000.0] * 3 + [2750.0], [2500.0] * 3 + [3000.0], [2500.0] * 3 + [3000.0], [2000.0] * 3 + [2750.0]]
    default = UAVBSEnv(scenario_values("pomdp"), num_envs=1, seed=0).world
    assert default.levels.tolist() == [[1500.0, 2000.0, 2500.0]] * 4


@pytest.mark.parametrize("levels", [[2500.0, 3000.0], [3000.0, 2750.0, 2500.0], [2500.0, 2750.0, 3500.0]])
def test_bad_leader_levels_are_refused_naming_the_field(levels):
    with pytest.raises(ValueError, match=r"^env\.leader_altitude_levels_m: .*3 strictly increasing altitudes"):
        load_env_config({"max_altitude_m": 3000.0, "leader_altitude_levels_m": levels})


def test_a_run_of_an_overridden_world_is_written_under_its_own_name(tmp_path):
    from omegaconf import OmegaConf

    from uavmarl.training import train
    tiny = ["num_envs=2", "trainer.episodes=2", "trainer.warmup_episodes=2", "trainer.eval_every=0", "trainer.final_eval_envs=0",
            "trainer.checkpoint_every=1", "trainer.progress=false", "trainer.num_threads=1", "method=random",
            "env.n_ues=5", "env.episode_steps=4", "env=pomdp_r1000"]
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        cfg = compose("config", overrides=tiny)
    train(cfg, tmp_path / "run")
    assert OmegaConf.load(tmp_path / "run" / "config.yaml").env.name == "pomdp_r1000+episode_steps=4+n_ues=5"
