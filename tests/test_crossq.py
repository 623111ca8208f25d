"""CrossQ (``method.crossq``; methods/losses.py): no target critic; ``s`` and ``s'`` through the
batch-renormalised critic in one forward, the TD target from its ``s'`` half, detached."""
from __future__ import annotations

import math

import pytest
import torch
from test_learning import ACTION, CRITICS, REWARD, TERMINATED, A, critic_overrides, hand_batch, make_method, set_constant_output, set_critic_output

from uavmarl.training.config import validate_train_config

CROSSQ = ("method.crossq=true", "method.critic.batch_renorm=true")


@pytest.mark.parametrize("trunk", [c for c in CRITICS if c != "shared"] + ["shared"])
@pytest.mark.parametrize("value_target", ["actor", "boltzmann"])
def test_crossq_td_target_by_hand_bootstraps_from_the_critic_itself(value_target, trunk):
    """target = r + gamma (1 - terminated) V(s') with V from the online critics (there are no
    target copies): ``actor`` V = sum_a pi(a) (min_k Q_k(a) - alpha log pi(a)), ``boltzmann``
    V = alpha logsumexp(min_k Q_k / alpha)."""
    _cfg, env, method = make_method("method=proposed", "method.gamma=0.9", "method.alpha_init=0.5", *CROSSQ,
                                    f"method.value_target={value_target}", *critic_overrides(trunk))
    loss, M = method.loss, env.n_agents
    assert method.target_updater is None and not loss.delay_qvalue
    online = torch.tensor([[float(i) for i in range(M * A)], [float(2 * i) - 3 for i in range(M * A)]])  # [K=2, M*A]
    set_constant_output(loss.actor_network_params, torch.zeros(A))  # uniform policy: log pi = -ln 7
    set_critic_output(loss.qvalue_network_params, online, trunk, M)
    out = loss(hand_batch(env, 3, REWARD, TERMINATED, ACTION))
    alpha, gamma, want = 0.5, 0.9, 0.0
    for b in range(3):
        for m in range(M):
            min_q = [min(online[0, m * A + a], online[1, m * A + a]).item() for a in range(A)]
            if value_target == "actor":
                v_next = sum(min_q) / A + alpha * math.log(A)
            else:
                v_next = alpha * math.log(sum(math.exp(v / alpha) for v in min_q))
            y = REWARD[b, m, 0] + gamma * (1.0 - float(TERMINATED[b, m, 0])) * v_next
            want += sum((online[k, m * A + ACTION[b, m]] - y) ** 2 for k in range(2))
    assert out["loss_qvalue"].item() == pytest.approx(float(want) / (3 * M), rel=1e-5)


def test_the_critic_normalises_s_and_s_next_together():
    """The values at s are those of one forward over s and s' stacked, not of s alone (the batch
    statistics are the pair's), and the critic's statistics move: they are the critic's state."""
    _cfg, env, method = make_method("method=proposed", *CROSSQ)
    loss = method.loss
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    keys = loss.qvalue_network.in_keys
    stats = {k: v.clone() for k, v in loss.qvalue_network_params.items(True, True) if k[-1] == "running_mean" and not v.is_meta}
    assert stats and all(v.shape[0] == 2 for v in stats.values())  # one set per twin critic
    with torch.no_grad():
        q, _target = loss._q_and_target(batch)
        both = torch.cat([batch.select(*keys), batch.get("next").select(*keys)], 0)
        joint = loss._vmap_qnetworkN0(both, loss.qvalue_network_params).get(("agents", "action_value"))[:, :3]
        alone = loss._vmap_qnetworkN0(batch.select(*keys), loss.qvalue_network_params).get(("agents", "action_value"))
    torch.testing.assert_close(q, joint)
    assert not torch.allclose(q, alone, atol=1e-4)
    after = dict(loss.qvalue_network_params.items(True, True))
    assert all(not torch.equal(after[k], v) for k, v in stats.items())
    assert method.update(batch)["loss_qvalue"] > 0


@pytest.mark.parametrize("overrides,named", [
    (("method.crossq=true",), "method.crossq: needs method.critic.batch_renorm=true"),
    (("method.critic.batch_renorm=true", "method.critic.layer_norm=true"), "method.critic.batch_renorm: needs"),
    (("method.critic.batch_renorm=true", "method.critic.trunk=attention"), "method.critic.batch_renorm: needs"),
])
def test_crossq_settings_that_cannot_work_name_the_field(overrides, named):
    from test_learning import compose_cfg

    with pytest.raises(ValueError) as info:
        validate_train_config(compose_cfg("method=proposed", *overrides))
    assert str(info.value).startswith(named), str(info.value)
