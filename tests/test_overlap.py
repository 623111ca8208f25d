"""Coverage areas and the overlap ratio against exact circle geometry (docs/model.md §2.8)."""
from __future__ import annotations

import math

import pytest
import torch
from conftest import grid_areas

from uavmarl.physics import coverage_areas, overlap_ratio

L = 6000.0
ROWS = 256  # fine raster for the area tests; omega accuracy at the default 32 rows: scripts/bench.py overlap
TOL_W = 0.03  # docs/model.md §2.8: absolute error in omega


def _areas(centers, radii, active=None, rows=ROWS):
    c = torch.tensor(centers, dtype=torch.float64)
    r = torch.tensor(radii, dtype=torch.float64)
    a = torch.ones(len(radii), dtype=torch.bool) if active is None else torch.tensor(active)
    return coverage_areas(c, r, a, map_size_m=L, rows=rows)


def _omegas(each, union, inter):
    return (overlap_ratio(each, union, inter, mode="union_ratio").item(),
            overlap_ratio(each, union, inter, mode="paper_printed").item())


def lens_area(r1, r2, d):
    """Exact area of the intersection of two disks at centre distance ``d``."""
    if d >= r1 + r2:
        return 0.0
    if d <= abs(r1 - r2):
        return math.pi * min(r1, r2) ** 2
    a1 = r1 * r1 * math.acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1))
    a2 = r2 * r2 * math.acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2))
    k = 0.5 * math.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))
    return a1 + a2 - k


def test_lens_formula_sanity():
    r, d = 1000.0, 1000.0
    # equal radii: 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2)
    assert lens_area(r, r, d) == pytest.approx(2 * r * r * math.acos(d / (2 * r)) - d / 2 * math.sqrt(4 * r * r - d * d))


@pytest.mark.parametrize("d", [300.0, 1000.0, 1700.0])
def test_two_overlapping_equal_disks(d):
    r = 1000.0
    each, union, inter = _areas([[3000.0 - d / 2, 3000.0], [3000.0 + d / 2, 3000.0]], [r, r])
    lens = lens_area(r, r, d)
    disk = math.pi * r * r
    assert each.tolist() == pytest.approx([disk, disk], rel=0.01)
    assert union.item() == pytest.approx(2 * disk - lens, rel=0.01)
    assert inter.item() == pytest.approx(lens, rel=0.02, abs=0.002 * disk)
    w_union, w_paper = _omegas(each, union, inter)
    assert abs(w_union - (1 - (2 * disk - lens) / (2 * disk))) <= TOL_W
    assert abs(w_paper - (1 - lens / (2 * disk - lens))) <= TOL_W


def test_two_overlapping_unequal_disks_off_axis():
    c1, c2, r1, r2 = (2500.0, 2600.0), (3300.0, 3400.0), 1258.65, 2097.75
    d = math.dist(c1, c2)
    each, union, inter = _areas([c1, c2], [r1, r2])
    lens = lens_area(r1, r2, d)
    exact_union = math.pi * (r1 * r1 + r2 * r2) - lens
    assert union.item() == pytest.approx(exact_union, rel=0.01)
    assert inter.item() == pytest.approx(lens, rel=0.01)
    w_union, w_paper = _omegas(each, union, inter)
    assert abs(w_union - (1 - exact_union / (math.pi * (r1 * r1 + r2 * r2)))) <= TOL_W
    assert abs(w_paper - (1 - lens / exact_union)) <= TOL_W


def test_disjoint_disks():
    each, union, inter = _areas([[1500.0, 3000.0], [4500.0, 3000.0]], [1000.0, 1000.0])
    assert union.item() == pytest.approx(each.sum().item(), rel=1e-9)
    assert inter.item() == 0.0
    w_union, w_paper = _omegas(each, union, inter)
    assert w_union == pytest.approx(0.0, abs=1e-9)
    assert w_paper == pytest.approx(1.0, abs=1e-9)


def test_single_disk():
    r = 1258.65
    each, union, inter = _areas([[3000.0, 3000.0]], [r])
    assert each.item() == pytest.approx(math.pi * r * r, rel=0.005)
    assert union.item() == pytest.approx(each.item(), rel=1e-9)
    assert inter.item() == pytest.approx(each.item(), rel=1e-9)
    assert _omegas(each, union, inter) == pytest.approx((0.0, 0.0), abs=1e-9)


