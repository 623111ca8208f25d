"""What the figures share: a legend beside its axes, never over the data, that lists every series
drawn in them (:func:`legend_beside`), and :func:`legend_problems`, what the figure tests check."""
from __future__ import annotations


def legend_beside(ax, *, fontsize: int = 8):
    """The legend of every labelled series of ``ax``, to the right of its axes (outside the data);
    none when nothing is labelled. Draw the figure with ``layout="constrained"`` to make room."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=fontsize)


def legend_problems(fig) -> list[str]:
    """What is wrong with ``fig``'s legends: an axes whose labelled series are not all in its
    legend, or a legend that overlaps its axes' data area. Empty: nothing."""
    fig.canvas.draw()
    out = []
    for i, ax in enumerate(fig.axes):
        labels = set(ax.get_legend_handles_labels()[1])
        legend = ax.get_legend()
        shown = {t.get_text() for t in legend.get_texts()} if legend is not None else set()
        if labels - shown:
            out.append(f"axes {i}: {sorted(labels - shown)} drawn but not in its legend")
        if legend is not None and legend.get_window_extent().overlaps(ax.get_window_extent()):
            out.append(f"axes {i}: the legend covers the data area")
    return out
