"""The tuning studies kept in one Optuna storage file (``results/tuning/optuna.db``, a study per
method, made by ``python scripts/train.py -m +hparams=<method> hydra.sweeper.storage=sqlite:///...``):
one Markdown table per study, one row per trial, a view of Optuna's trials frame.

A trial's value is its objective, ``final/return``: the greedy return on the validation worlds
(``trainer.final_eval_seed``), never the test worlds. The best trial's parameters are what a
frozen config (``configs/experiment/tuned_<method>.yaml``) holds.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from uavmarl.evaluation.views import markdown


def _storage(db: Path) -> str:
    if not Path(db).is_file():
        raise FileNotFoundError(f"{db}: no such Optuna storage file")
    return f"sqlite:///{Path(db).resolve()}"


def trials(db: Path) -> dict[str, pd.DataFrame]:
    """Every study in ``db``, by name: its finished trials, one row each (``number``, ``value`` and
    one column per searched parameter, named as its Hydra override), in trial order."""
    import optuna  # the [tune] extra; reading runs does not need it

    storage = _storage(db)
    out = {}
    for summary in sorted(optuna.get_all_study_summaries(storage), key=lambda s: s.study_name):
        frame = optuna.load_study(study_name=summary.study_name, storage=storage).trials_dataframe()
        frame = frame[frame["state"] == "COMPLETE"]
        params = {c: c.removeprefix("params_") for c in frame.columns if c.startswith("params_")}
        out[summary.study_name] = frame[["number", "value", *params]].rename(columns=params).reset_index(drop=True)
    return out


def best_params(db: Path, study: str) -> dict[str, object]:
    """The parameters of ``study``'s best finished trial, by Hydra override name."""
    frame = trials(db)[study]
    return frame.drop(columns=["number", "value"]).loc[frame["value"].idxmax()].to_dict()


def _cell(v) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def render(db: Path) -> str:
    """A table per study: its trials in order, the best in bold, after a line saying how many."""
    lines = []
    for name, frame in trials(db).items():
        best = frame["value"].idxmax()
        header = ["trial", "validation return", *(c.split(".", 1)[-1] for c in frame.columns[2:])]
        rows = []
        for i, row in frame.iterrows():
            cells = [str(int(row["number"])), f"{row['value']:.1f}", *(_cell(v) for v in row.iloc[2:])]
            rows.append([f"**{c}**" for c in cells] if i == best else cells)
        lines += [f"#### {name}: {len(frame)} trials, best {frame['value'].max():.1f} (trial {int(frame['number'][best])})", "",
                  *markdown(header, rows), ""]
    return "\n".join(lines).rstrip() + "\n"
