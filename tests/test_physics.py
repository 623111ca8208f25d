"""Physics functions against the figures of docs/model.md and against per-element ``math`` loops."""
from __future__ import annotations

import math

import pytest
import torch
from conftest import SPEC, spec_gain, spec_mcs, spec_pathloss, spec_power, spec_qos
from db_forms import antenna_gain_dbi, pathloss_db, sinr_and_interference

from uavmarl import physics
from uavmarl.physics.qos import VIDEO

POWER_KW = dict(
    profile_drag_coef=0.012, air_density=1.225, rotor_solidity=0.05, rotor_disc_area_m2=0.503,
    blade_angular_velocity=300.0, rotor_radius_m=0.4, induced_power_factor=0.1, weight_n=1.375 * 9.80665,
    tip_speed_mps=120.0, hover_induced_velocity_mps=4.03, fuselage_drag_ratio=0.6,
)
GAIN_KW = dict(max_gain_dbi=19.0, beamwidth_3db_deg=10.0)
PL_KW = dict(carrier_ghz=60.0, pathloss_const_db=32.5)
NOISE = dict(bandwidth_hz=2.16e9, thermal_noise_dbm_hz=-174.0, noise_figure_db=15.0)
SENS = torch.tensor(SPEC["mcs_sens"])
RATES = torch.tensor(SPEC["mcs_rate"])


def _gen(seed=0):
    return torch.Generator().manual_seed(seed)


# ----------------------------------------------------------------------------- energy (docs/model.md §2.3)
def test_hover_power_matches_spec():
    p = physics.rotary_wing_power(0.0, **POWER_KW)
    assert p == pytest.approx(128.9, abs=0.05)
    # hovering is exactly P_o + P_i
    p_o = 0.012 / 8 * 1.225 * 0.05 * 0.503 * 300.0**3 * 0.4**3
    p_i = 1.1 * (1.375 * 9.80665) ** 1.5 / math.sqrt(2 * 1.225 * 0.503)
    assert p == pytest.approx(p_o + p_i, rel=1e-12)


def test_move_power_matches_spec():
    assert physics.rotary_wing_power(20.0, **POWER_KW) == pytest.approx(170.3, abs=0.05)


def test_paper_printed_blade_profile_move_power():
    p = physics.rotary_wing_power(20.0, **POWER_KW, blade_profile="paper_printed")
    assert p == pytest.approx(962.0, abs=1.0)
    # the blade profile only matters when moving
    assert physics.rotary_wing_power(0.0, **POWER_KW, blade_profile="paper_printed") == pytest.approx(
        physics.rotary_wing_power(0.0, **POWER_KW), rel=1e-12)


def test_battery_fraction_over_an_episode():
    battery = 5870e-3 * 15.2 * 3600.0
    assert battery == pytest.approx(321206.4)
    hover = physics.rotary_wing_power(0.0, **POWER_KW) * 45.0 * 40 / battery
    move = physics.rotary_wing_power(20.0, **POWER_KW) * 45.0 * 40 / battery
    assert hover == pytest.approx(0.72, abs=0.005)
    assert move == pytest.approx(0.95, abs=0.006)


@pytest.mark.parametrize("blade", ["zeng2019", "paper_printed"])
def test_power_against_formula_over_speeds(blade):
    for v in [0.0, 0.5, 1.0, 4.03, 7.5, 10.0, 13.3, 20.0, 27.0, 35.0]:
        assert physics.rotary_wing_power(v, **POWER_KW, blade_profile=blade) == pytest.approx(spec_power(v, blade), rel=1e-12)


def test_power_curve_shape():
    # rotary-wing: slow flight needs less power than hovering, fast flight more
    hover = physics.rotary_wing_power(0.0, **POWER_KW)
    assert physics.rotary_wing_power(10.0, **POWER_KW) < hover < physics.rotary_wing_power(30.0, **POWER_KW)


def test_power_bad_blade_profile():
    with pytest.raises(ValueError, match="blade_profile"):
        physics.rotary_wing_power(20.0, **POWER_KW, blade_profile="paper")


# ----------------------------------------------------------------------------- channel (docs/model.md §2.5)
def test_noise_power():
    n = physics.noise_dbm(**NOISE)
    assert n == pytest.approx(-65.7, abs=0.05)
    assert n == pytest.approx(-174 + 10 * math.log10(2.16e9) + 15, abs=1e-12)


