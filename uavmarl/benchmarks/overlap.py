"""Accuracy of the row raster of ``physics.coverage_areas`` against exact circle geometry.

    python scripts/bench.py overlap                       # rows 16 ... 256, 10 000 disk sets

Draws disk configurations the way the world produces them (agents on the 900 m move grid
around the map centre at one of the three levels, the three non-agents fixed, random
activity; plus random centres anywhere on the map with radii anywhere between the smallest
and the largest the world produces), computes the union and the intersection of
the disks clipped to the map exactly with Green's theorem (arcs of the circles plus the
covered parts of the map edges, in float64), and prints the largest absolute error of the
overlap ``omega`` of both modes (docs/model.md §2.8: at most 0.03) for each raster size, using
the same float32 code path the environment runs.
"""
from __future__ import annotations

import argparse
import math

import torch

from uavmarl.envs.config import load_env_config
from uavmarl.physics import circle_xy_m, coverage_areas, overlap_ratio, tan_half_beam


def _chords(circles: list[tuple[float, float, float]], x: float) -> list[tuple[float, float]]:
    """y-intervals cut by the vertical line at ``x`` out of each circle (empty ones left out)."""
    out = []
    for cx, cy, r in circles:
        h2 = r * r - (x - cx) ** 2
        if h2 > 0:
            h = math.sqrt(h2)
            out.append((cy - h, cy + h))
    return out


def _covered_length(intervals: list[tuple[float, float]], size: float, mode: str) -> float:
    """Length of the union (or intersection) of ``intervals`` inside ``[0, size]``."""
    clipped = [(max(a, 0.0), min(b, size)) for a, b in intervals]
    if mode == "intersection":
        lo, hi = max(a for a, _ in clipped), min(b for _, b in clipped)
        return max(0.0, hi - lo)
    total, reach = 0.0, -math.inf
    for a, b in sorted(clipped):
        if b > reach:
            total += b - max(a, reach)
            reach = b
    return total


def exact_area(circles: list[tuple[float, float, float]], size: float, mode: str) -> float:
    """Exact area of the union (``mode="union"``) or intersection of disks, clipped to
    ``[0, size]^2``: ``1/2 * contour integral of (x dy - y dx)`` over the region's boundary."""
    circles = sorted(set((float(cx), float(cy), float(r)) for cx, cy, r in circles if r > 0))
    if not circles:
        return 0.0
    inside = (lambda d, r: d < r) if mode == "union" else (lambda d, r: d <= r)
    area = 0.0
    for i, (cx, cy, r) in enumerate(circles):
        cuts = [0.0, 2 * math.pi]
        for k, (ox, oy, orad) in enumerate(circles):
            d = math.hypot(ox - cx, oy - cy)
            if k != i and abs(r - orad) < d < r + orad:
                base, half = math.atan2(oy - cy, ox - cx), math.acos((d * d + r * r - orad * orad) / (2 * d * r))
                cuts += [(base + half) % (2 * math.pi), (base - half) % (2 * math.pi)]
        for edge in (0.0, size):
            if abs(edge - cx) < r:
                a = math.acos((edge - cx) / r)
                cuts += [a, 2 * math.pi - a]
            if abs(edge - cy) < r:
                a = math.asin((edge - cy) / r)
                cuts += [a % (2 * math.pi), math.pi - a]
        cuts.sort()
        for a, b in zip(cuts, cuts[1:]):
            if b - a < 1e-15:
                continue
            m = 0.5 * (a + b)
            px, py = cx + r * math.cos(m), cy + r * math.sin(m)
            if not (0.0 <= px <= size and 0.0 <= py <= size):
                continue
            others = [math.hypot(px - ox, py - oy) for k, (ox, oy, orad) in enumerate(circles) if k != i]
            radii = [orad for k, (_, _, orad) in enumerate(circles) if k != i]
            hidden = [inside(d, orad) for d, orad in zip(others, radii)]
            if (mode == "union" and any(hidden)) or (mode != "union" and not all(hidden)):
                continue
            area += 0.5 * (r * cx * (math.sin(b) - math.sin(a)) - r * cy * (math.cos(b) - math.cos(a)) + r * r * (b - a))
    # map edges: only x = size (upwards) and y = size (leftwards) contribute to x dy - y dx
    right = _chords(circles, size)
    top = _chords([(cy, cx, r) for cx, cy, r in circles], size)
    for chords in (right, top):
        if len(chords) == len(circles) or (mode == "union" and chords):
            area += 0.5 * size * _covered_length(chords, size, "union" if mode == "union" else "intersection")
    return area