def test_single_active_disk_among_inactive_ones():
    r = 1000.0
    each, union, inter = _areas([[3000.0, 3000.0], [3200.0, 3000.0], [1000.0, 1000.0]], [r, 5000.0, r], [True, False, False])
    assert each[1].item() == 0.0 and each[2].item() == 0.0
    assert union.item() == pytest.approx(math.pi * r * r, rel=0.005)
    assert inter.item() == pytest.approx(union.item(), rel=1e-9)
    assert _omegas(each, union, inter) == pytest.approx((0.0, 0.0), abs=1e-9)


def test_no_active_disk():
    each, union, inter = _areas([[3000.0, 3000.0], [3500.0, 3000.0]], [1000.0, 1000.0], [False, False])
    assert each.tolist() == [0.0, 0.0] and union.item() == 0.0 and inter.item() == 0.0
    assert _omegas(each, union, inter) == (0.0, 0.0)


def test_zero_radius_disks_give_zero():
    each, union, inter = _areas([[3000.0, 3000.0]], [0.0])
    assert union.item() == 0.0
    assert _omegas(each, union, inter) == (0.0, 0.0)


@pytest.mark.parametrize("center,fraction", [((0.0, 3000.0), 0.5), ((6000.0, 3000.0), 0.5), ((3000.0, 0.0), 0.5),
                                             ((3000.0, 6000.0), 0.5), ((0.0, 0.0), 0.25), ((6000.0, 6000.0), 0.25)])
def test_disk_clipped_by_map_edge(center, fraction):
    r = 1000.0
    each, union, _ = _areas([center], [r])
    assert each.item() == pytest.approx(fraction * math.pi * r * r, rel=0.01)
    assert union.item() == pytest.approx(each.item(), rel=1e-9)


def test_adding_an_inactive_disk_changes_nothing():
    c = [[2500.0, 3000.0], [3500.0, 3000.0]]
    base = _areas(c, [1000.0, 1000.0])
    more = _areas(c + [[3000.0, 3000.0]], [1000.0, 1000.0, 3000.0], [True, True, False])
    assert more[0][:2].tolist() == pytest.approx(base[0].tolist())
    assert more[1].item() == pytest.approx(base[1].item()) and more[2].item() == pytest.approx(base[2].item())


def test_overlap_ratio_bad_mode():
    each, union, inter = _areas([[3000.0, 3000.0]], [1000.0])
    with pytest.raises(ValueError, match="overlap"):
        overlap_ratio(each, union, inter, mode="intersection")


def test_random_batch_against_brute_force_raster():
    """Random batched configurations (J = 7, random activity, disks crossing edges and each
    other) against a fine brute-force raster written here."""
    g = torch.Generator().manual_seed(11)
    B, J = 6, 7
    centers = torch.rand(B, J, 2, generator=g, dtype=torch.float64) * L
    radii = torch.rand(B, J, generator=g, dtype=torch.float64) * 1500 + 600
    active = torch.rand(B, J, generator=g) < 0.75
    active[0] = False          # none active
    active[1] = False
    active[1, 3] = True        # one active
    centers[2] = torch.tensor([3000.0, 3000.0]) + torch.randn(J, 2, generator=g, dtype=torch.float64) * 150
    active[2] = True           # all heavily overlapping: non-empty intersection
    each, union, inter = coverage_areas(centers, radii, active, map_size_m=L, rows=ROWS)
    assert each.shape == (B, J) and union.shape == (B,) and inter.shape == (B,)
    w_u = overlap_ratio(each, union, inter, mode="union_ratio")
    w_p = overlap_ratio(each, union, inter, mode="paper_printed")
    for b in range(B):
        e_ref, u_ref, i_ref = grid_areas(centers[b].tolist(), radii[b].tolist(), active[b].tolist(), L, n=1200)
        scale = math.pi * 2100.0**2
        assert each[b].tolist() == pytest.approx(e_ref, abs=0.01 * scale)
        assert union[b].item() == pytest.approx(u_ref, abs=0.01 * scale)
        assert inter[b].item() == pytest.approx(i_ref, abs=0.01 * scale)
        tot = sum(e_ref)
        wu_ref = 0.0 if tot == 0 else 1 - u_ref / tot
        wp_ref = 0.0 if u_ref == 0 else 1 - i_ref / u_ref
        assert abs(w_u[b].item() - wu_ref) <= TOL_W
        assert abs(w_p[b].item() - wp_ref) <= TOL_W
    assert inter[2].item() > 0 and w_u[0].item() == 0.0 and w_p[0].item() == 0.0
    assert w_u[1].item() == pytest.approx(0.0, abs=1e-9) and w_p[1].item() == pytest.approx(0.0, abs=1e-9)


