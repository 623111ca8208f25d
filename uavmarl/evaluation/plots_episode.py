"""Figures of greedy evaluation episodes (paper Section V): residual energy, the map at
t = 0, 5, ..., the agents' altitude, per-agent return and QoS, UEs served per step, and an
animated GIF of one episode.

Every figure is a PNG written with matplotlib's Agg canvas (no display, no pyplot state) at
``DPI`` dots per inch, of a fixed pixel size: ``figsize * DPI`` (see the ``*_SIZE`` constants
and :func:`map_grid_size`). Distances are metres, energy is the battery fraction shown in %.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from uavmarl.envs.render import FRAME_SIZE, GIF_DPI, UE_BY_NONAGENT, agent_colour, draw_map, map_legend_handles
from uavmarl.evaluation.stats import columns_ci95
from uavmarl.evaluation.style import legend_beside
from uavmarl.schema import EnvConfig

DPI = 100
ENERGY_SIZE = (7.0, 4.5)  # inches: 700 x 450 px
ALTITUDE_SIZE = (7.0, 4.0)  # 700 x 400 px
PER_AGENT_SIZE = (10.0, 4.0)  # 1000 x 400 px
SERVED_SIZE = (7.0, 4.5)  # 700 x 450 px
MAP_PANEL_IN, MAP_LEGEND_IN, MAP_COLS, MAP_MIN_WIDTH_IN = 3.3, 0.8, 5, 9.9



def _figure(size: tuple[float, float], dpi: int = DPI, layout: str | None = "constrained") -> Figure:
    fig = Figure(figsize=size, dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: Path) -> Path:
    """``fig`` as a PNG at ``path`` (folders made), ``figsize * fig.dpi`` pixels."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=fig.dpi, format="png")  # no bbox_inches="tight": the pixel size stays figsize * dpi
    return path


def agent_label(m: int, leader: int | None = None) -> str:
    """``b1..bM`` as in the paper; the Proposed leader (agent M-1) is marked."""
    return f"b{m + 1}" + (" (leader)" if leader == m else "")


def map_grid_times(T: int) -> list[int]:
    """The states shown in the map grid and Table IV: ``t = 0, 5, ...`` up to ``T``."""
    return list(range(0, T + 1, 5))


def map_grid_size(n_panels: int) -> tuple[float, float]:
    """Inches of the map grid with ``n_panels`` maps (``MAP_COLS`` per row, a legend strip below;
    at least ``MAP_MIN_WIDTH_IN`` wide so that the legend fits)."""
    cols = min(n_panels, MAP_COLS)
    rows = math.ceil(n_panels / cols)
    return max(MAP_PANEL_IN * cols, MAP_MIN_WIDTH_IN), MAP_PANEL_IN * rows + MAP_LEGEND_IN


# ----------------------------------------------------------------------------- curves


def plot_energy(trained: np.ndarray, untrained: np.ndarray | None, path: Path, *, title: str,
                trained_label: str = "trained (greedy)") -> Path:
    """Agents' mean residual energy over an episode, mean ± 95 % CI band over runs (seeds).

    ``trained``/``untrained``: ``[runs, T+1]`` battery fractions at ``t = 0..T``, each row a run's
    mean over its episodes."""
    fig = _figure(ENERGY_SIZE)
    ax = fig.add_subplot()
    for curves, label, style in ((trained, trained_label, "-"), (untrained, "untrained (initial network)", "--")):
        if curves is None:
            continue
        mean, half = columns_ci95(curves)
        t = np.arange(len(mean))
        line, = ax.plot(t, 100 * mean, style, lw=2, label=f"{label}: final {100 * mean[-1]:.1f} %, mean {100 * mean[1:].mean():.1f} %")
        ax.fill_between(t, 100 * (mean - half), 100 * (mean + half), color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel("time step t")
    ax.set_ylabel("residual energy [% of battery]")
    ax.set_ylim(0, 102)
    ax.set_xlim(0, trained.shape[1] - 1)
    ax.grid(alpha=0.3)
    legend_beside(ax, fontsize=9, title=f"mean ± 95 % CI over {trained.shape[0]} run(s)", title_fontsize=9)
    ax.set_title(title)
    return save_png(fig, path)


def plot_altitude(rec: dict, n_agents: int, path: Path, *, title: str, levels: Sequence[float], leader: int | None = None) -> Path:
    """Agents' altitude over one episode (step on x, metres on y, one line per agent); dotted
    verticals where a non-agent fails, crosses where an agent's battery runs out."""
    z = rec["uav_pos"][:, :n_agents, 2]  # [T+1, M]
    t = np.arange(z.shape[0])
    fig = _figure(ALTITUDE_SIZE)
    ax = fig.add_subplot()
    span = (max(levels) - min(levels)) or 1.0
    for m in range(n_agents):  # small vertical offsets keep coinciding lines visible
        off = (m - (n_agents - 1) / 2) * 0.012 * span
        ax.plot(t, z[:, m] + off, "-o", ms=3, lw=1.5, color=agent_colour(m), label=agent_label(m, leader))
        dead = np.flatnonzero(rec["energy"][:, m] <= 0)
        if dead.size:
            ax.plot(t[dead[0]], z[dead[0], m] + off, "x", ms=10, mew=2, color="black")
    active = rec["uav_active"][:, n_agents:]
    for k in range(active.shape[1]):
        failed = np.flatnonzero(~active[:, k])
        if failed.size:
            ax.axvline(t[failed[0]], ls=":", color="gray", lw=1.2)
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls=":", color="gray", label="a non-agent fails"),
                Line2D([], [], ls="", marker="x", mew=2, color="black", label="battery empty")]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_yticks(list(levels))
    ax.set_ylim(min(levels) - 0.15 * span, max(levels) + 0.15 * span)
    ax.set_xlim(0, t[-1])
    ax.set_xlabel("time step t")
    ax.set_ylabel("altitude [m]")
    ax.grid(alpha=0.3)
    ax.set_title(title)
    return save_png(fig, path)


