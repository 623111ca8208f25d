"""The headline tables as views of the results table (:mod:`uavmarl.evaluation.records`): one
pandas frame of every evaluation episode of every run of a sweep (``episodes``), over seeds
(:func:`uavmarl.evaluation.views.per_run`).

Each run (seed) is one value: its mean over the test episodes. Means are over seeds with a
95 % Student-t CI (:func:`uavmarl.evaluation.stats.mean_ci95`); the paper's orderings are judged
by :func:`uavmarl.evaluation.claims.judge` (on the Welch 95 % interval of the difference), and
``seeds for 20`` is the smallest number of seeds per method at which two CIs of the pooled
spread over seeds ``s`` would not overlap for a 20-point gap: ``2 t_{0.975, n-1} s / sqrt(n) <= 20``.
"""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from uavmarl.envs.rollout import TEST_SEED
from uavmarl.evaluation import paper, shown
from uavmarl.evaluation.claims import EQUIVALENCE, judge
from uavmarl.evaluation.curves import method_order
from uavmarl.evaluation.observability import difference, half_text
from uavmarl.evaluation.paper import Claim
from uavmarl.evaluation.shown import label_of
from uavmarl.evaluation.stats import seeds_for_gap
from uavmarl.evaluation.views import agent_columns, markdown, mean_pm, per_run, select
from uavmarl.run_dir import RunDir, results_files

REFERENCE = "proposed"  # the method a paired one-setting study sets its variants against
GAP = EQUIVALENCE["return"]  # the gap the "seeds for 20" column is for: the bound of a level claim
# the orderings of communication asked of this sweep, and the paper's orderings of the return again with
# the critic whose every advantage reads the own observation (``critic.advantage: own``: ``*_own``)
COMM_CLAIMS = (
    Claim("return", "pomdp", "proposed_own", "ctde_dnn", ">", "a CommNet leader beats no communication (own-observation critic)"),
    Claim("return", "pomdp", "proposed", "ctde_dnn", ">", "a CommNet leader beats no communication (the sweep's Proposed critic)"),
    Claim("return", "pomdp", "comp2_own", "ctde_dnn", ">", "all-CommNet beats no communication (own-observation critic)"),
    Claim("return", "pomdp", "comp2", "ctde_dnn", ">", "all-CommNet beats no communication (the sweep's Comp2 critic)"),
    Claim("return", "pomdp", "proposed", "proposed_own", ">", "a critic that credits what the leader hears helps"),
    Claim("return", "pomdp", "comp2", "comp2_own", ">", "a critic that credits what the CommNets hear helps"),
    Claim("return", "pomdp+obs_radius_m=1400", "benchmarl_mappo_commnet", "benchmarl_mappo", ">",  # a BenchMARL task is named with its --env
          "a CommNet policy beats an MLP one under MAPPO's critic of the global state (BenchMARL)"),
) + tuple(Claim(c.metric, c.env, *(m + "_own" if m in ("proposed", "comp2") else m for m in (c.higher, c.lower)), c.relation, c.source)
          for c in paper.CLAIMS if c.metric == "return" and c.env == "pomdp")


# the paper's orderings of the return and support rate at equal tuning (``*_tuned``: each method's study best,
# configs/experiment/), and what tuning and Comp1's dueling Q-network (its default) add
TUNED_CLAIMS = tuple(Claim(c.metric, c.env, c.higher + "_tuned", c.lower + "_tuned", c.relation, c.source + ", both tuned")
                     for c in paper.CLAIMS if c.env == "pomdp") + (
    Claim("return", "pomdp", "proposed_tuned", "comp1", ">", "Proposed tuned beats Comp1 with its dueling Q-network"),
    Claim("return", "pomdp", "comp1", "comp2_tuned", ">", "Fig. 3(a): Comp1 ≈ 900, Comp2 ≈ 800; Comp1 with its dueling Q-network"),
    Claim("return", "pomdp", "comp1", "comp1_tuned", ">", "a dueling Q-network beats tuning plain DQN"),
) + tuple(  # the same at the paper's scale (POMDP and FOMDP), where the dueling runs are named apart from the headline's plain DQN
    Claim(c.metric, c.env, *("comp1_dueling" if m == "comp1" else m for m in (c.higher, c.lower)), c.relation,
          c.source + "; Comp1 with its dueling Q-network")
    for c in paper.CLAIMS if c.metric == "return" and "comp1" in (c.higher, c.lower)
) + (Claim("return", "pomdp", "comp1_dueling", "comp1", ">", "a dueling Q-network beats plain DQN"),)


