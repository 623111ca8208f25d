"""The figures of docs/results.md (uavmarl.evaluation.doc_figures): each committed figure is current
(the points beside it are those of results/ today), and the headline's points are the seeds' means."""
from __future__ import annotations

import pandas as pd
import pytest
from repo import REPO

from uavmarl.evaluation import doc_figures, tables
from uavmarl.evaluation.views import per_run


@pytest.mark.parametrize("name", list(doc_figures.DOC_FIGURES))
def test_each_committed_figure_is_drawn_from_the_results_of_today(name):
    read, points, _, patterns = doc_figures.DOC_FIGURES[name]
    drawn = REPO / "docs" / "figures" / f"{name}.csv"
    assert drawn.exists() and drawn.with_suffix(".png").exists(), f"python scripts/results.py figures {name}"
    now = points(read(doc_figures.folders(REPO / "results", patterns)))
    pd.testing.assert_frame_equal(pd.read_csv(drawn), now, check_exact=False, rtol=1e-5, check_dtype=False)


def test_the_headline_bars_are_the_means_over_seeds_and_the_agents_sum_to_the_team():
    df = tables.load(REPO / "results" / "headline_paper_pomdp")
    points = doc_figures.headline_points(df).set_index(["panel", "env", "series", "x"])
    seeds = per_run(df)
    proposed = seeds[(seeds["env"] == "pomdp") & (seeds["method"] == "proposed")]
    assert points.loc[("return", "pomdp", "proposed", "team"), "mean"] == pytest.approx(proposed["return"].mean())
    assert points.loc[("return", "pomdp", "proposed", "team"), "seeds"] == len(proposed) == 5
    agents = points.loc["agent"].loc["pomdp"].loc["proposed"]["mean"]
    assert list(agents.index) == ["b1", "b2", "b3", "b4"] and agents.sum() == pytest.approx(proposed["return"].mean(), rel=1e-4)
    assert ("agent", "pomdp", "random", "b1") not in points.index  # references are lines of the team panel only


def test_an_unknown_figure_or_a_missing_folder_is_named(tmp_path):
    with pytest.raises(ValueError, match="no doc figure 'bars'; one of observability_map, heard_map, headline_paper, budget_quick"):
        doc_figures.draw(REPO / "results", tmp_path, ["bars"])
    with pytest.raises(FileNotFoundError, match="map_quick_"):
        doc_figures.draw(tmp_path, tmp_path, ["observability_map"])


def drawn(name: str):
    """The Figure object of doc figure ``name``, drawn from results/ of today."""
    from uavmarl.evaluation import budget, observability

    read, points, _, patterns = doc_figures.DOC_FIGURES[name]
    data = read(doc_figures.folders(REPO / "results", patterns))
    if name == "headline_paper":
        return doc_figures.draw_headline(points(data), per_run(data))
    return (budget if name == "budget_quick" else observability).draw_figure(points(data))


@pytest.mark.parametrize("name", list(doc_figures.DOC_FIGURES))
def test_each_figures_legends_list_every_series_drawn_and_cover_no_data(name):
    from uavmarl.evaluation.style import figure_problems

    fig = drawn(name)
    assert figure_problems(fig) == []
    series = {label for ax in fig.axes for label in ax.get_legend_handles_labels()[1]}
    assert len(series) >= 4


def test_the_headline_legend_names_the_methods_of_one_world_only():
    """Comp1 and CTDE-DNN have bars in the POMDP alone: they are in the legend all the same."""
    labels = drawn("headline_paper").axes[0].get_legend_handles_labels()[1]
    assert {"Comp1", "CTDE-DNN", "Proposed", "Comp2"} <= set(labels)


def test_a_legend_over_the_data_or_missing_a_series_is_a_problem():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from uavmarl.evaluation.style import figure_problems, legend_beside

    fig = Figure(layout="constrained")
    FigureCanvasAgg(fig)
    inside, beside = fig.subplots(1, 2)
    for ax, names in ((inside, "ab"), (beside, "cd")):
        ax.plot([0, 1], [0, 1], label=names[0])
        ax.plot([0, 1], [1, 0], label=names[1])
    inside.legend([inside.lines[0]], ["a"], loc="center")  # over the data, and without "b"
    legend_beside(beside)
    assert figure_problems(fig) == ["axes 0: ['b'] drawn but in no legend", "axes 0: a legend covers the data area"]


def test_series_in_colours_a_colour_blind_reader_confuses_are_a_problem():
    """Tol's rose-pink and teal are far apart for normal vision and close for a deuteranope; a bar's
    colour counts as a line's; one colour given twice is one colour; Okabe-Ito's first four are apart."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from uavmarl.evaluation.style import PALETTE, confusable, figure_problems, legend_beside

    said = confusable(["#CC79A7", "#44AA99"])
    assert len(said) == 1 and said[0].startswith("#CC79A7 ~ #44AA99 (deuteranopia, ΔE ")
    assert confusable(["#0072B2", "#0072B2"]) == [] and confusable(PALETTE[:4]) == []
    fig = Figure(layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot([0, 1], [0, 1], color="#44AA99", label="teal")
    ax.bar([0.5], [0.5], color="#999999", label="grey")
    legend_beside(ax)
    assert [p.split(" (")[0] for p in figure_problems(fig)] == ["axes 0: colours #44aa99 ~ #999999"] * 2
    assert len(PALETTE) == len(set(PALETTE))