def sample_configs(n: int, cfg, gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``n`` disk sets ``(centers [n,J,2], radii [n,J], active [n,J])``: half world-like, half
    random centres with radii in the world's range."""
    M, K, L = cfg.n_agents, cfg.n_nonagents, cfg.map_size_m
    J, tan = M + K, tan_half_beam(cfg.beamwidth_deg)
    step = cfg.uav_speed_mps * cfg.dt_s
    levels = torch.tensor(cfg.altitude_levels_m, dtype=torch.float64)
    na = circle_xy_m(K, radius_m=cfg.nonagent_radius_m, first_angle_deg=cfg.nonagent_first_angle_deg, map_size_m=L).clamp(0, L)
    h = n // 2
    moves = torch.randint(-4, 5, (h, M, 2), generator=gen).double()
    agent_xy = (torch.tensor(cfg.agent_start_xy_m, dtype=torch.float64) + moves * step).clamp(0, L)
    world_c = torch.cat([agent_xy, na.expand(h, K, 2)], 1)
    world_r = torch.cat([levels[torch.randint(len(levels), (h, M), generator=gen)],
                         torch.full((h, K), cfg.nonagent_altitude_m, dtype=torch.float64)], 1) * tan
    rand_c = torch.rand(n - h, J, 2, generator=gen, dtype=torch.float64) * L
    r_lo, r_hi = cfg.altitude_levels_m[0] * tan, cfg.max_altitude_m * tan  # the radii the world can produce
    rand_r = r_lo + torch.rand(n - h, J, generator=gen, dtype=torch.float64) * (r_hi - r_lo)
    active = torch.rand(n, J, generator=gen) < 0.8
    return torch.cat([world_c, rand_c]), torch.cat([world_r, rand_r]), active


def main(argv: list[str]) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rows", type=int, nargs="+", default=[16, 24, 32, 48, 64, 128, 256])
    p.add_argument("--samples", type=int, default=10000)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    cfg = load_env_config()
    L = cfg.map_size_m
    centers, radii, active = sample_configs(args.samples, cfg, torch.Generator().manual_seed(args.seed))
    exact_u, exact_p = [], []
    for c, r, a in zip(centers.tolist(), radii.tolist(), active.tolist()):
        disks = [(x, y, rad) for (x, y), rad, on in zip(c, r, a) if on]
        union = exact_area(disks, L, "union")
        total = sum(exact_area([d], L, "union") for d in disks)
        inter = exact_area(disks, L, "intersection")
        exact_u.append(0.0 if total <= 0 else max(0.0, 1.0 - union / total))
        exact_p.append(0.0 if union <= 0 else 1.0 - inter / union)
    exact_u, exact_p = torch.tensor(exact_u), torch.tensor(exact_p)
    print(f"{args.samples} configurations (half world-like, half random), exact Green's-theorem areas")
    print(f"{'rows':>6} {'max|dw| union_ratio':>22} {'max|dw| paper_printed':>22}")
    for rows in args.rows:
        each, union, inter = coverage_areas(centers.float(), radii.float(), active, map_size_m=L, rows=rows)
        err_u = (overlap_ratio(each, union, inter, mode="union_ratio").double() - exact_u).abs().max().item()
        err_p = (overlap_ratio(each, union, inter, mode="paper_printed").double() - exact_p).abs().max().item()
        print(f"{rows:>6} {err_u:>22.4f} {err_p:>22.4f}")

