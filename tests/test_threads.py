"""``trainer.num_threads: auto``: usable cores / parallel runs, 1 when the load says the cores are taken."""
from __future__ import annotations

import os
import warnings

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import OmegaConf, open_dict
from repo import REPO

import uavmarl.training.threads as threads
from uavmarl.training.config import validate_train_config
from uavmarl.training.threads import cores_taken, launcher_jobs, resolve_num_threads


@pytest.fixture
def machine(monkeypatch):
    """``machine(cores, load)`` fakes the CPU affinity and the 1-minute load average."""
    monkeypatch.setattr(threads, "_warned", False)

    def set_machine(cores: int, load: float):
        monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(cores)), raising=False)
        monkeypatch.setattr(os, "getloadavg", lambda: (load, load, load))

    return set_machine


def resolve_quietly(*args, **kwargs) -> int:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails the caller
        return resolve_num_threads(*args, **kwargs)


@pytest.mark.parametrize("cores,jobs,want", [(2, 1, 2), (2, 2, 1), (2, 3, 1), (1, 1, 1), (16, 1, 16), (16, 2, 8),
                                             (16, 3, 5), (8, 8, 1)])
def test_auto_is_cores_over_parallel_runs(machine, cores, jobs, want):
    machine(cores, load=0.0)
    assert resolve_quietly("auto", jobs=jobs) == want


def test_an_int_is_used_as_given_whatever_the_load(machine):
    machine(2, load=7.0)
    assert resolve_quietly(1) == 1 and resolve_quietly(2) == 2 and resolve_quietly(16) == 16


@pytest.mark.parametrize("bad", [0, -1, 1.5, "two", None, True, "AUTO"])
def test_bad_values_name_the_field(bad):
    with pytest.raises(ValueError, match="trainer.num_threads"):
        resolve_num_threads(bad)


def test_busy_cores_give_one_thread_and_one_warning(machine):
    machine(2, load=1.1)  # one busy process beside us on 2 cores
    with pytest.warns(RuntimeWarning, match="load average 1.10 on 2 usable core"):
        assert resolve_num_threads("auto") == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert resolve_num_threads("auto") == 1  # still 1 thread, no second warning
        machine(2, load=3.0)
        assert resolve_num_threads("auto") == 1


def test_light_load_keeps_all_cores(machine):
    machine(2, load=0.4)
    assert resolve_quietly("auto") == 2
    machine(16, load=7.0)  # 9 of 16 cores free: 16 threads would collide with that load
    with pytest.warns(RuntimeWarning):
        assert resolve_num_threads("auto") == 1


def test_sibling_runs_of_a_sweep_are_expected_load(machine):
    machine(8, load=1.2)  # the other run of a 2-job sweep, plus a little
    assert resolve_quietly("auto", jobs=2) == 4
    machine(8, load=3.0)  # and two more cores' worth of something else
    with pytest.warns(RuntimeWarning, match="2 runs at once"):
        assert resolve_num_threads("auto", jobs=2) == 1


def test_one_thread_per_run_is_never_reduced_or_warned_about(machine):
    machine(2, load=9.0)
    assert resolve_quietly("auto", jobs=2) == 1


def test_cores_taken_boundaries():
    assert not cores_taken(2, cores=2, jobs=1, load=0.5)
    assert cores_taken(2, cores=2, jobs=1, load=0.51)
    assert not cores_taken(4, cores=8, jobs=2, load=1.5)  # 1 sibling + 0.5
    assert cores_taken(4, cores=8, jobs=2, load=1.6)
    assert not cores_taken(2, cores=8, jobs=2, load=4.5)  # 4 of 8 cores used by the sweep, 3.5 by others


def test_no_load_average_keeps_the_division(machine, monkeypatch):
    machine(4, load=0.0)

    def missing():
        raise OSError("no load average")

    monkeypatch.setattr(os, "getloadavg", missing)
    assert resolve_quietly("auto") == 4


@pytest.fixture
def hydra_cfg():
    """Sets the global HydraConfig as a launcher would; ``hydra_cfg(mode, *overrides)``."""
    def set_cfg(mode: RunMode, *overrides: str):
        with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
            cfg = compose("config", overrides=list(overrides), return_hydra_config=True)
        with open_dict(cfg):
            cfg.hydra.mode = mode
        HydraConfig.instance().set_config(cfg)

    yield set_cfg
    HydraConfig.instance().cfg = None


@pytest.mark.parametrize("n_jobs,want", [(2, 2), (3, 3), (-1, 4), (-2, 3), (-9, 1)])
def test_joblib_n_jobs_in_a_multirun(hydra_cfg, machine, n_jobs, want):
    machine(4, load=0.0)
    hydra_cfg(RunMode.MULTIRUN, "hydra/launcher=joblib", f"hydra.launcher.n_jobs={n_jobs}")
    assert launcher_jobs() == want
    assert resolve_quietly("auto") == max(1, 4 // want)


def test_a_single_run_or_the_basic_launcher_is_one_job(hydra_cfg, machine):
    machine(4, load=0.0)
    assert launcher_jobs() == 1  # no Hydra at all
    hydra_cfg(RunMode.RUN, "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    assert launcher_jobs() == 1 and resolve_quietly("auto") == 4
    hydra_cfg(RunMode.MULTIRUN)  # the basic launcher runs one job at a time
    assert launcher_jobs() == 1


def test_the_default_trainer_is_auto_and_validation_names_the_field():
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config")
        assert cfg.trainer.num_threads == "auto"
        validate_train_config(cfg)
        for bad in ("two", "0", "-1", "1.5", "null"):
            with pytest.raises(ValueError, match="trainer.num_threads"):
                validate_train_config(compose("config", overrides=[f"trainer.num_threads={bad}"]))
        validate_train_config(compose("config", overrides=["trainer.num_threads=1"]))
        assert OmegaConf.select(compose("config", overrides=["trainer=paper"]), "trainer.num_threads") == "auto"


def test_training_sets_the_resolved_thread_count(machine, tmp_path, monkeypatch):
    """``train`` with ``auto`` on a (faked) 1-core, then 2-core machine sets torch to 1, then 2 threads."""
    import uavmarl.training.loop as loop

    set_to = []

    def spy(n):  # stop train() right there: only its start is needed
        set_to.append(n)
        raise _Stop

    monkeypatch.setattr(loop.torch, "set_num_threads", spy)
    with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
        cfg = compose("config", overrides=["trainer.progress=false"])
    for cores in (1, 2):
        machine(cores, load=0.0)
        with pytest.raises(_Stop):
            loop.train(cfg, tmp_path / "run")
    assert set_to == [1, 2]


class _Stop(Exception):
    pass