def test_batched_equals_one_by_one():
    g = torch.Generator().manual_seed(12)
    centers = torch.rand(3, 4, 5, 2, generator=g) * L
    radii = torch.rand(3, 4, 5, generator=g) * 2000
    active = torch.rand(3, 4, 5, generator=g) < 0.6
    each, union, inter = coverage_areas(centers, radii, active, map_size_m=L, rows=ROWS)
    assert each.shape == (3, 4, 5) and union.shape == (3, 4)
    for a in range(3):
        for b in range(4):
            e1, u1, i1 = coverage_areas(centers[a, b], radii[a, b], active[a, b], map_size_m=L, rows=ROWS)
            torch.testing.assert_close(each[a, b], e1, rtol=1e-5, atol=1e-2)
            torch.testing.assert_close(union[a, b], u1, rtol=1e-5, atol=1e-2)
            torch.testing.assert_close(inter[a, b], i1, rtol=1e-5, atol=1e-2)


def test_union_ratio_bounds_and_monotone_in_distance():
    r = 1000.0
    ws = []
    for d in [0.0, 500.0, 1000.0, 1500.0, 2500.0]:
        each, union, inter = _areas([[3000.0 - d / 2, 3000.0], [3000.0 + d / 2, 3000.0]], [r, r])
        ws.append(overlap_ratio(each, union, inter, mode="union_ratio").item())
    assert ws[0] == pytest.approx(0.5, abs=TOL_W)  # two identical disks: 1 - 1/2
    assert all(a > b for a, b in zip(ws, ws[1:-1]))
    assert ws[-1] == pytest.approx(0.0, abs=1e-9)
    assert all(0.0 <= w <= 1.0 for w in ws)


def test_overlap_ratio_on_small_areas_and_without_the_intersection():
    """Areas below 1 m^2 are areas like any other (two equal disks of 0.3 m^2 each, one covering
    the other: union 0.3, so omega = 1 - 0.3 / 0.6 = 0.5; paper_printed 1 - 0.3 / 0.3 = 0); the
    printed form refuses to run without the intersection, saying what to call."""
    each, union = torch.tensor([[0.3, 0.3]]), torch.tensor([0.3])
    assert overlap_ratio(each, union, None).item() == pytest.approx(0.5)
    assert overlap_ratio(each, union, torch.tensor([0.3]), mode="paper_printed").item() == pytest.approx(0.0)
    assert overlap_ratio(each, torch.tensor([0.4]), torch.tensor([0.2]), mode="paper_printed").item() == pytest.approx(0.5)
    with pytest.raises(ValueError, match=r"^overlap 'paper_printed' needs the intersection area: call coverage_areas\(\.\.\., intersection=True\)$"):
        overlap_ratio(each, union, None, mode="paper_printed")


def test_a_disk_cut_by_the_left_edge_is_cut_exactly_at_zero():
    """The disk centred on x = 0 keeps exactly its right half: in each row the chord from 0 to
    cx + half, the same integral as the full disk's, halved. Rows cut at 1 m instead of 0 lose a
    1 m strip (about 2,000 m^2, 0.13 % here), which the full disk's own raster total resolves."""
    rows, r = 2048, 1000.0
    args = dict(map_size_m=6000.0, rows=rows)
    half, _, _ = coverage_areas(torch.tensor([[[0.0, 3000.0]]], dtype=torch.float64), torch.tensor([[r]], dtype=torch.float64),
                                torch.tensor([[True]]), **args)
    full, _, _ = coverage_areas(torch.tensor([[[3000.0, 3000.0]]], dtype=torch.float64), torch.tensor([[r]], dtype=torch.float64),
                                torch.tensor([[True]]), **args)
    assert half.item() == pytest.approx(full.item() / 2, rel=1e-9)
