"""Prioritized replay (uavmarl.training.prioritized): sampling in proportion to the priorities
the TD errors give, the importance weights by hand, new transitions at the largest priority,
its state in the buffer's ``state_dict``, and the weights reaching both kinds of loss."""
from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from uavmarl.training.prioritized import PrioritizedSampler


def buffer(n: int, capacity: int = 16, alpha: float = 1.0, beta: float = 0.5, batch: int = 4):
    sampler = PrioritizedSampler(capacity, alpha, beta)
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(capacity), sampler=sampler, batch_size=batch)
    rb.extend(TensorDict({"x": torch.arange(float(n))}, [n]))
    return rb, sampler


def test_new_transitions_get_the_largest_priority_and_sampling_follows_the_td_errors():
    rb, s = buffer(4, alpha=0.5)
    assert s.priority[:4].tolist() == [1.0] * 4 and s.priority[4:].eq(0).all()  # only written slots can be drawn
    rb.update_priority(torch.tensor([0, 1, 2, 3]), torch.tensor([-3.0, 0.0, 8.0, 1.0]))  # |δ|, the sign dropped
    want = (torch.tensor([3.0, 0.0, 8.0, 1.0]) + 1e-6).sqrt()
    torch.testing.assert_close(s.priority[:4], want)
    assert float(s.max_priority) == pytest.approx(float(want.max()))
    rb.extend(TensorDict({"x": torch.tensor([9.0])}, [1]))
    assert s.priority[4].item() == pytest.approx(float(want.max()))  # the newcomer: the largest so far
    torch.manual_seed(0)
    index, info = s.sample(rb.storage, 200_000)
    freq = torch.bincount(index, minlength=5).float() / index.numel()
    p = s.priority[:5] / s.priority[:5].sum()
    torch.testing.assert_close(freq, p, atol=4e-3, rtol=0)
    assert freq[1] < 1e-3  # a zero TD error: priority eps^alpha = 1e-3 of the others' scale
    # w_i = (N P(i))^-beta / max_j (N P(j))^-beta, by hand
    n_p = 5 * p
    torch.testing.assert_close(info["priority_weight"], (n_p[index] ** -0.5) / (n_p.min() ** -0.5))
    assert info["priority_weight"].max() <= 1.0


def test_alpha_zero_is_uniform_with_unit_weights():
    rb, s = buffer(6, alpha=0.0)
    rb.update_priority(torch.arange(6), torch.tensor([5.0, 0.1, 2.0, 0.0, 9.0, 1.0]))
    assert s.priority[:6].eq(1.0).all()
    _, info = s.sample(rb.storage, 32)
    assert info["priority_weight"].eq(1.0).all()


def test_the_sample_carries_its_slots_and_weights_and_the_state_round_trips():
    rb, s = buffer(8, beta=1.0)
    sample = rb.sample()
    assert set(sample.keys()) == {"x", "index", "priority_weight"}
    assert torch.equal(sample["x"], sample["index"].float())
    rb.update_priority(sample["index"], torch.full((4,), 7.0))
    state = rb.state_dict()["_sampler"]
    other = PrioritizedSampler(16, 1.0, 1.0)
    other.load_state_dict(state)
    assert torch.equal(other.priority, s.priority) and float(other.max_priority) == float(s.max_priority)
    with pytest.raises(ValueError, match="trainer.buffer_size"):
        PrioritizedSampler(32, 1.0, 1.0).load_state_dict(state)
    with pytest.raises(ValueError, match="capacity"):
        PrioritizedSampler(0, 1.0, 1.0)
    s._empty()
    assert s.priority.eq(0).all() and float(s.max_priority) == 1.0
    with pytest.raises(RuntimeError, match="empty"):
        s.sample([], 4)


@pytest.mark.parametrize("method", ["proposed", "comp1"])
def test_a_training_step_updates_the_priorities_from_its_td_errors(method, monkeypatch):
    """``learn`` hands the loss one weight per transition and agent, and gives each sampled slot
    the largest ``|TD error|`` of its agents (DQN's squared error rooted)."""
    from test_learning import make_method

    cfg, env, m = make_method(f"method={method}")
    seen = {}
    real = m.update

    def update(sample):
        seen["weight"] = sample["priority_weight"].clone()
        out = real(sample)
        seen["td"], seen["index"] = sample["td_error"].clone(), sample["index"].clone()
        return out

    monkeypatch.setattr(m, "update", update)
    rb = TensorDictReplayBuffer(storage=LazyTensorStorage(1000), sampler=PrioritizedSampler(1000, 1.0, 0.4),
                                batch_size=16)
    from uavmarl.methods import expand_done_to_agents

    batch = expand_done_to_agents(env.rollout(env.cfg.episode_steps, m.collect_policy, break_when_any_done=False))
    m.learn(batch, rb, warm=True)
    assert seen["weight"].shape == (16, env.n_agents)
    td = seen["td"].reshape(16, -1).amax(-1)
    want = td.sqrt() if method == "comp1" else td
    slots = seen["index"]
    # a slot drawn twice keeps its last value: compare on the slots drawn once
    once = torch.bincount(slots, minlength=1000)[slots] == 1
    torch.testing.assert_close(rb.sampler.priority[slots[once]], want[once] + 1e-6)


@pytest.mark.parametrize("method,term", [("proposed", "loss_qvalue"), ("comp1", "loss")])
def test_the_td_term_is_the_weighted_mean_of_the_per_transition_terms(method, term):
    """Weights 1 give the unweighted loss; weights ``w [B, M]`` give ``Σ w l / Σ w`` of the
    per-transition, per-agent TD terms ``l`` (read off one-hot weights)."""
    from test_learning import ACTION, REWARD, TERMINATED, hand_batch, make_method

    torch.manual_seed(0)
    _cfg, env, m = make_method(f"method={method}")
    for p in m.loss.parameters():
        p.data.normal_(0.0, 0.3)
    batch = hand_batch(env, 3, REWARD, TERMINATED, ACTION)
    B, M = 3, env.n_agents

    def loss(weight=None):
        td = batch.clone()
        if weight is not None:
            td.set("priority_weight", weight)
        torch.manual_seed(1)
        return m.loss(td)[term].item()

    plain = loss()
    assert loss(torch.ones(B, M)) == pytest.approx(plain, rel=1e-6)
    terms = torch.tensor([[loss(torch.eye(B * M)[i].view(B, M)) for i in range(B * M)]]).view(B, M)
    assert terms.mean().item() == pytest.approx(plain, rel=1e-5)
    w = torch.tensor([[0.2, 1.0], [0.5, 0.1], [1.0, 0.7]])
    assert loss(w) == pytest.approx(float((w * terms).sum() / w.sum()), rel=1e-5)
