"""How many torch intra-op threads a run uses: ``trainer.num_threads`` as an int, or ``auto``.

``auto`` is the cores this process may run on (``os.sched_getaffinity``) divided by the runs a
launcher runs at once (the joblib launcher's ``n_jobs`` in a Hydra multirun, else 1), at
least 1. When that is more than 1 and the 1-minute load average says that other work already
holds the cores those threads need, it is 1 thread and a warning (once per process): with two threads on a core
that something else keeps busy, every parallel region waits for the busy core, and a run
becomes several times slower than with one thread (docs/benchmarks.md, "Thread defaults").
"""
from __future__ import annotations

import os
import warnings

from uavmarl.schema.run import AUTO, check_num_threads

# the load average may exceed the cores left for others by this much before they count as taken
LOAD_SLACK = 0.5
_warned = False


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on Linux
        return max(1, os.cpu_count() or 1)


def launcher_jobs() -> int:
    """Runs the Hydra launcher runs at once: joblib's ``n_jobs`` in a multirun, else 1.

    A negative ``n_jobs`` counts like joblib does: ``-1`` all cores, ``-2`` all but one, ...
    """
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        if not HydraConfig.initialized():
            return 1
        hc = HydraConfig.get()
        if hc.mode != RunMode.MULTIRUN:
            return 1
        n_jobs = hc.launcher.get("n_jobs")
    except Exception:  # no Hydra config, or one without a launcher node
        return 1
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0:
        return 1
    return n_jobs if n_jobs > 0 else max(1, usable_cores() + 1 + n_jobs)


def cores_taken(threads: int, cores: int, jobs: int, load: float) -> bool:
    """Whether a load average of ``load`` leaves fewer cores free than ``jobs`` runs of
    ``threads`` threads need. The ``jobs - 1`` sibling runs of a sweep are expected load."""
    others = max(0.0, load - (jobs - 1))
    return others > cores - jobs * threads + LOAD_SLACK


def resolve_num_threads(value: int | str = AUTO, *, jobs: int | None = None) -> int:
    """The torch thread count for ``trainer.num_threads`` (an int >= 1 or ``"auto"``); ``jobs``
    overrides the launcher's runs at once."""
    global _warned
    check_num_threads(value)
    if value != AUTO:
        return value
    cores = usable_cores()
    jobs = launcher_jobs() if jobs is None else max(1, jobs)
    threads = max(1, cores // jobs)
    if threads == 1:
        return 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # no load average on this platform
        return threads
    if cores_taken(threads, cores, jobs, load):
        if not _warned:
            _warned = True
            warnings.warn(f"num_threads auto: 1-minute load average {load:.2f} on {cores} usable core(s)"
                          f"{f' with {jobs} runs at once' if jobs > 1 else ''}: the cores are taken, using 1 torch "
                          "thread (give an int, e.g. trainer.num_threads=2, to override)", RuntimeWarning, stacklevel=2)
        return 1
    return threads
