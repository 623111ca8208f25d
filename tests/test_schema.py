"""The config schema (uavmarl/schema/): every shipped YAML composes typed by its dataclass and
validates; a wrong type, an out-of-range value, an unknown choice or an unknown key names the field."""
from __future__ import annotations

import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf
from omegaconf.errors import ValidationError
from repo import REPO

from uavmarl.envs.config import load_env_config
from uavmarl.methods import Method, method_class
from uavmarl.methods.losses import ACTOR_LOSSES
from uavmarl.models.nets import ACTIVATIONS as NET_ACTIVATIONS
from uavmarl.schema import CONFIG_DIR, METHODS, CTDESACConfig, EnvConfig, IQLConfig, MethodConfig, TrainerConfig, build, method_config
from uavmarl.schema.method import NetConfig
from uavmarl.training.config import validate_train_config

ENVS = sorted(p.stem for p in (CONFIG_DIR / "env").glob("*.yaml"))
METHOD_NAMES = sorted(p.stem for p in (CONFIG_DIR / "method").glob("*.yaml"))
TRAINERS = sorted(p.stem for p in (CONFIG_DIR / "trainer").glob("*.yaml"))
HPARAMS = sorted(p.stem for p in (CONFIG_DIR / "hparams").glob("*.yaml"))


def compose_cfg(*overrides: str, hydra: bool = False):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        return compose("config", overrides=list(overrides), return_hydra_config=hydra)


@pytest.mark.slow
@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("method", METHOD_NAMES)
@pytest.mark.parametrize("trainer", TRAINERS)
def test_every_shipped_yaml_composes_typed_and_validates(env, method, trainer):
    cfg = compose_cfg(f"env={env}", f"method={method}", f"trainer={trainer}")
    assert OmegaConf.get_type(cfg.env) is EnvConfig and OmegaConf.get_type(cfg.trainer) is TrainerConfig
    assert OmegaConf.get_type(cfg.method) is METHODS[cfg.method.algorithm]
    assert not OmegaConf.missing_keys(cfg)  # the YAML sets every field of its schema
    validate_train_config(cfg)
    assert type(method_config(cfg.method)) is METHODS[cfg.method.algorithm]


def _search_space(params) -> dict[str, list]:
    """Each swept key with the values to try: a choice's values, an interval's two ends."""
    overrides = OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in params.items()])
    space = {}
    for o in overrides:
        sweep = o.value()
        space[o.key_or_group] = list(sweep.list) if hasattr(sweep, "list") else [sweep.start, sweep.end]
    return space


@pytest.mark.parametrize("study", HPARAMS)
def test_every_tuning_search_space_lies_inside_the_schema(study):
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    cfg = compose_cfg(f"method={study}", f"+hparams={study}", hydra=True)
    space = _search_space(cfg.hydra.sweeper.params)
    assert space, study
    for key, values in space.items():
        for value in values:
            trial = cfg.copy()
            OmegaConf.update(trial, key, value, merge=False)  # the typed node takes the value's type
            validate_train_config(trial)


@pytest.mark.parametrize("study", HPARAMS)
def test_every_search_space_holds_its_methods_defaults(study):
    """A study can start from the shipped config (``scripts/results.py start-study``): each default is
    one of a choice's values or inside an interval."""
    pytest.importorskip("hydra_plugins.hydra_optuna_sweeper")
    cfg = compose_cfg(f"method={study}", f"+hparams={study}", hydra=True)
    params = cfg.hydra.sweeper.params
    for o in OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in params.items()]):
        default, sweep = OmegaConf.select(cfg, o.key_or_group), o.value()
        if hasattr(sweep, "list"):
            assert default in list(sweep.list), (o.key_or_group, default, sweep.list)
        else:
            assert sweep.start <= default <= sweep.end, (o.key_or_group, default, sweep.start, sweep.end)


def test_schema_and_implementations_agree():
    assert all(issubclass(method_class(a), Method) for a in METHODS)
    actor_loss = next(f for f in CTDESACConfig.__dataclass_fields__.values() if f.name == "actor_loss")
    assert set(actor_loss.metadata["choices"]) == set(ACTOR_LOSSES)
    activation = next(f for f in NetConfig.__dataclass_fields__.values() if f.name == "activation")
    assert set(activation.metadata["choices"]) == set(NET_ACTIVATIONS)


@pytest.mark.parametrize("override,named,allowed", [
    ("env.n_agents=0", "env.n_agents", ">= 1"),
    ("env.nonagent_failure_prob=1.5", "env.nonagent_failure_prob", "<= 1"),
    ("env.beamwidth_deg=180", "env.beamwidth_deg", "< 180"),
    ("env.rate_model=foo", "env.rate_model", "['shannon', 'mcs']"),
    ("method.gamma=1.0", "method.gamma", "< 1"),
    ("method.actor.activation=gelu", "method.actor.activation", "['relu', 'tanh', 'elu']"),
    ("method.critic.trunk=none", "method.critic.trunk", "['shared', 'per_agent', 'joint_action', 'dueling', 'attention']"),
    ("method.actor_loss=mse", "method.actor_loss", "['sac', 'kl']"),
    ("method.eps_end=0.9", "method.eps_end", "method.eps_init"),
    ("trainer.batch_size=0", "trainer.batch_size", ">= 1"),
    ("trainer.buffer_size=100", "trainer.buffer_size", "trainer.batch_size=256"),
    ("trainer.num_threads=two", "trainer.num_threads", "'auto' or an integer >= 1"),
    ("device=tpu", "device", "cpu, cuda or cuda:N"),
])
def test_an_out_of_range_value_or_unknown_choice_names_the_field(override, named, allowed):
    cfg = compose_cfg(override)
    with pytest.raises(ValueError) as info:
        validate_train_config(cfg)
    msg = str(info.value)
    assert msg.startswith(f"{named}: ") and allowed in msg, msg


