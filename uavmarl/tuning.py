"""The tuning studies kept in one Optuna storage file (``results/tuning/optuna.db``, a study per
method, made by ``python scripts/train.py -m +hparams=<method> hydra.sweeper.storage=sqlite:///...``):
one Markdown table per study, one row per trial, a view of Optuna's trials frame.

``start`` makes a study whose first trial is the method's shipped config (every searched key at its
default), so that a study's best is never worse on its objective than the defaults it started from.

A trial's value is its objective, ``final/return``: the greedy return on the validation worlds
(``trainer.final_eval_seed``), never the test worlds. The best trial's parameters are what a
frozen config (``configs/experiment/tuned_<method>.yaml``) holds.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import pandas as pd

from uavmarl.evaluation.views import markdown
from uavmarl.studies import storage_url, study_names


def trials(db: Path, only: list[str] | None = None) -> dict[str, pd.DataFrame]:
    """Every study in ``db`` (or those named in ``only``), by name: its finished trials, one row each
    (``number``, ``value``, ``minutes`` from start to end and one column per searched parameter,
    named as its override), in trial order; ``ValueError`` for a name of ``only`` not in ``db``."""
    import optuna  # the [tune] extra; reading runs does not need it

    storage = storage_url(db)
    names = study_names(db, only or ())
    out = {}
    for name in (n for n in names if only is None or n in only):
        done = optuna.load_study(study_name=name, storage=storage).get_trials(
            deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        params = sorted({key for t in done for key in t.params})
        rows = [{"number": t.number, "value": t.value, "minutes": t.duration.total_seconds() / 60, **t.params} for t in done]
        out[name] = pd.DataFrame(rows, columns=["number", "value", "minutes", *params])
    return out


def best_params(db: Path, study: str) -> dict[str, object]:
    """The parameters of ``study``'s best finished trial, by Hydra override name."""
    frame = trials(db, [study])[study]
    return frame.drop(columns=["number", "value", "minutes"]).loc[frame["value"].idxmax()].to_dict()


def start(db: Path, method: str, hparams: str | None = None) -> dict[str, object]:
    """Create the study ``method`` (maximised) in ``db`` with one trial enqueued: the defaults of
    ``configs/method/<method>.yaml`` for every key that ``configs/hparams/<hparams>`` (``method`` by
    default) searches. Returns those values; ``ValueError`` if the study exists."""
    import optuna
    from hydra import compose, initialize_config_dir
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from omegaconf import OmegaConf

    from uavmarl.schema import CONFIG_DIR

    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None):
        cfg = compose("config", overrides=[f"method={method}", f"+hparams={hparams or method}"],
                      return_hydra_config=True)
    name = cfg.hydra.sweeper.study_name
    swept = OverridesParser.create().parse_overrides([f"{k}={v}" for k, v in cfg.hydra.sweeper.params.items()])
    defaults = {o.key_or_group: OmegaConf.select(cfg, o.key_or_group) for o in swept}
    storage = storage_url(db, exists=False)
    Path(db).parent.mkdir(parents=True, exist_ok=True)
    try:
        study = optuna.create_study(study_name=name, storage=storage, direction="maximize")
    except optuna.exceptions.DuplicatedStudyError:
        raise ValueError(f"{db}: a study named {name!r} exists already") from None
    with warnings.catch_warnings():  # enqueue_trial is marked experimental in optuna 2.10
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study.enqueue_trial(defaults)
    return defaults


def _cell(v) -> str:
    if isinstance(v, float):  # a whole number (frames per batch, say) as one, however pandas stored it
        return str(int(v)) if v.is_integer() and abs(v) >= 1 else f"{v:.3g}"
    return str(v)


def render(db: Path, only: list[str] | None = None) -> str:
    """A table per study (:func:`trials`): its trials in order, each with its minutes, the best in
    bold, after a line saying how many; a study without a finished trial gets that line alone."""
    lines = []
    for name, frame in trials(db, only).items():
        if frame.empty:
            lines += [f"#### {name}: no trial finished yet", ""]
            continue
        best = frame["value"].idxmax()
        header = ["trial", "validation return", "minutes", *(c.split(".", 1)[-1] for c in frame.columns[3:])]
        rows = []
        for i, row in frame.iterrows():
            cells = [str(int(row["number"])), f"{row['value']:.1f}", f"{row['minutes']:.1f}", *(_cell(v) for v in row.iloc[3:])]
            rows.append([f"**{c}**" for c in cells] if i == best else cells)
        lines += [f"#### {name}: {len(frame)} trials, best {frame['value'].max():.1f} (trial {int(frame['number'][best])})", "",
                  *markdown(header, rows), ""]
    return "\n".join(lines).rstrip() + "\n"
