"""Areas of the UAVs' ground coverage disks on the map and the overlap ratio (docs/model.md §2.8).

The map ``[0, L]^2`` is cut into ``rows`` horizontal strips; on the centre line of each
strip every disk is an exact interval in x, so unions and intersections are exact per row
and the only discretisation is the midpoint rule in y.

The union of ``J`` intervals on a row needs no sweep in interval order: with the left ends
``l_(1) <= ... <= l_(J)`` and the right ends ``h_(1) <= ... <= h_(J)`` sorted *separately*,
its length is ``sum_k h_(k) - max(l_(k), h_(k-1))`` (``h_(0) = -inf``); every term is
``>= 0``, a gap between merged pieces is ``l_(k) - h_(k-1) > 0``, and empty intervals
(``l = h``, a disk that misses the row or is inactive) add nothing. Sorting the short UAV
axis of two arrays is done with a fixed sorting network of elementwise min/max on
contiguous per-UAV slices, which is far cheaper than ``torch.sort`` over a length-7 axis
and needs no gather. Cost ``O(E * rows * J log^2 J)`` elementwise work, all batched.
"""
from __future__ import annotations

from functools import lru_cache

import torch
from torch import Tensor

# below this many elements per UAV slice one torch.sort kernel beats the network's many small ops
_NETWORK_MIN_SLICE = 1024


@lru_cache(maxsize=None)
def sorting_network(n: int) -> tuple[tuple[int, int], ...]:
    """Comparators ``(i, j)``, ``i < j``, of Batcher's odd-even merge sort for ``n`` inputs
    (16 for ``n = 7``): applying ``x_i, x_j = min, max`` in order sorts any ``n`` values."""
    pairs, p = [], 1
    while p < n:
        k = p
        while k >= 1:
            for j in range(k % p, n - k, 2 * k):
                for i in range(min(k, n - j - k)):
                    if (i + j) // (2 * p) == (i + j + k) // (2 * p):
                        pairs.append((i + j, i + j + k))
            k //= 2
        p *= 2
    return tuple(pairs)


def _sort_slices_(x: Tensor) -> list[Tensor]:
    """The slices ``x[0], ..., x[n-1]`` sorted elementwise along dim 0 (values only); ``x`` is
    used as scratch space and left in an unspecified order.

    A loop over the fixed comparators of :func:`sorting_network` (not over envs or rows),
    in place; for tiny batches one ``torch.sort`` is cheaper. Both give the same values."""
    if x[0].numel() < _NETWORK_MIN_SLICE:
        return list(x.sort(dim=0).values.unbind(0))
    w, spare = list(x.unbind(0)), torch.empty_like(x[0])
    for i, j in sorting_network(len(w)):
        torch.minimum(w[i], w[j], out=spare)
        torch.maximum(w[i], w[j], out=w[j])
        w[i], spare = spare, w[i]
    return w


def coverage_areas(
    center_xy: Tensor, radius_m: Tensor, active: Tensor, *, map_size_m: float, rows: int, intersection: bool = True
) -> tuple[Tensor, Tensor, Tensor | None]:
    """Areas in m^2 of each disk, of their union and of their intersection, clipped to the map.

    ``center_xy [..., J, 2]`` metres, ``radius_m [..., J]`` metres, ``active [..., J]`` bool;
    inactive disks are empty. Returns ``(each [..., J], union [...], intersection [...])``
    in the dtype of ``center_xy``; the intersection of no active disk is 0. With
    ``intersection=False`` the third value is ``None`` and is not computed.
    """
    dy = map_size_m / rows
    y = (torch.arange(rows, device=center_xy.device, dtype=center_xy.dtype) + 0.5) * dy  # [R] row centre lines
    # UAV axis first, rows last: every per-disk slice below is one contiguous block
    cx = center_xy[..., 0].movedim(-1, 0).unsqueeze(-1)  # [J, ..., 1]
    off = y - center_xy[..., 1].movedim(-1, 0).unsqueeze(-1)  # [J, ..., R] row minus centre, in y
    r = (radius_m * active).movedim(-1, 0).unsqueeze(-1)  # inactive disks get radius 0
    # half chord, exactly 0 off the disk: floored at 2^-100 and shifted back by its exact root,
    # because sqrt of exact zeros takes a slow path on some CPUs (about 20x here)
    half = torch.addcmul(r.square(), off, off, value=-1.0).clamp_min_(2.0**-100).sqrt_().sub_(2.0**-50)
    ends = half.new_empty((half.shape[0], 2, *half.shape[1:]))  # [J, lo|hi, ..., R], one block per disk
    lo = torch.clamp(cx - half, 0.0, map_size_m, out=ends[:, 0])
    hi = torch.clamp(cx + half, 0.0, map_size_m, out=ends[:, 1])
    each = (hi - lo).sum(-1).movedim(0, -1) * dy  # [..., J]
    inter = None
    if intersection:  # per row: inactive disks are neutral (pushed past the map on both sides)
        shift = (~active).movedim(-1, 0).unsqueeze(-1) * (2.0 * map_size_m + 1.0)
        row_inter = ((hi + shift).amin(0) - (lo - shift).amax(0)).clamp_min_(0.0)
        inter = row_inter.sum(-1) * dy * active.any(-1)
    s = _sort_slices_(ends)  # J slices [2, ..., R]: s[k][0] = l_(k), s[k][1] = h_(k)
    row_union, gap = s[0][1] - s[0][0], torch.empty_like(s[0][0])
    for k in range(1, len(s)):
        torch.maximum(s[k][0], s[k - 1][1], out=gap)
        row_union += torch.sub(s[k][1], gap, out=gap)
    union = row_union.sum(-1) * dy
    return each, union, inter
def overlap_ratio(each: Tensor, union: Tensor, intersection: Tensor | None, *, mode: str = "union_ratio") -> Tensor:
    """Overlap ``omega`` from :func:`coverage_areas`; batch shape ``[...]`` in, ``[...]`` out.

    ``union_ratio`` (default): ``1 - |union| / sum_j |S_j|``, 0 with no overlap or no disk.
    ``paper_printed`` (docs/model.md [D-9]): ``1 - |intersection| / |union|``, 0 with no disk; it needs
    the intersection (``coverage_areas(..., intersection=True)``).
    """
    total = each.sum(-1)
    if mode == "union_ratio":
        return torch.where(total > 0, 1.0 - union / total.clamp_min(1e-9), 0.0).clamp_min(0.0)
    if mode == "paper_printed":
        if intersection is None:
            raise ValueError("overlap 'paper_printed' needs the intersection area: call coverage_areas(..., intersection=True)")
        return torch.where(union > 0, 1.0 - intersection / union.clamp_min(1e-9), 0.0)
    raise ValueError(f"overlap must be 'union_ratio' or 'paper_printed', got {mode!r}")
