"""Runs found: env, method, seeds and episodes trained of each group, and every skipped or partial
run with the file and the reason."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from uavmarl.evaluation.loading import read_checkpoint
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import label
from uavmarl.evaluation.runs import Run
from uavmarl.evaluation.views import markdown
from uavmarl.run_dir import RunDir

TITLE = "## Runs found"


def check_checkpoint(run_dir: Path) -> str | None:
    """``None`` if ``run_dir``'s checkpoint loads as a training checkpoint
    (:func:`uavmarl.evaluation.loading.read_checkpoint`), else the reason, naming the file."""
    last = RunDir(run_dir).last_checkpoint
    if not last.is_file():
        return f"{last}: missing; run not evaluated"
    try:
        read_checkpoint(run_dir)
    except ValueError as err:
        return f"{str(err)[:300]}; run not evaluated"
    return None


def inspect_runs(runs: list[Run]) -> tuple[list[Run], dict[Path, list[str]]]:
    """Runs whose checkpoint loads (to evaluate), and each run's problems (naming the file)."""
    problems: dict[Path, list[str]] = defaultdict(list)
    evaluable = []
    for r in runs:
        problems[r.path] += r.problems
        if r.partial:
            problems[r.path].append(f"{RunDir(r.path).metrics}: partial run, trained {r.trained} of {r.episodes} episodes")
        reason = check_checkpoint(r.path)
        if reason:
            problems[r.path].append(reason)
        else:
            evaluable.append(r)
    seen = defaultdict(list)
    for r in runs:
        seen[(r.env, r.method, r.seed)].append(r.path)
    for (env, method, seed), paths in seen.items():
        for p in paths if len(paths) > 1 else ():
            problems[p].append(f"{p}: {env}/{method} seed {seed} appears {len(paths)} times in the sweep (all kept)")
    return evaluable, {p: v for p, v in problems.items() if v}


def lines(ctx: Context) -> list[str]:
    episodes = ctx.records.episodes
    evaluated = episodes.groupby(["env", "method"])["run"].nunique().to_dict() if len(episodes) else {}
    rows = []
    for env, methods in ctx.by_group.items():
        for m, rs in methods.items():
            trained = [str(r.trained) if r.metrics else "?" for r in rs]  # "?": no readable metrics.csv
            configured = ", ".join(map(str, sorted({r.episodes for r in rs if r.episodes}))) or "?"
            done = trained[0] if len(set(trained)) == 1 else ", ".join(trained)
            rows.append([env, label(m), ", ".join(str(r.seed) for r in rs), f"{done} (of {configured})",
                         str(evaluated.get((env, m), 0))])
    out = [TITLE, ""]
    out += markdown(["env", "method", "seeds", "episodes trained (configured)", "runs evaluated"], rows) if rows else ["No readable run."]
    out += ["", "### Skipped or partial runs", ""]
    items = [(p, [r]) for p, r in ctx.unreadable] + sorted(ctx.problems.items())
    items += [(Path(p), [f"evaluation skipped {p}: {reason}"]) for p, reason in zip(ctx.records.skipped["run"], ctx.records.skipped["reason"])]
    if not items:
        out.append("None: every run is complete and readable.")
    short = ctx.paths.short
    for p, reasons in items:
        for reason in reasons:
            reason = " ".join(short(reason).split())  # one line per item (YAML errors span several)
            where, sep, why = reason.partition(": ")
            if not sep or not where.startswith(short(str(p))):  # the reason does not start with the file
                where, why = short(str(p)), reason
            if (text := f"- `{where}`: {why}") not in out:
                out.append(text)
    return out + [""]
