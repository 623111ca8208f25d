"""What every section of the report reads: the sweep's runs, their problems, the results table of
the evaluation with its figures, and the learning-curve figures, gathered once by
:func:`uavmarl.evaluation.report.write_report` (``scripts/results.py evaluate`` fills the evaluation's part
alone)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from uavmarl.evaluation import figures
from uavmarl.evaluation.curves import Figures
from uavmarl.evaluation.records import Records
from uavmarl.evaluation.report.format import Paths
from uavmarl.evaluation.runs import Run


@dataclass
class Context:
    paths: Paths
    episodes: int  # greedy evaluation episodes per run
    seed: int  # seed of the evaluation worlds and of the bootstrap
    reps: int  # bootstrap resamples
    records: Records
    figures: figures.Figures = field(default_factory=dict)  # the evaluation's figures
    by_group: dict[str, dict[str, list[Run]]] = field(default_factory=dict)  # env -> method -> runs (readable ones)
    unreadable: list[tuple[Path, str]] = field(default_factory=list)  # run directories that could not be read, and why
    problems: dict[Path, list[str]] = field(default_factory=dict)  # each readable run's problems, naming the file
    curve_figures: Figures = field(default_factory=dict)
    curve_notes: list[str] = field(default_factory=list)
    eval_notes: list[str] = field(default_factory=list)

    @property
    def fig_dir(self) -> Path:
        return self.paths.out / "figures"