def test_pathloss_values_and_floor():
    d = torch.tensor([0.0, 0.3, 1.0, 10.0, 1000.0, 1500.0], dtype=torch.float64)
    pl = pathloss_db(d, **PL_KW)
    at1 = 32.5 + 20 * math.log10(60.0)
    assert pl[0].item() == pytest.approx(at1) and pl[1].item() == pytest.approx(at1) and pl[2].item() == pytest.approx(at1)
    assert pl[3].item() == pytest.approx(at1 + 20)
    assert pl[4].item() == pytest.approx(at1 + 60)
    assert pl[5].item() == pytest.approx(spec_pathloss(1500.0))


def _rate_straight_below(alt):
    loss = pathloss_db(torch.tensor([alt]), **PL_KW)
    rx = 19.0 + 24.0 + 3.0 - loss  # [N=1]
    sinr, interf = sinr_and_interference(
        rx, torch.zeros(1, 1), torch.tensor([0]), torch.tensor([True]), physics.noise_dbm(**NOISE))
    assert interf.item() == 0.0  # the serving UAV never interferes with itself
    return physics.shannon_rate_mbps(sinr, bandwidth_hz=2.16e9).item()


def test_rate_straight_below_1500m():
    assert _rate_straight_below(1500.0) == pytest.approx(31.5, abs=0.1)


def test_rate_straight_below_2500m():
    assert _rate_straight_below(2500.0) == pytest.approx(11.4, abs=0.1)


@pytest.mark.parametrize("delta,expected", [(0.0, 19.0), (0.5, 16.0), (1.0, 7.0), (2.0, 7.0 - 15 * math.log10(2.0))])
def test_antenna_gain_log10(delta, expected):
    g = antenna_gain_dbi(torch.tensor([delta * 10.0], dtype=torch.float64), **GAIN_KW)
    assert g.item() == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("delta,expected", [(0.0, 19.0), (0.5, 16.0), (1.0, 7.0), (2.0, 7.0 - 15 * math.log(2.0)), (4.0, 7.0 - 15 * math.log(4.0))])
def test_antenna_gain_ln(delta, expected):
    g = antenna_gain_dbi(torch.tensor([delta * 10.0], dtype=torch.float64), **GAIN_KW, log="ln")
    assert g.item() == pytest.approx(expected, abs=1e-9)


def test_antenna_gain_bad_log():
    with pytest.raises(ValueError, match="pattern_log"):
        physics.antenna_gain_linear(torch.zeros(1), **GAIN_KW, log="log2")


def test_antenna_gain_against_loop():
    psi = torch.rand(5, 7, 4, generator=_gen(1), dtype=torch.float64) * 180.0
    for log, f in (("log10", math.log10), ("ln", math.log)):
        g = antenna_gain_dbi(psi, **GAIN_KW, log=log)
        assert g.shape == psi.shape
        for idx in torch.cartesian_prod(*[torch.arange(s) for s in psi.shape]):
            i = tuple(idx.tolist())
            assert g[i].item() == pytest.approx(spec_gain(psi[i].item(), f), abs=1e-9)


def test_off_boresight_angles():
    h = torch.tensor([0.0, 1000.0, 1000.0, 1000.0, 500.0])
    below = torch.tensor([1500.0, 1000.0, 0.0, -1000.0, 2500.0])
    psi = physics.off_boresight_deg(h, below)
    expected = [0.0, 45.0, 90.0, 135.0, math.degrees(math.atan(0.2))]
    assert psi.tolist() == pytest.approx(expected, abs=1e-4)


def test_pathloss_and_boresight_against_loop():
    g = _gen(2)
    d = torch.rand(5, 7, 4, generator=g, dtype=torch.float64) * 5000.0
    h = torch.rand(5, 7, 4, generator=g, dtype=torch.float64) * 5000.0
    below = torch.rand(5, 7, 4, generator=g, dtype=torch.float64) * 3000.0 - 500.0
    pl = pathloss_db(d, **PL_KW)
    psi = physics.off_boresight_deg(h, below)
    for i in range(5):
        for n in range(7):
            for j in range(4):
                assert pl[i, n, j].item() == pytest.approx(spec_pathloss(d[i, n, j].item()), abs=1e-9)
                assert psi[i, n, j].item() == pytest.approx(math.degrees(math.atan2(h[i, n, j].item(), below[i, n, j].item())), abs=1e-9)


