"""README's and docs/usage.md's commands as a reader would type them. Every ``python scripts/...``
line of their ``bash`` blocks names a script that exists and parses: a training command's overrides
compose into a config that passes the schema (Hydra's own settings, a study's search space and a
``resume=`` placeholder aside), a ``results.py``, ``bench.py`` or ``run_benchmarl.py`` command is
accepted by its parser, and every ``results/`` folder it names exists. A block marked
``<!-- runnable -->`` is run as written, in a temporary folder."""
from __future__ import annotations

import importlib.util
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from repo import REPO

from uavmarl.training.config import validate_train_config

DOCS = ("README.md", "docs/usage.md")
PLACEHOLDER = re.compile(r"(^|/)([A-Z_]+|X|Y)(/|$)")  # results/X, results/NAME, SWEEP_DIR, RUN_DIR


def commands(doc: str) -> list[str]:
    """The ``python scripts/...`` lines of ``doc``'s bash blocks, continuation lines joined, comments
    cut; usage-syntax lines (``[--option]``, ``...``) left out."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", (REPO / doc).read_text(), re.S):
        for line in re.sub(r"\\\n\s*", " ", block).splitlines():
            line = re.split(r"\s#\s", line)[0].strip()
            cmd = line[line.find("python scripts/"):] if "python scripts/" in line else ""
            if cmd and "[" not in cmd and "..." not in cmd:
                out.append(cmd)
    return out


def script_module(name: str):
    spec = importlib.util.spec_from_file_location(f"doc_{name}", REPO / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def training_overrides(args: list[str]) -> list[str]:
    """The overrides of a ``train.py`` command that configure the run: Hydra's own settings, a study's
    search space, a placeholder resume and the device (a GPU command on this machine) aside; a sweep's first
    value of each list."""
    keep = []
    for a in args:
        if a == "-m" or a.startswith(("hydra", "+hparams", "resume=", "device=")):
            continue
        key, _, value = a.partition("=")
        keep.append(f"{key}={value.split(',')[0]}")
    return keep


CASES = [(doc, cmd) for doc in DOCS for cmd in commands(doc)]


def test_the_docs_hold_the_commands_this_test_reads():
    assert len(commands("README.md")) >= 10 and len(commands("docs/usage.md")) >= 30


@pytest.mark.parametrize("doc,cmd", CASES, ids=[f"{d}:{c[15:60]}" for d, c in CASES])
def test_each_documented_command_names_a_script_and_arguments_that_exist(doc, cmd):
    argv = shlex.split(cmd)
    script = Path(argv[1])
    assert (REPO / script).is_file(), f"{doc}: {cmd}: no {script}"
    args, name = argv[2:], script.stem
    if name in ("train", "rollout"):
        with initialize_config_dir(config_dir=str(REPO / "configs"), version_base=None):
            cfg = compose("config", overrides=training_overrides(args))
        validate_train_config(cfg)
    elif name == "results":
        parsed = script_module("results").parser().parse_args(args)
        for folder in map(str, getattr(parsed, "folders", [])):  # what a view reads (collect writes its own)
            if folder.startswith("results/") and not PLACEHOLDER.search(folder):
                assert any(REPO.glob(folder)), f"{doc}: {cmd}: {folder} names no results folder"
    elif name == "bench":
        assert args[0] in script_module("bench").MODULES, f"{doc}: {cmd}: no benchmark {args[0]!r}"
    elif name == "run_benchmarl":
        script_module("run_benchmarl").parser().parse_args(args)
    elif name == "diagnose":
        assert len(args) == 1


def runnable_blocks(doc: str) -> list[str]:
    return re.findall(r"<!-- runnable -->\n```bash\n(.*?)```", (REPO / doc).read_text(), re.S)


@pytest.mark.slow
@pytest.mark.parametrize("doc", [d for d in DOCS if runnable_blocks(d)])
def test_the_runnable_blocks_run_as_written(doc, tmp_path):
    (tmp_path / "scripts").symlink_to(REPO / "scripts")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    for block in runnable_blocks(doc):
        for line in re.sub(r"\\\n\s*", " ", block).strip().splitlines():
            argv = shlex.split(re.split(r"\s#\s", line)[0])
            proc = subprocess.run([sys.executable, *argv[1:]], cwd=tmp_path, env=env, capture_output=True, text=True,
                                  timeout=600)
            assert proc.returncode == 0, f"{doc}: {line}\n{proc.stderr[-3000:]}"