def plot_per_agent(returns: Sequence[tuple[float, float]], qos: Sequence[tuple[float, float]], path: Path, *,
                   title: str, leader: int | None = None) -> Path:
    """Bars of each agent's episode return and served QoS (summed over the episode), mean with
    95 % CI error bars."""
    fig = _figure(PER_AGENT_SIZE)
    axes = fig.subplots(1, 2)
    labels = [agent_label(m, leader) for m in range(len(returns))]
    colours = [agent_colour(m) for m in range(len(returns))]
    for ax, values, name in ((axes[0], returns, "episode return"), (axes[1], qos, "served QoS per episode (sum over steps)")):
        mean = [v[0] for v in values]
        half = [0.0 if math.isnan(v[1]) else v[1] for v in values]
        ax.bar(labels, mean, yerr=half, capsize=5, color=colours, alpha=0.85)
        ax.set_ylabel(name)
        ax.set_xlabel("agent UAV-BS")
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_title("return per agent (mean ± 95 % CI)")
    axes[1].set_title("QoS per agent (mean ± 95 % CI)")
    fig.suptitle(title)
    return save_png(fig, path)


def plot_served(per_agent: np.ndarray, nonagents: np.ndarray, path: Path, *, title: str, leader: int | None = None) -> Path:
    """UEs served at each state ``t = 0..T`` (mean over runs), stacked: each agent, then
    the non-agents ("remain" in the paper). ``per_agent [T+1, M]``, ``nonagents [T+1]``."""
    t = np.arange(per_agent.shape[0])
    M = per_agent.shape[1]
    fig = _figure(SERVED_SIZE)
    ax = fig.add_subplot()
    ax.stackplot(t, *per_agent.T, nonagents, colors=[agent_colour(m) for m in range(M)] + [UE_BY_NONAGENT], alpha=0.8,
                 labels=[agent_label(m, leader) for m in range(M)] + ["non-agents"])
    ax.set_xlabel("time step t")
    ax.set_ylabel("UEs served (mean over runs)")
    ax.set_xlim(0, t[-1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_title(title)
    return save_png(fig, path)


# ----------------------------------------------------------------------------- maps


def plot_map_grid(rec: dict, env: EnvConfig, n_agents: int, path: Path, *, title: str, leader: int | None = None) -> Path:
    """The map at ``t = 0, 5, ...`` up to ``T`` (paper: agent movement figure), one panel each."""
    T = rec["uav_pos"].shape[0] - 1
    times = map_grid_times(T)
    fig = _figure(map_grid_size(len(times)))
    cols = min(len(times), MAP_COLS)
    rows = math.ceil(len(times) / cols)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax, t in zip(axes, times):
        draw_map(ax, rec, t, env, n_agents, leader=leader)
    for ax in axes[len(times):]:
        ax.set_axis_off()
    for ax in axes[:len(times)]:
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
    fig.legend(handles=map_legend_handles(), loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle(title)
    return save_png(fig, path)


def animate_episode(rec: dict, env: EnvConfig, n_agents: int, path: Path, *, title: str, fps: float = 3.0,
                    leader: int | None = None) -> np.ndarray:
    """One episode as an animated GIF (``matplotlib.animation.PillowWriter``), one frame per
    state ``t = 0..T``; returns the frames as ``uint8 [T+1, H, W, 3]`` (H = W = 480 px)."""
    T = rec["uav_pos"].shape[0] - 1
    fig = _figure(FRAME_SIZE, dpi=GIF_DPI, layout=None)  # a fixed layout: no re-layout per frame
    fig.subplots_adjust(left=0.13, right=0.96, bottom=0.1, top=0.88)
    ax = fig.add_subplot()
    frames = []
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=GIF_DPI):
        for t in range(T + 1):
            ax.clear()
            draw_map(ax, rec, t, env, n_agents, leader=leader, small=False)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            fig.suptitle(title, fontsize=10)
            writer.grab_frame()  # savefig at the figure's own dpi: the Agg canvas now holds this frame
            frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    return np.stack(frames)
