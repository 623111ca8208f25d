"""QoS of a served UE as a function of its rate (docs/model.md §2.7)."""
from __future__ import annotations

import torch
from torch import Tensor

VIDEO = 0  # service index of video streaming; 1 gaming, 2 web, 3 voip use the log QoS


def qos(rate_mbps: Tensor, service: Tensor, *, video_slope: float, video_midpoint_mbps: float) -> Tensor:
    """``1 / (1 + exp(-slope (A - mid)))`` for video, ``ln(A + 1)`` for every other service.

    ``rate_mbps``: any shape, Mbps; ``service``: int64, same shape. Returns the same shape.
    """
    video = torch.sigmoid(video_slope * (rate_mbps - video_midpoint_mbps))
    return torch.where(service == VIDEO, video, torch.log1p(rate_mbps))
