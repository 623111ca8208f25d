"""What the benchmarks (``scripts/bench.py env``, ``scripts/bench.py train``, ...) share:
the machine line of a doc section, the command that made it, the section written in place between
its markers, and a child Python process run with another checkout first on the path, so that a
before/after pair is measured side by side in one run. Standard library only, and torch's
versions when asked for."""
from __future__ import annotations

import argparse
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what ``platform`` knows."""
    path = Path("/proc/cpuinfo")
    for line in path.read_text().splitlines() if path.exists() else []:
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown CPU"


def machine() -> str:
    """``CPU, cores; torch, torchrl and tensordict versions; Python version``."""
    import tensordict
    import torch
    import torchrl

    return (f"{cpu_name()}, {os.cpu_count()} cores; torch {torch.__version__}, torchrl {torchrl.__version__}, "
            f"tensordict {tensordict.__version__}; Python {platform.python_version()}")


def command(name: str, argv: list[str]) -> str:
    """The command line ``python scripts/bench.py NAME ARGV`` that ran benchmark ``name``, quoted for a shell."""
    return " ".join(["python", "scripts/bench.py", name, shlex.join(argv)]).strip()


def write_section(path: Path, start: str, end: str, section: str) -> None:
    """Put ``section`` (which begins with ``start`` and ends with ``end``) in place of the text between
    those markers in ``path``, or at its end when they are not there yet."""
    text = path.read_text() if path.exists() else "# Benchmarks\n"
    if start in text and end in text:
        text = text[: text.index(start)] + section + text[text.index(end) + len(end):]
    else:
        text = text.rstrip() + "\n\n" + section + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def child_env(tree: Path | None) -> dict[str, str]:
    """This process's environment with ``tree``'s ``uavmarl`` first on the Python path (``None``: as is)."""
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(Path(tree).resolve()), *filter(None, [env.get("PYTHONPATH")])])
    return env


def start_python(args: list[str], tree: Path | None = None) -> subprocess.Popen:
    """``python ARGS`` in a fresh process (in ``tree``, with its ``uavmarl`` first), output captured."""
    return subprocess.Popen([sys.executable, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_env(tree), cwd=tree)


def result_of(proc: subprocess.Popen, what: str, marker: str = "RESULT ") -> str:
    """The last stdout line of ``proc`` that starts with ``marker``, without it, once it has ended;
    ``RuntimeError`` with the end of its stderr when it failed or printed none."""
    out, err = proc.communicate()
    lines = [ln for ln in out.splitlines() if ln.startswith(marker)]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"benchmark of {what} failed (exit status {proc.returncode}):\n{err[-3000:]}")
    return lines[-1][len(marker):]


def timing_args(argv: list[str], description: str, methods: list[str], *, out: Path, methods_help: str,
                steps_help: str) -> argparse.Namespace:
    """The options of a benchmark that times steps of methods in rounds (``critics``, ``precision``):
    ``--methods``, ``--updates`` timed steps per round after ``--warmup``, ``--rounds``, ``--threads``,
    ``--out``; checked."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--methods", nargs="+", default=methods, help=methods_help)
    p.add_argument("--updates", type=int, default=20, help=steps_help)
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", type=Path, default=out)
    args = p.parse_args(argv)
    if min(args.updates, args.rounds) < 1 or args.warmup < 0:
        p.error("--updates and --rounds must be at least 1, --warmup at least 0")
    return args
