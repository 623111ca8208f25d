"""Periodic resets (``method.reset_every``; methods/base.py, ``OffPolicyMethod.reset_networks``):
every network of the loss back to a fresh draw of its initialisation, its Adam moments cleared,
every ``reset_every`` updates; the temperature stays."""
from __future__ import annotations

import pytest
import torch
from test_learning import ACTION, REWARD, TERMINATED, compose_cfg, hand_batch, make_method

from uavmarl.training.config import validate_train_config


def networks(method) -> dict:
    return {k: v.clone() for k, v in method.loss.state_dict().items() if "alpha" not in k and not v.is_meta}


@pytest.mark.parametrize("name", ["proposed", "comp1"])
def test_a_reset_is_a_freshly_built_methods_networks_and_clears_their_moments(name):
    """After the second update of ``reset_every=2`` the networks are those a new method built from
    the same random state has (the updates draw no random numbers), the trained ones before it
    were not; the networks' Adam moments are gone, the temperature's stay."""
    _cfg, env, method = make_method(f"method={name}", "method.reset_every=2")
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    method.update(batch.clone())
    trained = networks(method)
    state = torch.get_rng_state()
    method.update(batch.clone())
    torch.set_rng_state(state)
    fresh = networks(type(method)(method.cfg, env, **method._made))
    now = networks(method)
    assert now.keys() == fresh.keys() and all(torch.equal(now[k], fresh[k]) for k in now)
    assert any(not torch.equal(trained[k], fresh[k]) for k in now)
    moments = {name: [p for p in params if p in method.optimizer.state] for name, params in zip(method.group_names, method.param_groups)}
    assert all(not kept for name, kept in moments.items() if name != "alpha")
    assert name == "comp1" or moments["alpha"]  # the temperature keeps its Adam state (and its value)
    method.update(batch.clone())
    assert method.updates == 3 and any(not torch.equal(networks(method)[k], fresh[k]) for k in fresh)  # learning again


def test_no_reset_without_reset_every():
    _cfg, env, method = make_method("method=proposed")
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    for _ in range(3):
        method.update(batch.clone())
    assert method.cfg.reset_every == 0 and all(method.optimizer.state.get(p) for g in method.param_groups for p in g)


def test_a_negative_reset_interval_names_the_field():
    with pytest.raises(ValueError, match=r"^method.reset_every: must be >= 0, got -1"):
        validate_train_config(compose_cfg("method=proposed", "method.reset_every=-1"))
