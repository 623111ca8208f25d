"""What the report's sections share: numbers with CIs, Markdown tables and figures, relative links,
and the paper's order of envs and methods."""
from __future__ import annotations

import math
import os
from pathlib import Path

from uavmarl.evaluation.curves import ENV_LABELS, env_order, label_of, method_order
from uavmarl.evaluation.figures import FIGURE_KINDS, Figures
from uavmarl.evaluation.runs import Stat


def pm(v: Stat | None, fmt: str = ".3g") -> str:
    """``mean ± ci``; the mean alone when the CI is NaN; an em dash when missing."""
    if v is None or math.isnan(v.mean):
        return "—"
    return f"{v.mean:{fmt}}" if math.isnan(v.ci) else f"{v.mean:{fmt}} ± {v.ci:{fmt}}"


def stat(row, name: str) -> Stat:
    """The :class:`Stat` of ``name`` in a row of a :mod:`uavmarl.evaluation.views` frame (columns
    ``(name, "mean")``, ``(name, "ci95")``)."""
    return Stat(float(row[(name, "mean")]), float(row[(name, "ci95")]))


def num(v: float | None, fmt: str = ".1f") -> str:
    return "—" if v is None or math.isnan(v) else f"{v:{fmt}}"


def pct(v: float | None) -> str:
    return "—" if v is None or math.isnan(v) else f"{v:+.1f} %"


def label(method: str) -> str:
    return label_of(method)


def env_title(env: str) -> str:
    return ENV_LABELS.get(env, env)


def by_env(groups: list[tuple[str, str]]) -> list[tuple[str, list[str]]]:
    """``[(env, [method, ...]), ...]`` of the evaluated ``(env, method)`` groups, in the paper's env
    and method order."""
    per_env: dict[str, list[str]] = {}
    for env, method in groups:
        per_env.setdefault(env, []).append(method)
    return [(e, method_order(per_env[e])) for e in env_order(per_env)]


class Paths:
    """Relative links from the report's folder; the sweep's own prefix dropped from messages."""

    def __init__(self, sweep: Path, out: Path):
        self.sweep, self.out = sweep, out

    def link(self, path: Path) -> str:
        return Path(os.path.relpath(Path(path).resolve(), self.out.resolve())).as_posix()

    def short(self, text: str) -> str:
        for prefix in (str(self.sweep.resolve()), str(self.sweep)):
            text = text.replace(prefix + os.sep, "").replace(prefix, ".")
        return text


def image(path: Path, alt: str, caption: str, paths: Paths) -> list[str]:
    return [f"![{alt}]({paths.link(path)})", "", f"*{caption}.*", ""]


def figure_lines(figures: Figures, kinds: tuple[str, ...], paths: Paths) -> list[str]:
    """The evaluation figures of ``kinds`` of each group, in env, method and kind order: a PNG as an
    image, a GIF as a link, a file that is missing named but not linked."""
    lines = []
    for env, methods in by_env(list(figures)):
        for method in methods:
            for kind in kinds:
                path = figures[(env, method)].get(kind)
                caption = f"{label(method)}, {env.upper()}: {FIGURE_KINDS[kind]}"
                if path is None:
                    continue
                if not Path(path).is_file():
                    lines += [f"- {env}/{method} {kind}: listed by the evaluation but not found at `{path}`", ""]
                elif Path(path).suffix.lower() == ".gif":
                    lines += [f"- [{caption}]({paths.link(path)})", ""]
                else:
                    lines += image(path, f"{env}/{method} {kind}", caption, paths)
    return lines
