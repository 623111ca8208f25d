"""The repository's root, for the tests that run its scripts or read its files, and its scripts as
modules, whose ``main(argv)`` a test calls in its own process (no interpreter start-up)."""
import functools
import importlib.util
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[1]


@functools.cache
def script(name: str):
    """``scripts/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(f"script_{name}", REPO / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_script(name: str, *argv: str) -> int:
    """``scripts/<name>.py``'s ``main(argv)``, its exit status; the torch thread count it sets is put back."""
    threads = torch.get_num_threads()
    try:
        return script(name).main(list(argv))
    finally:
        torch.set_num_threads(threads)
