"""Rotary-wing propulsion power (Zeng, Xu & Zhang 2019; docs/model.md §2.3)."""
from __future__ import annotations

import math


def rotary_wing_power(
    speed_mps: float,
    *,
    profile_drag_coef: float,
    air_density: float,
    rotor_solidity: float,
    rotor_disc_area_m2: float,
    blade_angular_velocity: float,
    rotor_radius_m: float,
    induced_power_factor: float,
    weight_n: float,
    tip_speed_mps: float,
    hover_induced_velocity_mps: float,
    fuselage_drag_ratio: float,
    blade_profile: str = "zeng2019",
) -> float:
    """Propulsion power in watts of a rotary-wing UAV flying level at ``speed_mps``.

    ``P(v) = P_o (1 + 3 v^2 / U_tip^2) + P_i (sqrt(1 + v^4 / (4 v0^4)) - v^2 / (2 v0^2))^(1/2)
    + 1/2 d0 rho s A v^3`` with ``P_o = delta / 8 rho s A Omega^3 R^3`` and
    ``P_i = (1 + k) W^(3/2) / sqrt(2 rho A)``; ``speed_mps = 0`` gives hovering, ``P_o + P_i``.
    ``blade_profile="paper_printed"`` uses the paper's ``3 v^2 / U_tip`` (docs/model.md [D-4]).

    Scalar in, scalar out: the world only needs the hover and the move power, which the
    environment evaluates once at construction.
    """
    if blade_profile not in ("zeng2019", "paper_printed"):
        raise ValueError(f"blade_profile must be 'zeng2019' or 'paper_printed', got {blade_profile!r}")
    v = float(speed_mps)
    rho, s, area = air_density, rotor_solidity, rotor_disc_area_m2
    p_o = profile_drag_coef / 8.0 * rho * s * area * blade_angular_velocity**3 * rotor_radius_m**3
    p_i = (1.0 + induced_power_factor) * weight_n**1.5 / math.sqrt(2.0 * rho * area)
    tip = tip_speed_mps**2 if blade_profile == "zeng2019" else tip_speed_mps
    v0 = hover_induced_velocity_mps
    blade = p_o * (1.0 + 3.0 * v**2 / tip)
    induced = p_i * math.sqrt(math.sqrt(1.0 + v**4 / (4.0 * v0**4)) - v**2 / (2.0 * v0**2))
    parasite = 0.5 * fuselage_drag_ratio * rho * s * area * v**3
    return blade + induced + parasite
