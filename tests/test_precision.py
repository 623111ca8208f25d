"""``trainer.precision=bf16``: the loss on one batch within a stated tolerance of float32's, the
gradient's direction kept, float32 everywhere outside the networks, and the fallback to fp32 with
a notice where the machine has no fast bfloat16."""
from __future__ import annotations

import pytest
import torch
from test_learning import make_method

import uavmarl.models.precision as precision
from uavmarl.methods import build_method, expand_done_to_agents
from uavmarl.models.precision import Autocast, autocast, resolve_precision

# docs/model.md, "Precision": each loss term within 2 % (+ 1e-3 for terms near zero) of float32's
RTOL, ATOL, MIN_COSINE = 0.02, 1e-3, 0.99


def one_batch(method, env, n: int = 64):
    """``n`` replay transitions of one collected rollout of ``method``'s exploring policy."""
    with torch.no_grad():
        rollout = env.rollout(env.cfg.episode_steps, method.collect_policy, break_when_any_done=False)
    sample = method.transitions(expand_done_to_agents(rollout))[:n]
    return method.add_messages(sample) if getattr(method, "hears", False) else sample


def loss_and_gradient(method, sample, mode: str):
    method.optimizer.zero_grad(set_to_none=True)
    with autocast(mode, "cpu"):
        out = method.loss(sample.clone())
    total = sum(v for k, v in out.items() if k.startswith("loss"))
    total.backward()
    grad = torch.cat([p.grad.flatten() for group in method.param_groups for p in group if p.grad is not None])
    return {k: float(v.detach()) for k, v in out.items() if k.startswith("loss")}, grad


@pytest.mark.skipif(not precision.fast_bf16("cpu"), reason="this CPU has no fast bfloat16")
@pytest.mark.parametrize("name", ["proposed", "comp1", "comp2", "proposed_heard"])
def test_bf16_loss_matches_fp32_within_the_stated_tolerance(name):
    torch.manual_seed(0)
    _cfg, env, method = make_method(f"method={name}")
    sample = one_batch(method, env)
    (fp32, g32), (bf16, g16) = (loss_and_gradient(method, sample, mode) for mode in ("fp32", "bf16"))
    assert fp32.keys() == bf16.keys()
    for key in fp32:
        assert abs(bf16[key] - fp32[key]) <= RTOL * abs(fp32[key]) + ATOL, (key, fp32[key], bf16[key])
    assert not torch.equal(g32, g16)  # the products did run in bfloat16
    assert torch.nn.functional.cosine_similarity(g32, g16, 0) >= MIN_COSINE


@pytest.mark.parametrize("name", ["proposed", "comp1"])
def test_bf16_policies_write_float32_into_the_rollout(name):
    cfg, env, _ = make_method(f"method={name}")
    method = build_method(cfg.method, env, total_frames=1000, episodes_per_batch=4, updates_per_batch=1, precision="bf16")
    assert isinstance(method.collect_policy, Autocast) and isinstance(method.eval_policy, Autocast)
    with torch.no_grad():
        rollout = env.rollout(3, method.collect_policy, break_when_any_done=False)
    floats = [k for k, v in rollout.items(True, True) if v.is_floating_point()]
    assert ("agents", "logits" if name == "proposed" else "action_value") in floats
    assert all(rollout.get(k).dtype == torch.float32 for k in floats)


def test_bf16_without_fast_bfloat16_runs_fp32_with_a_notice(monkeypatch):
    monkeypatch.setattr(precision, "fast_bf16", lambda device: False)
    with pytest.warns(RuntimeWarning, match="no fast bfloat16.*running in fp32"):
        assert resolve_precision("bf16", "cpu") == "fp32"
    assert resolve_precision("fp32", "cpu") == "fp32"


def test_fp32_adds_no_wrapper_and_no_autocast():
    _cfg, _env, method = make_method("method=proposed")
    assert method.precision == "fp32" and method.in_precision(method.eval_policy) is method.eval_policy
    with autocast("fp32", "cpu"):
        assert not torch.is_autocast_enabled("cpu")


def test_an_unknown_precision_names_the_field():
    with pytest.raises(ValueError, match=r"^trainer.precision: must be one of \['fp32', 'bf16'\], got 'fp16'"):
        resolve_precision("fp16", "cpu")
