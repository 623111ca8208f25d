"""What every section of the report reads: the sweep's runs, their problems, the evaluation and
the learning-curve figures, gathered once by :func:`uavmarl.evaluation.report.write_report`."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from uavmarl.evaluation.curves import Figures
from uavmarl.evaluation.report.format import Paths
from uavmarl.evaluation.results import Evaluation
from uavmarl.evaluation.runs import Run


@dataclass
class Context:
    paths: Paths
    episodes: int  # greedy evaluation episodes per run
    seed: int  # seed of the evaluation worlds and of the bootstrap
    reps: int  # bootstrap resamples
    by_group: dict[str, dict[str, list[Run]]]  # env -> method -> runs (readable ones)
    unreadable: list[tuple[Path, str]]  # run directories that could not be read, and why
    problems: dict[Path, list[str]]  # each readable run's problems, naming the file
    evaluation: Evaluation
    curve_figures: Figures
    curve_notes: list[str] = field(default_factory=list)
    eval_notes: list[str] = field(default_factory=list)

    @property
    def fig_dir(self) -> Path:
        return self.paths.out / "figures"
