"""The linear-unit link functions used by the world agree with their dB definitions."""
from __future__ import annotations

import math

import pytest
import torch
from db_forms import antenna_gain_dbi, pathloss_db

from uavmarl import physics
from uavmarl.physics.channel import antenna_gain_linear, pathgain_linear, sinr_mw
from uavmarl.physics.coverage import associate_mw


@pytest.mark.parametrize("log", ["log10", "ln"])
def test_antenna_gain_linear_is_ten_to_the_db_pattern(log):
    psi = torch.linspace(0.0, 180.0, 2001, dtype=torch.float64)
    db = antenna_gain_dbi(psi, max_gain_dbi=19.0, beamwidth_3db_deg=10.0, log=log)
    lin = antenna_gain_linear(psi, max_gain_dbi=19.0, beamwidth_3db_deg=10.0, log=log)
    torch.testing.assert_close(lin, 10.0 ** (db / 10.0), rtol=1e-12, atol=0.0)


def test_pathgain_linear_is_ten_to_minus_the_pathloss():
    d = torch.tensor([0.0, 0.5, 1.0, 2.0, 1500.0, 2500.0, 8000.0], dtype=torch.float64)
    loss = pathloss_db(d, carrier_ghz=60.0, pathloss_const_db=32.5)
    gain = pathgain_linear(d.square(), carrier_ghz=60.0, pathloss_const_db=32.5)
    torch.testing.assert_close(gain, 10.0 ** (-loss / 10.0), rtol=1e-12, atol=0.0)


def test_associate_mw_and_sinr_mw_match_the_db_forms():
    g = torch.Generator().manual_seed(0)
    E, N, J = 6, 9, 5
    horizontal = torch.rand(E, N, J, generator=g, dtype=torch.float64) * 3000.0
    radius = torch.rand(E, N, J, generator=g, dtype=torch.float64) * 2500.0
    rx_dbm = -80.0 - 20.0 * torch.rand(E, N, J, generator=g, dtype=torch.float64)
    interf_dbm = -90.0 - 20.0 * torch.rand(E, N, J, generator=g, dtype=torch.float64)
    active = torch.rand(E, J, generator=g) > 0.3
    serving = physics.associate(horizontal, radius, rx_dbm, active)
    serving_mw, rx_serving_mw = associate_mw(horizontal, radius, 10.0 ** (rx_dbm / 10.0), active)
    assert torch.equal(serving, serving_mw)
    assert (serving >= 0).any() and (serving < 0).any()
    expected_rx = torch.where(serving >= 0, 10.0 ** (rx_dbm.gather(-1, serving.clamp_min(0).unsqueeze(-1)).squeeze(-1) / 10.0), 0.0)
    torch.testing.assert_close(rx_serving_mw, expected_rx, rtol=1e-12, atol=0.0)
    noise_dbm = -65.66
    sinr, interference = sinr_mw(expected_rx, 10.0 ** (interf_dbm / 10.0), serving, active, 10.0 ** (noise_dbm / 10.0))
    for e in range(E):  # per element, in plain math
        for n in range(N):
            j0 = int(serving[e, n])
            i_mw = sum(10.0 ** (float(interf_dbm[e, n, j]) / 10.0) for j in range(J) if bool(active[e, j]) and j != j0)
            assert math.isclose(float(interference[e, n]), i_mw, rel_tol=1e-12, abs_tol=1e-300)
            want = 0.0 if j0 < 0 else 10.0 ** (float(rx_dbm[e, n, j0]) / 10.0) / (10.0 ** (noise_dbm / 10.0) + i_mw)
            assert math.isclose(float(sinr[e, n]), want, rel_tol=1e-12, abs_tol=0.0)


def test_overlap_at_the_default_raster_is_within_spec_tolerance():
    """docs/model.md §2.8: omega within 0.03 of the exact value at the configured raster (here against a
    raster 32 times finer, itself within 0.001 of exact geometry), on world-like disk sets."""
    from uavmarl.schema import default_env_dict

    rows = default_env_dict()["overlap_raster_rows"]
    g = torch.Generator().manual_seed(3)
    B, J = 2000, 7
    centers = torch.rand(B, J, 2, generator=g, dtype=torch.float64) * 6000.0
    radii = torch.tensor([1500.0, 2000.0, 2500.0], dtype=torch.float64)[torch.randint(0, 3, (B, J), generator=g)] * math.tan(math.radians(40.0))
    active = torch.rand(B, J, generator=g) > 0.2
    coarse = physics.overlap_ratio(*physics.coverage_areas(centers, radii, active, map_size_m=6000.0, rows=rows))
    fine = physics.overlap_ratio(*physics.coverage_areas(centers, radii, active, map_size_m=6000.0, rows=32 * rows))
    assert (coarse - fine).abs().max() <= 0.03
    assert (fine > 0.1).float().mean() > 0.5  # the sets do overlap


def test_the_antenna_pattern_is_itus_log10_unless_told():
    psi = torch.linspace(0.0, 90.0, 37, dtype=torch.float64)
    kw = dict(max_gain_dbi=19.0, beamwidth_3db_deg=10.0)
    assert torch.equal(antenna_gain_linear(psi, **kw), antenna_gain_linear(psi, **kw, log="log10"))
    assert not torch.equal(antenna_gain_linear(psi, **kw), antenna_gain_linear(psi, **kw, log="ln"))
