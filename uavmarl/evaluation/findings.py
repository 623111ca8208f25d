"""What docs/results.md opens with: the three findings, each a number with its 95 % interval, from
``results/`` alone (``python scripts/results.py findings``): the paper's methods at the paper's scale,
Proposed against the field's algorithms at equal tuning, and the observability map's verdict under
the critic that credits hearing, at the quick budget and at the paper's scale. The seed is the unit
throughout."""
from __future__ import annotations

from pathlib import Path

from uavmarl.evaluation import budget, doc_figures, observability, tables
from uavmarl.evaluation.curves import method_order
from uavmarl.evaluation.shown import label_of
from uavmarl.evaluation.stats import welch_ci95
from uavmarl.evaluation.views import mean_pm, per_run

MAP = ("map_heard_quick_*",)
PAPER_MAP = ("map_paper_heard_*",)  # the same question at trainer=paper
AIM = 20.0  # the science's aim: a communicating method this far ahead of the best control, the interval above 0
PAPER = ("proposed", "ctde_dnn", "comp2", "comp1_dueling", "comp1")  # the learning methods of the headline


def _pm(diff: tuple[float, float]) -> str:
    return f"{diff[0]:+.0f} ± {diff[1]:.0f}"


def headline(results: Path) -> str:
    """Proposed and the paper's other methods in the POMDP at ``trainer=paper``; Proposed against each."""
    seeds = per_run(tables.load(*doc_figures.folders(results, doc_figures.HEADLINE)))
    pomdp = seeds[seeds["env"] == "pomdp"]
    ret = {m: pomdp.loc[pomdp["method"] == m, "return"] for m in PAPER if (pomdp["method"] == m).any()}
    levels = ", ".join(f"{label_of(m)} {mean_pm(r)}" for m, r in ret.items())
    gaps = ", ".join(f"{_pm(welch_ci95(ret['proposed'], r))} over {label_of(m)}" for m, r in ret.items() if m != "proposed")
    return (f"- **The paper's methods at the paper's scale** (POMDP, {len(ret['proposed'])} seeds, 50,000 episodes): "
            f"{levels}. Proposed − each (Welch 95 %): {gaps}.")


def field(results: Path) -> str:
    """Proposed against each BenchMARL algorithm at equal tuning, at equal frames and at equal minutes."""
    runs = budget.runs_table(doc_figures.folders(results, doc_figures.BUDGET))
    ref = runs[runs["method"] == budget.REFERENCE]
    seconds = ref["seconds"].median()
    frames, minutes = [], []
    for m in (m for m in method_order(runs["method"]) if m.startswith("benchmarl_")):
        at_frames, at_minutes = budget.samples(ref, runs[runs["method"] == m], seconds)
        frames.append((welch_ci95(*at_frames), m))
        minutes.append((welch_ci95(*at_minutes), m))
    closest, closest_t = min(frames, key=lambda d: d[0][0]), min(minutes, key=lambda d: d[0][0])
    return (f"- **Against the field at equal tuning** (quick budget, {len(ref)} seeds, {len(frames)} BenchMARL algorithms): "
            f"Proposed − each at equal frames {min(d[0][0] for d in frames):+.0f} to {max(d[0][0] for d in frames):+.0f}, "
            f"the closest {label_of(closest[1])} at {_pm(closest[0])}; at equal minutes ({seconds / 60:.1f} min) "
            f"the closest {label_of(closest_t[1])} at {_pm(closest_t[0])} (Welch 95 %).")


def _verdict(results: Path, patterns) -> tuple[str, str, int]:
    """Over the folders of ``patterns``: per radius, the communicating method furthest ahead of the best
    control there (``"1,400 m: A − B +x ± y; ..."``, paired 95 %), the radii where it meets the aim,
    and the most seeds of a difference. Labels are read at the load, so the text is made here."""
    best = {}
    for radius, method, control, d in observability.against_best(tables.load(*doc_figures.folders(results, patterns))):
        if radius not in best or d.mean > best[radius][2].mean:
            best[radius] = (method, control, d)
    each = "; ".join(f"{observability.radius_text(r)}: {label_of(m)} − {label_of(c)} {d.mean:+.0f} ± {d.paired:.0f}"
                     for r, (m, c, d) in sorted(best.items()))
    met = [r for r, (_, _, d) in sorted(best.items()) if d.mean >= AIM and d.mean - d.paired > 0]
    return each, ", ".join(map(observability.radius_text, met)) or "no radius run", max(d.seeds for *_, d in best.values())


def map_verdict(results: Path) -> str:
    """Per radius run, the communicating method furthest ahead of the best control, and whether any
    meets the aim; then the same at the paper's scale."""
    (quick, met, _), (paper, paper_met, seeds) = _verdict(results, MAP), _verdict(results, PAPER_MAP)
    return (f"- **Does hearing pay?** Under the critic that credits hearing (quick budget, 5 seeds), the communicating "
            f"method furthest ahead of the best control that does not communicate, paired 95 %: {quick}. The aim "
            f"(+{AIM:.0f}, the interval above 0) is met at {met}. At the paper's scale (50,000 episodes, "
            f"{seeds} seeds), {paper}: the aim is met at {paper_met}.")


def render(results: Path = Path("results")) -> str:
    return "\n".join([headline(results), field(results), map_verdict(results)]) + "\n"