def test_sinr_against_loop():
    g = _gen(3)
    E, N, J = 5, 7, 4
    rx = torch.rand(E, N, generator=g, dtype=torch.float64) * 40 - 100
    interf_dbm = torch.rand(E, N, J, generator=g, dtype=torch.float64) * 40 - 110
    serving = torch.randint(-1, J, (E, N), generator=g)
    active = torch.rand(E, J, generator=g) < 0.7
    noise = physics.noise_dbm(**NOISE)
    sinr, imw = sinr_and_interference(rx, interf_dbm, serving, active, noise)
    assert sinr.shape == (E, N) and imw.shape == (E, N)
    for e in range(E):
        for n in range(N):
            s = serving[e, n].item()
            i_mw = sum(10 ** (interf_dbm[e, n, j].item() / 10) for j in range(J) if j != s and active[e, j])
            assert imw[e, n].item() == pytest.approx(i_mw, rel=1e-9, abs=1e-30)
            want = 0.0 if s < 0 else 10 ** (rx[e, n].item() / 10) / (10 ** (noise / 10) + i_mw)
            assert sinr[e, n].item() == pytest.approx(want, rel=1e-9, abs=1e-30)


def test_interference_lowers_rate():
    noise = physics.noise_dbm(**NOISE)
    rx = torch.tensor([-85.0])
    alone, _ = sinr_and_interference(rx, torch.tensor([[0.0, -70.0]]), torch.tensor([0]), torch.tensor([True, False]), noise)
    jammed, imw = sinr_and_interference(rx, torch.tensor([[0.0, -70.0]]), torch.tensor([0]), torch.tensor([True, True]), noise)
    assert imw.item() == pytest.approx(1e-7, rel=1e-5)
    assert jammed.item() < alone.item()


def test_shannon_against_loop():
    sinr = torch.rand(5, 7, generator=_gen(4), dtype=torch.float64) * 10
    a = physics.shannon_rate_mbps(sinr, bandwidth_hz=2.16e9)
    for e in range(5):
        for n in range(7):
            assert a[e, n].item() == pytest.approx(2160.0 * math.log2(1 + sinr[e, n].item()), rel=1e-12)
    assert physics.shannon_rate_mbps(torch.zeros(1), bandwidth_hz=2.16e9).item() == 0.0


@pytest.mark.parametrize("level", range(12))
def test_mcs_boundaries(level):
    s, r = SPEC["mcs_sens"][level], SPEC["mcs_rate"][level]
    below = 0.0 if level == 0 else SPEC["mcs_rate"][level - 1]
    out = physics.mcs_rate_mbps(torch.tensor([s, s - 0.01, s + 0.005]), SENS, RATES)
    assert out.tolist() == pytest.approx([r, below, r])


def test_mcs_below_table_and_above_table():
    out = physics.mcs_rate_mbps(torch.tensor([-200.0, -90.0, -78.001, -40.0, 0.0]), SENS, RATES)
    assert out.tolist() == pytest.approx([0.0, 0.0, 0.0, 4620.0, 4620.0])


def test_mcs_against_loop():
    x = torch.rand(5, 7, 4, generator=_gen(5)) * 40 - 85
    x[0, 0, :] = torch.tensor([-78.0, -53.0, -55.0, -61.0])  # exact sensitivities in the batch too
    out = physics.mcs_rate_mbps(x, SENS, RATES)
    assert out.shape == x.shape
    for idx in torch.cartesian_prod(*[torch.arange(s) for s in x.shape]):
        i = tuple(idx.tolist())
        assert out[i].item() == pytest.approx(spec_mcs(x[i].item()))


# ----------------------------------------------------------------------------- QoS (docs/model.md §2.7)
def test_qos_video_and_log_values():
    rate = torch.tensor([1024.0, 1124.0, 0.0, 0.0, math.e - 1, 31.5], dtype=torch.float64)
    svc = torch.tensor([VIDEO, VIDEO, VIDEO, 1, 2, 3])
    q = physics.qos(rate, svc, video_slope=0.01, video_midpoint_mbps=1024.0)
    assert q.tolist() == pytest.approx([0.5, 1 / (1 + math.exp(-1)), 1 / (1 + math.exp(10.24)), 0.0, 1.0, math.log(32.5)], rel=1e-9)


def test_qos_against_loop():
    g = _gen(6)
    rate = torch.rand(5, 7, generator=g, dtype=torch.float64) * 3000
    svc = torch.randint(0, 4, (5, 7), generator=g)
    q = physics.qos(rate, svc, video_slope=0.01, video_midpoint_mbps=1024.0)
    for e in range(5):
        for n in range(7):
            assert q[e, n].item() == pytest.approx(spec_qos(rate[e, n].item(), svc[e, n].item()), rel=1e-9)


# ----------------------------------------------------------------------------- coverage (docs/model.md §2.4)
def test_coverage_radius_values():
    r = physics.coverage_radius_m(torch.tensor([1500.0, 2500.0, 100.0], dtype=torch.float64),
                                  torch.tensor([0.0, 20.0, 200.0], dtype=torch.float64), beamwidth_deg=80.0)
    assert r.shape == (3, 3)  # [N, J]
    t = math.tan(math.radians(40.0))
    assert r[0, 0].item() == pytest.approx(1500 * t) and r[0, 1].item() == pytest.approx(2500 * t)
    assert r[0, 0].item() == pytest.approx(1258.65, abs=0.01)
    assert r[1, 1].item() == pytest.approx(2480 * t)
    assert r[2, 2].item() == 0.0  # UE above the UAV: no coverage, never negative


