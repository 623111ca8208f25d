"""What made a run: the code's git commit (and whether the tree had uncommitted changes), the
versions of the stack, the machine and the command, written once to ``<run_dir>/provenance.yaml``."""
from __future__ import annotations

import datetime
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import yaml

from uavmarl.run_dir import RunDir

PACKAGES = ("torch", "torchrl", "tensordict", "numpy", "hydra-core", "uavmarl")


def _git(*args: str, cwd: Path) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def provenance(source: Path | None = None, packages: tuple[str, ...] = PACKAGES) -> dict:
    """``commit`` (``None`` outside a git checkout), ``dirty`` (uncommitted changes to tracked or
    untracked files, outputs ignored by git aside), ``versions`` of ``packages``, ``python``,
    ``platform``, ``argv`` and ``time`` (UTC, ISO 8601)."""
    source = Path(source) if source is not None else Path(__file__).resolve().parents[1]
    commit = _git("rev-parse", "HEAD", cwd=source)
    status = _git("status", "--porcelain", cwd=source) if commit else None
    versions = {}
    for pkg in packages:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {
        "commit": commit, "dirty": None if status is None else bool(status),
        "versions": versions, "python": platform.python_version(), "platform": platform.platform(),
        "argv": list(sys.argv), "time": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def write_provenance(run_dir: Path, *, resumed: bool = False, packages: tuple[str, ...] = PACKAGES) -> Path:
    """Write :func:`provenance` to ``run_dir/provenance.yaml``; on a resume, append it to the file's
    ``resumes`` list instead, so the first entry stays the one the run started with."""
    path = RunDir(run_dir).provenance
    now = provenance(packages=packages)
    if resumed and path.exists():
        record = yaml.safe_load(path.read_text()) or {}
        record.setdefault("resumes", []).append(now)
    else:
        record = now
    path.write_text(yaml.safe_dump(record, sort_keys=False))
    return path
