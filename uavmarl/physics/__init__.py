"""Pure batched physics of the multi-UAV 60 GHz access world (docs/model.md §2.3-2.8).

Every function takes and returns tensors with any leading batch dims and does no I/O,
no randomness and no Python loop over envs, UAVs or UEs.
"""
from uavmarl.physics.channel import (
    antenna_gain_linear,
    mcs_rate_mbps,
    noise_dbm,
    off_boresight_deg,
    pathgain_linear,
    shannon_rate_mbps,
    sinr_mw,
)
from uavmarl.physics.coverage import associate, associate_mw, circle_xy_m, coverage_radius_m, tan_half_beam
from uavmarl.physics.energy import rotary_wing_power
from uavmarl.physics.overlap import coverage_areas, overlap_ratio
from uavmarl.physics.qos import qos

__all__ = [
    "rotary_wing_power",
    "antenna_gain_linear",
    "mcs_rate_mbps",
    "noise_dbm",
    "off_boresight_deg",
    "pathgain_linear",
    "shannon_rate_mbps",
    "sinr_mw",
    "associate",
    "associate_mw",
    "coverage_radius_m",
    "circle_xy_m",
    "tan_half_beam",
    "qos",
    "coverage_areas",
    "overlap_ratio",
]
