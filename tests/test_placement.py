"""UE placement's rejection loop at its limit: the final allowed draw places the last UE.

``World._rand`` is scripted so that the exponential distance ``-mean * log1p(-u)`` is
either far off the map (``u = 0.999`` -> about 20.7 km) or zero (``u = 0`` -> the map
centre): draw 1 places every UE but the last, and only the final draw places it.
"""
from __future__ import annotations

import pytest
import torch

import uavmarl.envs.world as world_mod
from uavmarl.envs import UAVBSEnv
from uavmarl.envs.world import World

E, N = 2, 3
CENTRE = 3000.0
FAR, NEAR = 0.999, 0.0


def scripted_rand(monkeypatch, draws: int):
    """Script the reset's random numbers: altitude, then ``draws`` (distance, angle) pairs in
    which UE ``N - 1`` lands on the map only in the last pair. Later calls use the generator."""
    real = World._rand
    alt = torch.full((E, N), 0.5)
    script = [alt]
    for d in range(draws):
        u = torch.full((E, N), NEAR)
        if d < draws - 1:
            u[:, N - 1] = FAR  # the last UE stays off the map until the final draw
            if d > 0:
                u[:, : N - 1] = FAR  # already placed UEs must keep their first position
        script += [u, torch.full((E, N), 0.25)]  # angle 90 degrees
    calls = []

    def rand(self, *shape):
        if script:
            out = script.pop(0)
            assert tuple(shape) == tuple(out.shape)
            calls.append(shape)
            return out.to(self.device)
        return real(self, *shape)

    monkeypatch.setattr(World, "_rand", rand)
    return script, calls


@pytest.mark.parametrize("draws", [1, 2, 5])
def test_last_allowed_draw_places_the_last_ue(monkeypatch, draws):
    monkeypatch.setattr(world_mod, "MAX_PLACEMENT_DRAWS", draws)
    script, calls = scripted_rand(monkeypatch, draws)
    env = UAVBSEnv(dict(n_ues=N), num_envs=E, seed=0)
    assert not script and len(calls) == 1 + 2 * draws  # every scripted draw was used, the last one included
    ue = env.world.ue_pos
    assert torch.isfinite(ue).all()
    # distance 0 at any angle: the map centre; the off-map draws left nothing behind
    torch.testing.assert_close(ue[..., :2], torch.full((E, N, 2), CENTRE), rtol=0, atol=1e-3)


def test_one_draw_too_few_is_a_value_error_naming_the_field(monkeypatch):
    monkeypatch.setattr(world_mod, "MAX_PLACEMENT_DRAWS", 2)
    scripted_rand(monkeypatch, 3)  # the last UE needs a third draw
    with pytest.raises(ValueError, match="env.ue_distance_mean_m"):
        UAVBSEnv(dict(n_ues=N), num_envs=E, seed=0)


def test_real_generator_placement_when_the_last_draw_is_needed(monkeypatch):
    """Unscripted: the number of draws this seed needs, found by counting, then exactly that limit."""
    cfg = dict(n_ues=40, ue_distance_mean_m=6000.0)  # about half of the draws land off the map
    counted = []
    real = World._sample_ue_xy

    def count(self, E):
        calls = []
        orig = self._rand
        self._rand = lambda *s: (calls.append(s), orig(*s))[1]
        try:
            return real(self, E)
        finally:
            del self._rand
            counted.append(len(calls) // 2)

    monkeypatch.setattr(World, "_sample_ue_xy", count)
    UAVBSEnv(cfg, num_envs=8, seed=11)
    need = counted[0]
    assert need > 1
    counted.clear()
    monkeypatch.setattr(world_mod, "MAX_PLACEMENT_DRAWS", need)
    env = UAVBSEnv(cfg, num_envs=8, seed=11)
    assert counted == [need]  # the loop ran to its limit
    xy = env.world.ue_pos[..., :2]
    assert ((xy >= 0) & (xy <= 6000.0)).all()
    monkeypatch.setattr(world_mod, "MAX_PLACEMENT_DRAWS", need - 1)
    with pytest.raises(ValueError, match="env.ue_distance_mean_m"):
        UAVBSEnv(cfg, num_envs=8, seed=11)