def test_coverage_radius_against_loop():
    g = _gen(7)
    uav = torch.rand(5, 4, generator=g, dtype=torch.float64) * 2500
    ue = torch.rand(5, 7, generator=g, dtype=torch.float64) * 600
    ue[0, 0] = 2600.0  # above every UAV
    r = physics.coverage_radius_m(uav, ue, beamwidth_deg=80.0)
    assert r.shape == (5, 7, 4)
    for e in range(5):
        for n in range(7):
            for j in range(4):
                want = max(0.0, uav[e, j].item() - ue[e, n].item()) * math.tan(math.radians(40))
                assert r[e, n, j].item() == pytest.approx(want, abs=1e-9)


def test_associate_hand_cases():
    # 4 UEs, 3 UAVs
    horizontal = torch.tensor([
        [100.0, 100.0, 100.0],   # covered by all, strongest is 2
        [100.0, 100.0, 100.0],   # 0 and 1 tie on power -> 0
        [100.0, 900.0, 100.0],   # strongest (1) does not cover; 2 inactive -> 0
        [900.0, 900.0, 900.0],   # nobody covers
    ])
    radius = torch.full((4, 3), 500.0)
    radius[2, 0] = 100.0  # boundary: distance == radius counts as covered
    rx = torch.tensor([
        [-90.0, -85.0, -80.0],
        [-80.0, -80.0, -95.0],
        [-90.0, -70.0, -60.0],
        [-50.0, -50.0, -50.0],
    ])
    active = torch.tensor([True, True, False])
    s = physics.associate(horizontal, radius, rx, active)
    assert s.dtype == torch.int64
    assert s.tolist() == [1, 0, 0, -1]  # UE 0: 2 is strongest but inactive -> 1
    s_all = physics.associate(horizontal, radius, rx, torch.tensor([True, True, True]))
    assert s_all.tolist() == [2, 0, 2, -1]
    assert physics.associate(horizontal, radius, rx, torch.zeros(3, dtype=torch.bool)).tolist() == [-1] * 4


def test_associate_against_loop():
    g = _gen(8)
    E, N, J = 5, 7, 4
    horizontal = torch.rand(E, N, J, generator=g) * 2000
    radius = torch.rand(E, N, J, generator=g) * 2000
    rx = torch.randint(-95, -90, (E, N, J), generator=g).float()  # few values: many ties
    active = torch.rand(E, J, generator=g) < 0.7
    s = physics.associate(horizontal, radius, rx, active)
    assert s.shape == (E, N)
    for e in range(E):
        for n in range(N):
            best, best_rx = -1, -math.inf
            for j in range(J):
                if active[e, j] and horizontal[e, n, j] <= radius[e, n, j] and rx[e, n, j].item() > best_rx:
                    best, best_rx = j, rx[e, n, j].item()
            assert s[e, n].item() == best



def test_non_agent_posts_on_their_circle_by_hand():
    """Three posts on the 3,000 m circle around the centre of the 6,000 m map, the first at 90
    degrees: (3000, 6000), then 210 and 330 degrees, (3000 -+ 3000 cos 30, 3000 - 3000 sin 30)."""
    xy = physics.circle_xy_m(3, radius_m=3000.0, first_angle_deg=90.0, map_size_m=6000.0)
    c30 = 3000.0 * math.cos(math.radians(30.0))
    want = torch.tensor([[3000.0, 6000.0], [3000.0 - c30, 1500.0], [3000.0 + c30, 1500.0]], dtype=torch.float64)
    assert xy.dtype == torch.float64
    torch.testing.assert_close(xy, want, rtol=0, atol=1e-9)
    assert xy[0].tolist() == [3000.0, 6000.0]  # exactly: float64 trigonometry
    one = physics.circle_xy_m(1, radius_m=100.0, first_angle_deg=0.0, map_size_m=1000.0)
    torch.testing.assert_close(one, torch.tensor([[600.0, 500.0]], dtype=torch.float64))
    assert physics.circle_xy_m(0, radius_m=1.0, first_angle_deg=0.0, map_size_m=10.0).shape == (0, 2)


def test_tan_half_beam_by_hand():
    assert physics.tan_half_beam(90.0) == pytest.approx(1.0)
    assert physics.tan_half_beam(60.0) == pytest.approx(1.0 / math.sqrt(3.0))
