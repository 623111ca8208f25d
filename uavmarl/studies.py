"""Where the Optuna studies live: one SQLite storage file (``results/tuning/optuna.db``) holds a
study per method and per BenchMARL algorithm. Kept free of pandas so that the BenchMARL venv, which
does not install it, shares these two helpers with ``uavmarl.tuning``."""
from __future__ import annotations

from pathlib import Path


def storage_url(db: Path, *, exists: bool = True) -> str:
    """The SQLite URL of ``db``; ``FileNotFoundError`` when it must exist and does not."""
    if exists and not Path(db).is_file():
        raise FileNotFoundError(f"{db}: no such Optuna storage file")
    return f"sqlite:///{Path(db).resolve()}"


def study_names(db: Path, wanted: list[str] | tuple[str, ...] = ()) -> list[str]:
    """The names of the studies in ``db``, sorted (none if there is no such file); ``ValueError``
    naming those there when one of ``wanted`` is not among them."""
    import optuna  # the [tune] extra; reading runs does not need it

    names = sorted(s.study_name for s in optuna.get_all_study_summaries(storage_url(db))) if Path(db).is_file() else []
    missing = sorted(set(wanted) - set(names))
    if missing:
        raise ValueError(f"{db}: no study {missing} (studies there: {names})")
    return names