def load(*folders: Path, name: str = RunDir.EPISODES) -> pd.DataFrame:
    """Every run's ``name`` table (``episodes.csv``, or ``steps.csv``) under ``folders`` in one frame,
    with a ``run`` column: the run's folder name, after its results folder's name (``NAME/run``) when
    there are several (a folder may be one run's own); ``FileNotFoundError`` when a folder is missing
    or holds none (and then what the views know of methods stays as it was), ``ValueError`` when two
    folders hold one method in one env (its seeds would be pooled across sweeps). The runs' labels,
    colours and radii, remembered (:mod:`uavmarl.evaluation.shown`), replace those of the last view."""
    found = {folder: results_files(folder, name) for folder in map(Path, folders)}
    frames, home = [], {}
    shown.forget()
    for folder, files in found.items():
        prefix = f"{folder.name}/" if len(folders) > 1 else ""
        for f in files:
            shown.remember(OmegaConf.load(f.parent / RunDir.CONFIG), f.parent)
        frames.append(pd.concat([pd.read_csv(f).assign(run=prefix + f.parent.name) for f in files], ignore_index=True))
        for env, method in frames[-1][["env", "method"]].drop_duplicates().itertuples(index=False):
            if home.setdefault((env, method), folder) != folder:
                raise ValueError(f"{method} in {env} is in both {home[env, method]} and {folder}: "
                                 "a method's seeds must come from one folder")
    return pd.concat(frames, ignore_index=True)


def headline(df: pd.DataFrame) -> list[str]:
    """Team return and support rate per env and method: each seed, and the mean ± t-CI over seeds."""
    seeds = per_run(df)
    out = []
    for env, by_env in seeds.groupby("env", sort=True):
        rows = []
        for method in method_order(by_env["method"]):
            r = by_env[by_env["method"] == method].sort_values("seed")
            rows.append([label_of(method), str(len(r)), " / ".join(f"{v:.0f}" for v in r["return"]),
                         mean_pm(r["return"]), mean_pm(r["support_rate"], ".3f"), mean_pm(r["overlap"], ".2f")])
        out += [f"**{env.upper()}**", ""] + markdown(["method", "seeds", "return per seed", "return", "τ", "ω"], rows) + [""]
    return out


def per_agent(df: pd.DataFrame) -> list[str]:
    """Each agent's return (mean ± t-CI over seeds), the last agent being the Proposed leader,
    beside the paper's Fig. 4 where it gives one."""
    seeds = per_run(df)
    cols = agent_columns(seeds)
    out = []
    for env, by_env in seeds.groupby("env", sort=True):
        rows = []
        for method in method_order(by_env["method"]):
            r = by_env[by_env["method"] == method]
            cells = [mean_pm(r[c].dropna()) for c in cols]
            rows.append([label_of(method)] + cells)
            given = paper.PER_AGENT_RETURN.get(method)
            if env == "pomdp" and given and len(given) == len(cols) and any(given):
                rows.append([f"{label_of(method)}, paper"] + [g or "—" for g in given])
        header = ["method"] + [f"b{i + 1}" + (" (leader)" if i == len(cols) - 1 else "") for i in range(len(cols))]
        out += [f"**{env.upper()}**", ""] + markdown(header, rows) + [""]
    return out


def communication(df: pd.DataFrame) -> list[str]:
    """The leader-view probe: per learning method, the team's and the leader's return on the real
    view, and the drop when the leader's view of the others is shuffled across worlds or zeroed
    (paired on the same worlds; mean ± t-CI over seeds), with the share of the leader's steps
    whose action the view changed."""
    probes = [v for v in ("shuffled", "zeroed") if (df["view"] == v).any()]
    if not probes:
        return ["(no run of a learning method: no probe)", ""]
    real, leader, out = per_run(df), agent_columns(df)[-1], []
    for env, by_env in real.groupby("env", sort=True):
        rows = []
        for method in method_order(by_env["method"]):
            r = by_env[by_env["method"] == method].set_index("run")
            if not (df[(df["method"] == method) & (df["env"] == env)]["view"] != "real").any():
                continue
            cells = [label_of(method), str(len(r)), mean_pm(r["return"]), mean_pm(r[leader])]
            for v in probes:
                p = per_run(df[(df["method"] == method) & (df["env"] == env)], view=v).set_index("run").loc[r.index]
                cells += [mean_pm(r["return"] - p["return"], ".1f"), mean_pm(r[leader] - p[leader], ".1f"),
                          mean_pm(100 * p["leader_changed"], ".1f")]
            rows.append(cells)
        if not rows:  # only references in this env: nothing probed
            continue
        header = ["method", "seeds", "return", "leader's return"]
        for v in probes:
            header += [f"team drop, {v}", f"leader drop, {v}", f"leader's actions changed, {v} (%)"]
        out += [f"**{env.upper()}**", ""] + markdown(header, rows) + [""]
    return out


