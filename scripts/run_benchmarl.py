"""Run a BenchMARL algorithm on the UAV-BS world and write a run directory in this project's layout.

Runs in the BenchMARL venv (README, "BenchMARL and PettingZoo"):

    python scripts/run_benchmarl.py                                   # MAPPO on the POMDP task, seed 0
    python scripts/run_benchmarl.py --algorithm ippo --task fomdp --seed 1
    python scripts/run_benchmarl.py --algorithm qmix -e max_n_frames=655360 -a mixing_embed_dim=64
    python scripts/run_benchmarl.py --env n_ues=50 --out outputs/benchmarl/mappo_n50
    python scripts/run_benchmarl.py --algorithm qmix --study results/tuning/optuna.db   # its equal-budget study
    python scripts/run_benchmarl.py --algorithm qmix --study results/tuning/optuna.db --freeze   # its best -> configs/benchmarl/tuned/qmix.yaml
    python scripts/run_benchmarl.py --algorithm vdn --tuned configs/benchmarl/tuned/qmix.yaml --seed 300   # a sibling's best
    python scripts/run_benchmarl.py --tuned configs/benchmarl/tuned/mappo.yaml --model commnet --critic-model mlp   # MAPPO + CommNet

Defaults: BenchMARL's own configs, with the budget and sampling layout of this project's quick
trainer (327,680 frames = 8192 episodes; 64 worlds; greedy evaluation on 64 worlds every
40,960 frames); see ``uavmarl.integrations.benchmarl_config.RUN_DEFAULTS``. ``-e`` sets a field of
BenchMARL's ExperimentConfig, ``-a`` of the algorithm's config, ``--env`` a key of
configs/env/pomdp.yaml, ``-m`` of the policy model's config, ``-c`` of the critic model's; values are read as YAML (``-e loggers=[csv]``,
``-e lr=3e-4``). The run directory (default ``outputs/benchmarl/<date>/<time>_<algorithm>_<task>_seed<seed>``)
gets ``config.yaml``, ``metrics.csv``, ``provenance.yaml``, its greedy policy's ``episodes.csv`` and
``steps.csv`` on the test worlds, and BenchMARL's own output under ``benchmarl/``. With ``--study DB``
it runs the algorithm's equal-budget Optuna study instead (``uavmarl.integrations.benchmarl_tuning``),
a run directory per trial under ``--out`` (default ``outputs/tuning/benchmarl_<algorithm>``);
``--freeze`` writes the finished study's best trial to ``configs/benchmarl/tuned/<algorithm>.yaml``
(or ``--out``), and ``--tuned FILE`` runs with such a file's values under the ``-e``/``-a``/``-m`` ones.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import yaml


def _pairs(items: list[str], flag: str) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"{flag} {item!r}: expected KEY=VALUE")
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads 3e-4 (no dot) as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out[key] = parsed
    return out


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--algorithm", default="mappo", help="mappo, ippo, masac, isac, qmix, vdn, iql (default mappo)")
    p.add_argument("--task", default="pomdp", choices=["pomdp", "fomdp"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--model", default="mlp", help="the policy's model: a BenchMARL model or commnet (default mlp)")
    p.add_argument("--critic-model", default=None, help="the critic's model (default: --model)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--threads", type=int, default=2, help="torch intra-op threads (default 2)")
    p.add_argument("--out", type=Path, default=None, help="run directory")
    p.add_argument("-e", dest="experiment", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("-a", dest="algo", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("-m", dest="model_kv", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("-c", dest="critic_kv", action="append", default=[], metavar="KEY=VALUE", help="a field of the critic model's config")
    p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--study", type=Path, default=None, metavar="DB", help="run the algorithm's study in this Optuna storage file")
    p.add_argument("--trials", type=int, default=None, help="finished trials to reach (default: the space's n_trials)")
    p.add_argument("--space", type=Path, default=None, help="search space (default configs/benchmarl/hparams/<algorithm>.yaml)")
    p.add_argument("--freeze", action="store_true", help="with --study: write its best trial to configs/benchmarl/tuned/")
    p.add_argument("--tuned", type=Path, default=None, metavar="FILE", help="a frozen study's values (configs/benchmarl/tuned/*.yaml)")
    return p


def _freeze(args) -> int:
    from uavmarl.integrations.benchmarl_tuning import freeze

    if args.study is None:
        raise SystemExit("--freeze needs --study DB")
    print(f"wrote {freeze(args.algorithm, args.study, args.out, space_path=args.space)}")
    return 0


def _study(args) -> int:
    from uavmarl.integrations.benchmarl_tuning import tune

    study = tune(args.algorithm, args.study, args.out or Path("outputs/tuning") / f"benchmarl_{args.algorithm}",
                 task=args.task, seed=args.seed, space_path=args.space, trials=args.trials,
                 experiment_overrides=_pairs(args.experiment, "-e"), log=lambda line: print(line, flush=True))
    print(f"{args.study}: study {study.study_name}, best final/return {study.best_value:.1f}: {study.best_params}")
    return 0


def _run(args) -> int:
    from uavmarl.integrations.benchmarl import run_experiment

    out = args.out or Path("outputs/benchmarl") / time.strftime("%Y-%m-%d") / (
        f"{time.strftime('%H-%M-%S')}_{args.algorithm}_{args.task}_seed{args.seed}")
    base = {"experiment": {}, "algorithm": {}, "model": {}}
    if args.tuned is not None:
        from uavmarl.integrations.benchmarl_tuning import tuned

        base = tuned(args.algorithm, args.tuned, log=lambda line: print(f"notice: {line}", flush=True))
    # a frozen study tuned the MLP: its model values go to whichever of the two models is an MLP
    critic = args.critic_model or args.model
    tuned_for = lambda model: base["model"] if model == "mlp" else {}  # noqa: E731
    if base["model"] and args.model != "mlp":
        print(f"notice: {args.tuned}: the model values {base['model']} are the MLP's; the {args.model} policy keeps its own"
              + (", the mlp critic takes them" if critic == "mlp" else ""), flush=True)
    final = run_experiment(out, algorithm=args.algorithm, task=args.task, seed=args.seed, model=args.model,
                           critic_model=critic, device=args.device,
                           experiment_overrides={**base["experiment"], **_pairs(args.experiment, "-e")},
                           algorithm_overrides={**base["algorithm"], **_pairs(args.algo, "-a")},
                           env_overrides=_pairs(args.env, "--env"),
                           model_overrides={**tuned_for(args.model), **_pairs(args.model_kv, "-m")},
                           # the same model for both, and no -c: the critic takes the policy's values (BenchMARL's way)
                           critic_model_overrides={**tuned_for(critic), **_pairs(args.critic_kv, "-c")}
                           if critic != args.model or args.critic_kv else None)
    shown = {k: v for k, v in final.items() if "agent" not in k}
    print(f"run directory: {out}")
    print("final:", ", ".join(f"{k}={v:.4g}" for k, v in sorted(shown.items())))
    return 0


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    import torch

    torch.set_num_threads(args.threads)
    try:
        return _freeze(args) if args.freeze else _study(args) if args.study is not None else _run(args)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as err:
        if err.name != "benchmarl":
            raise
        print(f"error: BenchMARL is not installed in {sys.prefix}: it needs its own venv "
              "(docs/usage.md, \"BenchMARL and PettingZoo\")", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
