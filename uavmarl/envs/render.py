"""One frame of the world drawn with matplotlib: the map that PettingZoo's ``render()``, the
episode GIF and the report's map grid all show (UEs by who serves them, UAV-BSs with their
coverage disks and paths)."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from uavmarl.envs.metrics import served_by
from uavmarl.physics.coverage import tan_half_beam
from uavmarl.schema import EnvConfig

FRAME_SIZE, GIF_DPI = (6.0, 6.0), 80  # GIF frames: 480 x 480 px
# colour-blind safe (Okabe-Ito and Tol's muted; uavmarl/evaluation/style.py checks them): agents b1..b8, then UEs by who serves them
AGENT_COLOURS = ("#0072B2", "#D55E00", "#CC79A7", "#56B4E9", "#882255", "#332288", "#999933", "#DDCC77")
UE_BY_AGENT, UE_BY_NONAGENT, UE_UNSERVED = "#009E73", "#E69F00", "lightgray"
NONAGENT_COLOUR = "black"


def agent_colour(m: int) -> str:
    return AGENT_COLOURS[m % len(AGENT_COLOURS)]


def draw_map(ax, rec: dict, t: int, env: EnvConfig, n_agents: int, *, leader: int | None = None, small: bool = True) -> None:
    """The world at state ``t`` of one episode on ``ax``: UEs coloured by who serves them,
    agents (coloured triangles, their path so far) and non-agents (black squares) with their
    ground coverage disks ``H tan(θ_W / 2)`` at UE altitude 0; failed non-agents and
    discharged agents as crosses (they cover nothing)."""
    M, size = n_agents, env.map_size_m
    tan = tan_half_beam(env.beamwidth_deg)
    ue, uav, active, serving = rec["ue_pos"][t], rec["uav_pos"][t], rec["uav_active"][t], rec["serving_uav"][t]
    ms = 4 if small else 7
    by_agents, by_nonagents = served_by(serving, M)
    for colour, mask in ((UE_UNSERVED, serving < 0), (UE_BY_NONAGENT, by_nonagents), (UE_BY_AGENT, by_agents)):
        ax.plot(ue[mask, 0], ue[mask, 1], "o", ms=ms, color=colour, mec="dimgray", mew=0.5, ls="")
    for j in range(uav.shape[0]):
        x, y, z = uav[j]
        is_agent = j < M
        colour = agent_colour(j) if is_agent else NONAGENT_COLOUR
        if active[j]:
            ax.add_patch(Circle((x, y), z * tan, fc=colour, ec=colour, alpha=0.10, lw=0))
            ax.add_patch(Circle((x, y), z * tan, fill=False, ec=colour, lw=1.0, ls="-" if is_agent else "--", alpha=0.8))
        if is_agent:
            path = rec["uav_pos"][: t + 1, j]
            ax.plot(path[:, 0], path[:, 1], "-", color=colour, lw=1, alpha=0.6)
            ax.plot(x, y, "^" if active[j] else "x", ms=ms + 4, color=colour if active[j] else "black", mec="black",
                    mew=0.6 if active[j] else 2.0)
            near_top, near_right = y > 0.92 * size, x > 0.92 * size  # keep the label inside the map
            ax.annotate(f"b{j + 1}", (x, y), xytext=(-12 if near_right else 4, -11 if near_top else 4),
                        textcoords="offset points", fontsize=7 if small else 9, color=colour)
        else:
            ax.plot(x, y, "s" if active[j] else "X", ms=ms + 3, color=NONAGENT_COLOUR if active[j] else "dimgray",
                    mfc=NONAGENT_COLOUR if active[j] else "white", mew=1.0)
    ax.set_xlim(0, size)
    ax.set_ylim(0, size)
    ax.set_aspect("equal")
    ticks = np.linspace(0, size, 4)
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.tick_params(labelsize=7 if small else 9)
    ax.set_title(f"t = {t}: {int(by_agents.sum())} UEs by agents, {int(by_nonagents.sum())} by non-agents", fontsize=8 if small else 10)


def map_legend_handles() -> list[Line2D]:
    return [
        Line2D([], [], ls="", marker="o", color=UE_BY_AGENT, mec="dimgray", label="UE served by an agent"),
        Line2D([], [], ls="", marker="o", color=UE_BY_NONAGENT, mec="dimgray", label="UE served by a non-agent"),
        Line2D([], [], ls="", marker="o", color=UE_UNSERVED, mec="dimgray", label="UE not served"),
        Line2D([], [], ls="-", marker="^", color=agent_colour(0), mec="black", label="agent UAV-BS, path and coverage"),
        Line2D([], [], ls="--", marker="s", color=NONAGENT_COLOUR, label="non-agent UAV-BS and coverage"),
        Line2D([], [], ls="", marker="X", color="dimgray", mfc="white", label="failed non-agent"),
        Line2D([], [], ls="", marker="x", mew=2, color="black", label="discharged agent"),
    ]