def claims(df: pd.DataFrame, table: tuple[Claim, ...] = paper.CLAIMS + COMM_CLAIMS + TUNED_CLAIMS) -> list[str]:
    """Each ordering whose two methods the sweep holds: the means ± t-CI over seeds, the difference
    with its Welch 95 % interval, the verdict on it (:mod:`uavmarl.evaluation.claims`) and the seeds
    per method that would separate a 20-point gap."""
    seeds = per_run(df)
    rows = []
    for c in table:
        a = seeds[(seeds["env"] == c.env) & (seeds["method"] == c.higher)][c.metric].tolist()
        b = seeds[(seeds["env"] == c.env) & (seeds["method"] == c.lower)][c.metric].tolist()
        if not a or not b:
            continue
        v = judge(c, a, b)
        fmt = ".3f" if c.metric == "support_rate" else ".0f"
        diff = f"{v.diff.mean:+{fmt}}" + ("" if math.isnan(v.diff.ci) else f" ± {v.diff.ci:{fmt}}")
        rows.append([c.env.upper(), f"{label_of(c.higher)} {c.relation} {label_of(c.lower)} ({c.metric})",
                     c.source, mean_pm(a, fmt), mean_pm(b, fmt), diff, f"{v.p_higher:.2f}",
                     f"**{v.outcome}**",
                     seeds_for_gap(a, b, GAP) if c.metric == "return" else "—"])
    if not rows:
        return ["(no claimed pair of methods in this sweep)", ""]
    return markdown(["env", "claim", "source", "higher", "lower", "difference (Welch 95 %)", "P(higher > lower)", "verdict",
                     "seeds for 20"], rows) + [""]


def paired(df: pd.DataFrame, reference: str = REFERENCE) -> list[str]:
    """Each method against ``reference`` in the same env, paired by seed on the same worlds (a
    one-setting study, each variant run beside the reference of its seed): the difference per seed,
    its mean ± the paired 95 % t half-width, Welch's half-width, the worst seed and the verdict."""
    seeds, rows = per_run(df), []
    for env, by_env in seeds.groupby("env", sort=True):
        base = by_env[by_env["method"] == reference].set_index("seed")["return"]
        for method in (m for m in method_order(by_env["method"]) if m != reference):
            other = by_env[by_env["method"] == method].set_index("seed")["return"]
            per_seed = (other - base).dropna().sort_index()  # the seeds both ran
            if not len(per_seed):
                continue
            d = difference(other, base)
            rows.append([env.upper(), f"{label_of(method)} − {label_of(reference)}", str(d.seeds),
                         " / ".join(f"{v:+.0f}" for v in per_seed), f"{d.mean:+.1f}",
                         half_text(d.paired), half_text(d.welch), f"{per_seed.min():+.0f}", d.verdict])
    if not rows:
        return [f"(no method beside {label_of(reference)} on a seed it ran)", ""]
    return markdown(["env", "difference", "seeds", "per seed", "mean", "paired 95 %", "Welch 95 %", "worst seed", "verdict"],
                    rows) + [""]


def runs(df: pd.DataFrame) -> list[str]:
    """One row per run: its folder, method, seed, team and leader return, the agent that earns the
    most (the one that holds the map's centre), the policy entropy of the leader and of the
    followers, and the shuffled view's effect (means over its episodes)."""
    agents, entropy = agent_columns(df), agent_columns(df, "entropy_agent")
    leader = agents[-1]
    rows = []
    for run, r in df.groupby("run", sort=True):
        real, sh = select(r), select(r, view="shuffled")
        probe = ([f"{real['return'].mean() - sh['return'].mean():.1f}", f"{100 * sh['leader_changed'].mean():.1f}"]
                 if len(sh) else ["—", "—"])
        top = int(real[agents].mean().to_numpy().argmax())
        ent = (f"{real[entropy[-1]].mean():.2f} / {real[entropy[:-1]].mean().mean():.2f}"
               if entropy and real[entropy].notna().all().all() else "—")
        rows.append([f"`{run}`", str(real["method"].iloc[0]), str(real["seed"].iloc[0]), f"{real['return'].mean():.1f}",
                     f"{real['support_rate'].mean():.3f}", f"{real[leader].mean():.1f}", f"b{top + 1}", ent] + probe)
    return markdown(["run", "method", "seed", "return", "τ", "leader's return", "top earner",
                     "entropy, leader / followers (nats)", "team drop, shuffled",
                     "leader's actions changed, shuffled (%)"], rows) + [""]


SECTIONS = (("Headline: team return on the test worlds", headline), ("Per-agent return", per_agent),
            ("Does communication matter? The leader's view of the others at test time", communication),
            ("The orderings, tested", claims), ("Against the reference, paired by seed", paired), ("Every run", runs))


def render(folders: tuple[Path, ...], only: tuple[str, ...] = ()) -> str:
    """The sections of :data:`SECTIONS` (those whose view function is named in ``only``, or every one)
    for the results under ``folders`` taken together, as Markdown, after a line naming the worlds
    the runs were evaluated on."""
    return sections(load(*folders), only)


def sections(df: pd.DataFrame, only: tuple[str, ...] = ()) -> str:
    """:func:`render` of an already loaded results table ``df``."""
    worlds = ", ".join(f"{n} episodes of seed {s}" for s, n in select(df).groupby(["worlds_seed", "run"])
                       .size().groupby("worlds_seed").max().items())
    test = set(df["worlds_seed"]) == {TEST_SEED}
    lines = [f"Greedy evaluation per run: {worlds}" + (" (the test worlds)" if test else " (not the test worlds)")
             + f"; {df['run'].nunique()} runs.", ""]
    for title, view in SECTIONS:
        if only and view.__name__ not in only:
            continue
        lines += [f"#### {title if test else title.replace(' on the test worlds', '')}", ""] + view(df)
    return "\n".join(lines).rstrip() + "\n"