@pytest.mark.parametrize("override,named", [
    ("trainer.batch_size=abc", "trainer.batch_size"),
    ("env.n_ues=2.5", "env.n_ues"),
    ("method.lr=fast", "method.lr"),
    ("method.fixed_alpha=maybe", "method.fixed_alpha"),
    ("env.altitude_levels_m=[1500,high]", "env.altitude_levels_m"),
    ("method.gama=0.5", "method.gama"),  # a key the schema does not have
])
def test_a_wrong_type_or_unknown_key_is_refused_at_composition_naming_the_field(override, named):
    with pytest.raises(ConfigCompositionException) as info:
        compose_cfg(override)
    cause = info.value.__cause__
    assert isinstance(cause, (ValueError, KeyError, AttributeError)), repr(cause)
    assert f"full_key: {named}" in str(cause), str(cause)


def test_a_key_appended_past_the_schema_is_refused_by_validation():
    with pytest.raises(ValueError, match=r"^env: unknown key\(s\) \['n_uavs'\]"):
        validate_train_config(compose_cfg("+env.n_uavs=3"))


def test_a_typed_node_refuses_a_wrong_type_on_assignment():
    cfg = compose_cfg()
    with pytest.raises(ValidationError, match="trainer.episodes"):
        cfg.trainer.episodes = 2.5
    assert isinstance(ValidationError("x"), ValueError)


@pytest.mark.parametrize("data,named,allowed", [
    ({"episodes": "8"}, "trainer.episodes", "an integer"),  # from code no string becomes a number
    ({"episodes": True}, "trainer.episodes", "an integer"),
    ({"episodes": 2**63}, "trainer.episodes", "64-bit"),
    ({"compile": 1}, "trainer.compile", "true or false"),
    ({"name": None}, "trainer.name", "a string"),
    ({"batch_size": float("nan")}, "trainer.batch_size", "an integer"),
])
def test_a_plain_dict_is_checked_strictly(data, named, allowed):
    quick = OmegaConf.to_container(compose_cfg().trainer, resolve=True)
    with pytest.raises(ValueError) as info:
        build(TrainerConfig, {**quick, **data})
    msg = str(info.value)
    assert msg.startswith(f"{named}: must ") and allowed in msg, msg


def test_missing_and_unknown_keys_name_the_field_and_the_algorithm():
    comp1 = OmegaConf.to_container(compose_cfg("method=comp1").method)
    shared = {k: v for k, v in comp1.items() if k not in ("double_dqn", "dueling")}  # the fields both learners have
    with pytest.raises(ValueError, match=r"^method\.critic: missing for method\.algorithm='ctde_sac'"):
        method_config({**shared, "algorithm": "ctde_sac"})
    with pytest.raises(ValueError, match=r"^method: unknown key\(s\) \['double_dqn', 'dueling'\] for method\.algorithm='ctde_sac'"):
        method_config({**comp1, "algorithm": "ctde_sac"})
    with pytest.raises(ValueError, match=r"^method: unknown key\(s\) \['actor',.*for method\.algorithm='planner'"):
        method_config({**comp1, "algorithm": "planner", "max_sweeps": 2})
    with pytest.raises(ValueError, match=r"^method\.algorithm: must be one of \['ctde_sac', 'iql'"):
        method_config({**comp1, "algorithm": "sarsa"})
    with pytest.raises(ValueError, match=r"^method\.actor: must be a node with the keys"):
        method_config({**comp1, "actor": "dnn"})
    assert type(method_config(comp1)) is IQLConfig and isinstance(method_config(comp1), MethodConfig)


def test_load_env_config_returns_the_schema_instance():
    for cfg in (None, {"n_ues": 10}, compose_cfg("env=fomdp").env, OmegaConf.load(CONFIG_DIR / "env" / "fomdp.yaml")):
        assert isinstance(load_env_config(cfg), EnvConfig)


@pytest.mark.slow
def test_the_train_script_prints_the_field_of_a_wrong_type(tmp_path):
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "train.py"), "trainer.batch_size=abc",
                           f"hydra.run.dir={tmp_path}"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode != 0
    assert "full_key: trainer.batch_size" in proc.stderr and "could not be converted to Integer" in proc.stderr


def test_a_method_node_written_before_a_field_existed_builds_with_the_fields_default():
    """A run's config.yaml from before ``method.crossq``, ``method.critic.batch_renorm`` and
    ``method.reset_every`` (struct mode, as Hydra gives it) builds its method with their defaults,
    and the node itself is left as it was."""
    from omegaconf import OmegaConf
    from test_learning import compose_cfg

    from uavmarl.envs import UAVBSEnv
    from uavmarl.methods import build_method

    cfg = compose_cfg("method=proposed")
    node = OmegaConf.to_container(cfg.method)
    del node["crossq"], node["reset_every"], node["critic"]["batch_renorm"]
    old = OmegaConf.create(node)
    OmegaConf.set_struct(old, True)
    method = build_method(old, UAVBSEnv(cfg.env, num_envs=2, seed=0), total_frames=100, episodes_per_batch=2, updates_per_batch=1)
    assert (method.cfg.crossq, method.cfg.reset_every, method.cfg.critic.batch_renorm) == (False, 0, False)
    assert "crossq" not in old and "batch_renorm" not in old.critic
