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


def recorded(method: str, env: str = "pomdp"):
    """What a run of ``method`` in ``env`` made today records of them in its config.yaml: the method's
    name, label and colour and the env's name, observability and radius, from configs/ (none for a
    name configs/ does not hold)."""
    from omegaconf import OmegaConf

    from uavmarl.schema import CONFIG_DIR, compose_file

    def fields(group: str, name: str, keys: tuple[str, ...]) -> dict:
        try:
            node = compose_file(CONFIG_DIR / group, name)
        except FileNotFoundError:
            return {"name": name}
        return {"name": name, **{k: node[k] for k in keys if node.get(k) is not None}}

    return OmegaConf.create({"method": fields("method", method, ("label", "color")),
                             "env": fields("env", env, ("observability", "obs_radius_m"))})


def remember(*pairs: tuple[str, str]) -> None:
    """Let the views know ``(method, env)`` as runs made today would record them (for tables built by hand)."""
    from uavmarl.evaluation import shown

    for method, env in pairs:
        shown.remember(recorded(method, env), Path(f"{env}/{method}"))
