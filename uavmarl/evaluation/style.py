"""What the figures share: a legend beside its axes, never over the data, that lists every series
drawn in them (:func:`legend_beside`); colours that stay distinct for colour-blind readers
(:data:`PALETTE`, :func:`confusable`); and :func:`figure_problems`, what the figure tests check."""
from __future__ import annotations

import numpy as np
from matplotlib.colors import to_hex, to_rgb


def legend_beside(ax, *, fontsize: int = 8, **kwargs):
    """The legend of every labelled series of ``ax``, to the right of its axes (outside the data);
    none when nothing is labelled. Draw the figure with ``layout="constrained"`` to make room."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=fontsize, **kwargs)


def figure_problems(fig) -> list[str]:
    """What is wrong with ``fig``: a labelled series of an axes that no legend of the figure lists
    (panels that share their series may share one legend), a legend that overlaps any axes' data
    area, or two labelled series of one axes in colours :func:`confusable`. Empty: nothing."""
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    shown = {t.get_text() for legend in legends for t in legend.get_texts()}
    out = []
    for i, ax in enumerate(fig.axes):
        handles, labels = ax.get_legend_handles_labels()
        missing = set(labels) - shown
        if missing:
            out.append(f"axes {i}: {sorted(missing)} drawn but in no legend")
        if any(legend.get_window_extent().overlaps(ax.get_window_extent()) for legend in legends):
            out.append(f"axes {i}: a legend covers the data area")
        out += [f"axes {i}: colours {pair}" for pair in confusable(c for c in map(_colour, handles) if c is not None)]
    return out


def _colour(handle) -> str | None:
    """The colour of a legend handle (a line, a patch, a bar or errorbar container), as ``#rrggbb``."""
    artist = handle[0] if isinstance(handle, tuple | list) and len(handle) else handle  # a container's first artist
    for get in ("get_color", "get_facecolor", "get_edgecolor"):
        if hasattr(artist, get):
            value = getattr(artist, get)()
            if hasattr(value, "ndim") and value.ndim == 2:  # a collection's colours: its first, if any
                if not len(value):
                    return None
                value = value[0]
            return to_hex(value)
    return None


# colour-blind safe colours: Okabe & Ito (2008), then Paul Tol's "muted" scheme; a method's colour is one of them
PALETTE = ("#D55E00", "#0072B2", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000", "#F0E442",
           "#332288", "#88CCEE", "#44AA99", "#117733", "#999933", "#DDCC77", "#CC6677", "#882255", "#AA4499", "#999999")
# Machado, Oliveira & Fernandes (2009), severity 1: linear RGB as seen with each dichromacy
DICHROMACY = {
    "protanopia": ((0.152286, 1.052583, -0.204868), (0.114503, 0.786281, 0.099216), (-0.003882, -0.048116, 1.051998)),
    "deuteranopia": ((0.367322, 0.860646, -0.227968), (0.280085, 0.672501, 0.047413), (-0.011820, 0.042940, 0.968881)),
    "tritanopia": ((1.255528, -0.076749, -0.178779), (-0.078411, 0.930809, 0.147602), (0.004733, 0.691367, 0.303900)),
}
MIN_DELTA_E = 8.0  # CIELAB ΔE*76 below which two series' colours count as confusable


def _lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65) of linear-RGB rows ``(n, 3)`` in [0, 1]: ``(n, 3)``."""
    xyz = np.clip(rgb, 0, 1) @ np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                                          [0.0193, 0.1192, 0.9505]]).T / np.array([0.9505, 1.0, 1.089])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[:, 1] - 16, 500 * (f[:, 0] - f[:, 1]), 200 * (f[:, 1] - f[:, 2])], axis=1)


def confusable(colours) -> list[str]:
    """Pairs of ``colours`` (matplotlib colour specs) closer than :data:`MIN_DELTA_E` for normal
    vision or any of :data:`DICHROMACY`, as ``"a ~ b (vision, ΔE)"``; empty: all distinct."""
    names = list(dict.fromkeys(colours))
    if len(names) < 2:
        return []
    srgb = np.array([to_rgb(c) for c in names])
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    out = []
    for vision, matrix in {"normal": np.eye(3), **DICHROMACY}.items():
        lab = _lab(linear @ np.array(matrix).T)
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                d = float(np.linalg.norm(lab[i] - lab[j]))
                if d < MIN_DELTA_E:
                    out.append(f"{names[i]} ~ {names[j]} ({vision}, ΔE {d:.1f})")
    return out
