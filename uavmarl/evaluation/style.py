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
    """What is wrong with ``fig``'s legends: a labelled series of an axes that no legend of the
    figure lists (panels that share their series may share one legend), or a legend that overlaps
    any axes' data area. Empty: nothing."""
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    shown = {t.get_text() for legend in legends for t in legend.get_texts()}
    out = []
    for i, ax in enumerate(fig.axes):
        missing = set(ax.get_legend_handles_labels()[1]) - shown
        if missing:
            out.append(f"axes {i}: {sorted(missing)} drawn but in no legend")
        if any(legend.get_window_extent().overlaps(ax.get_window_extent()) for legend in legends):
            out.append(f"axes {i}: a legend covers the data area")
    return out
