"""The replay buffer's checkpoint codec: value for value (bits included) after a round trip,
each ``next`` entry stored only where it is not the following slot's, nested batch sizes kept."""
from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from uavmarl.training.buffer_codec import _inflate, pack, unpack


def transitions(envs: int, steps: int, agents: int = 3, width: int = 5, seed: int = 0) -> TensorDict:
    """A collector-like batch flattened env by env: ``next`` observation of step t is the
    observation of step t + 1 within an episode, a fresh one after the last step."""
    g = torch.Generator().manual_seed(seed)
    states = torch.randn(envs, steps + 1, agents, width, generator=g)
    states[states.abs() < 0.7] = 0.0  # zeros, as in the real observation
    states[0, 1, 0, 0] = -0.0  # equal to 0.0 under ==, not bit for bit
    states[0, 2, 1, 1] = float("nan")
    done = torch.zeros(envs, steps, 1, dtype=torch.bool)
    done[:, -1] = True
    td = TensorDict({
        "agents": TensorDict({"observation": states[:, :-1], "action": torch.randint(0, 7, (envs, steps, agents), generator=g)},
                             [envs, steps, agents]),
        "done": torch.zeros(envs, steps, 1, dtype=torch.bool),
        "next": TensorDict({"agents": TensorDict({"observation": states[:, 1:], "reward": torch.randn(envs, steps, agents, 1, generator=g)},
                                                 [envs, steps, agents]),
                            "done": done}, [envs, steps]),
    }, [envs, steps])
    return td.reshape(-1)


def ring(capacity: int, *batches: TensorDict) -> tuple[TensorDict, int]:
    """A ring buffer of ``capacity`` slots after writing ``batches`` in turn: (storage, filled)."""
    storage = torch.zeros_like(batches[0][:1]).expand(capacity).clone()
    cursor = filled = 0
    for b in batches:
        index = (torch.arange(b.shape[0]) + cursor) % capacity
        storage[index] = b
        cursor, filled = (cursor + b.shape[0]) % capacity, min(capacity, filled + b.shape[0])
    return storage, filled


def assert_bitwise_equal(a: TensorDict, b: TensorDict) -> None:
    assert set(a.keys(True, True)) == set(b.keys(True, True))
    for k in a.keys(True, True):
        x, y = a.get(k), b.get(k)
        assert x.dtype == y.dtype and x.shape == y.shape, k
        assert x.numpy().tobytes() == y.numpy().tobytes(), k


@pytest.mark.parametrize("capacity,batches,envs", [(64, 1, 4), (40, 1, 4), (50, 3, 4), (8, 1, 1)],
                         ids=["part_filled", "exactly_full", "wrapped", "one_episode"])
def test_round_trip_is_bit_exact_with_nested_batch_sizes(capacity, batches, envs):
    storage, filled = ring(capacity, *(transitions(envs, 10, seed=s) for s in range(batches)))
    back = unpack(pack(storage, filled))
    assert back.batch_size == storage.batch_size
    assert back["agents"].batch_size == storage["agents"].batch_size == torch.Size([capacity, 3])
    assert unpack(pack(storage, 1))[:1]["agents", "observation"].equal(storage[:1]["agents", "observation"])  # one slot
    assert back["next", "agents"].batch_size == torch.Size([capacity, 3])
    assert_bitwise_equal(back[:filled], storage[:filled])
    assert not any(x.any() for x in back[filled:].values(True, True))  # the unwritten slots: zeros


def test_a_next_observation_is_stored_only_where_it_is_not_the_next_slots():
    """4 episodes of 10 steps in order: the next observation differs from the following slot's
    observation only at the 4 episode ends (the last also wraps to slot 0), where it is kept."""
    storage = transitions(4, 10)
    packed = pack(storage, 40)
    follows = packed["follows"]
    assert set(follows) == {"next.agents.observation", "next.done"} and "agents.observation" in packed["leaves"]
    differs = _inflate(follows["next.agents.observation"]["differs"])
    assert differs.nonzero().flatten().tolist() == [9, 19, 29, 39]
    assert _inflate(follows["next.agents.observation"]["rows"]).shape == (4, 3, 5)
    # a -0.0 where the following slot holds 0.0 is a difference, kept as it is
    storage["next", "agents", "observation"][3, 0, 0] = -0.0
    storage["agents", "observation"][4, 0, 0] = 0.0
    assert _inflate(pack(storage, 40)["follows"]["next.agents.observation"]["differs"])[3]
    assert_bitwise_equal(unpack(pack(storage, 40)), storage)


def test_it_loads_with_weights_only_and_on_the_device_asked(tmp_path):
    storage = transitions(2, 6)
    torch.save(pack(storage, 12), tmp_path / "b.pt")
    back = unpack(torch.load(tmp_path / "b.pt", weights_only=True), device="cpu")
    assert back.device == torch.device("cpu")
    assert_bitwise_equal(back, storage)


def test_a_foreign_format_is_refused():
    packed = pack(transitions(1, 4), 4)
    packed["format"] = 0
    with pytest.raises(ValueError, match="format"):
        unpack(packed)
