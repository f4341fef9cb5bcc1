"""The `vts-rl` command: one subcommand per job."""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from .algos import ALGOS
from .errors import UserError
from .shipped import DEFAULT_SUITE, PACKAGE_DIR, other_checkout, resolve_project_file


def _figures(args) -> None:
    from .figures import FIGURES, write_figures

    names = args.only.split(",") if args.only else None
    if names:
        unknown = [n for n in names if n not in FIGURES]
        if unknown:
            raise UserError(f"--only: unknown figure {unknown[0]!r}; known: {', '.join(FIGURES)}")
    for path in write_figures(args.out, names):
        print(path)


def _seed_list(text: str):
    """'3' -> [3]; '0-4' -> [0, 1, 2, 3, 4]; '0,2,5' -> [0, 2, 5]."""
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            if hi < lo:
                raise ValueError
            return list(range(lo, hi + 1))
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise UserError(f"--seeds must look like 0-4 or 0,2,5, got {text!r}") from None


def _train(args) -> None:
    from pathlib import Path

    from .training import Interrupted, load_config, train

    if args.resume:
        given = [flag for flag, value in (("CONFIG", args.config), ("--seed", args.seed), ("--seeds", args.seeds),
                                           ("--timesteps", args.timesteps), ("--out", args.out)) if value is not None]
        if given or args.overrides:
            raise UserError(f"--resume continues a run as it was configured; drop {(given or ['overrides'])[0]} "
                            "(start a new run to change it)")
        run_dir = Path(args.resume)
        cfg_path = run_dir / "config.yaml"
        if not cfg_path.is_file():
            raise UserError(f"--resume {run_dir}: not a run directory (config.yaml missing)")
        config = load_config(cfg_path)  # the run's resolved config, validated again
        resume = True
    else:
        if args.config is None:
            raise UserError("give a CONFIG file or --resume RUN_DIR")
        overrides = list(args.overrides)
        if args.timesteps is not None:
            overrides.append(f"total_timesteps={args.timesteps}")
        if args.seeds:
            _train_seeds(args, _seed_list(args.seeds))
            return
        if args.backend == "ray":
            raise UserError("--backend ray trains the seeds of --seeds as Ray tasks; give --seeds (e.g. --seeds 0-4)")
        if args.seed is not None:
            overrides.append(f"seed={args.seed}")
        config_path = resolve_project_file(args.config, "config")
        config = load_config(config_path, overrides)
        run_dir = Path(args.out) if args.out else Path("runs") / f"{config_path.stem}_seed{config['seed']}"
        resume = False
    try:
        train(config, run_dir, command=["vts-rl", *args.argv], resume=resume, progress_bar=not args.no_progress)
    except Interrupted:
        print(f"vts-rl train: interrupted; resume with: vts-rl train --resume {run_dir}", file=sys.stderr)
        raise SystemExit(130) from None
    print(run_dir)


def _train_seeds(args, seeds) -> None:
    """Train several seeds as parallel processes (or Ray tasks), one core's worth of threads each."""
    from pathlib import Path

    from .training.seeds import train_seeds

    config_path = resolve_project_file(args.config, "config")
    base = Path(args.out) if args.out else Path("runs") / config_path.stem
    train_seeds(config_path, base, args.overrides, args.timesteps, seeds, ["vts-rl", *args.argv], args.backend,
                args.address)
    print(base)


def _benchmark(args) -> None:
    import shlex

    from .benchmark import load_suite, run_suite, write_report
    from .benchmark.report import check_report_folder

    _check_jobs(args)
    suite_path = resolve_project_file(args.suite, "suite")
    suite = load_suite(suite_path)
    check_report_folder(args.out)  # before any episode runs
    elsewhere = other_checkout(suite_path)
    if elsewhere is not None:
        print(f"vts-rl benchmark: warning: {suite_path} is in the checkout {elsewhere}, but vts_rl is imported from "
              f"{PACKAGE_DIR}: the report carries that code's key (pip install -e {elsewhere} to use this one)",
              file=sys.stderr)
    if (args.algo is None) != (args.env_id is None):
        raise UserError("--algo and --env-id go together (a bare SB3 zip needs both)")
    if args.no_shipped_agents:
        suite = suite.replace(agents=[])
    root = suite_path.resolve().parent.parent  # agent paths in a suite are relative to the project root

    def progress(done, total):
        if not args.quiet:
            print(f"\r  {done}/{total} episodes", end="", file=sys.stderr, flush=True)

    result = run_suite(suite, extra_agents=args.agents or (), root=root, progress=None if args.quiet else progress,
                       optimal_cache=args.optimal_cache, jobs=args.jobs, solve_progress=not args.quiet,
                       backend=args.backend, address=args.address, agent_algo=args.algo, agent_env_id=args.env_id)
    if not args.quiet:
        print(file=sys.stderr)
    command = "vts-rl " + " ".join(shlex.quote(a) for a in (args.argv or []))
    print(write_report(args.out, suite, result, command=command))


def _evaluate(args) -> None:
    """One agent's (or one seed group's) leaderboard row against the suite's model-based methods."""
    import time
    from pathlib import Path

    from .benchmark import load_suite
    from .benchmark.evaluate import evaluate_agents, evaluation_lines, find_report

    t0 = time.perf_counter()
    if (args.algo is None) != (args.env_id is None):
        raise UserError("--algo and --env-id go together (a bare SB3 zip needs both)")
    suite_path = resolve_project_file(args.suite, "suite")
    suite = load_suite(suite_path)
    report = Path(args.report) if args.report else find_report(suite.replace(agents=[]))
    evaluation = evaluate_agents(suite, args.agents, report, root=suite_path.resolve().parent.parent,
                                 algo=args.algo, env_id=args.env_id, backend=args.backend, address=args.address)
    source = (f"model-based episodes reused from {report}" if evaluation["reused"] else
              "model-based episodes run here" + (f" ({report} is of other episodes or code)" if report else ""))
    print(f"{suite_path}: {source}; {time.perf_counter() - t0:.0f} s")
    print("\n".join(evaluation_lines(evaluation)))


def _optimal(args) -> None:
    """Solve (and cache) the optimal-control problems of a suite; print a summary table."""
    from pathlib import Path

    from .benchmark import load_suite, run_suite
    from .methods import OPTIMAL

    _check_jobs(args)
    suite = load_suite(resolve_project_file(args.suite, "suite"))
    if OPTIMAL not in suite.baselines or suite.optimal is None:
        raise UserError(f"{args.suite}: baselines does not list {OPTIMAL!r}; nothing to solve")
    keep = {OPTIMAL, suite.optimal.tolerance}
    suite = suite.replace(baselines=[b for b in suite.baselines if b in keep], agents=[])
    if args.status:
        from .optimal.campaign import status_lines

        print("\n".join(status_lines(suite, Path(args.out))))
        return
    if args.retry_unconverged:
        _retry_unconverged(suite, Path(args.out), args)
        return
    result = run_suite(suite, optimal_cache=Path(args.out), jobs=args.jobs, solve_progress=True,
                       backend=args.backend, address=args.address)
    print(f"{'purpose':8} {'scenario':10} {'reference':28} {'seed':>4} {'RMS bound':>10} {'energy [J]':>11} "
          f"{'replayed':>11} {'time [s]':>8}  status")
    for r in result.optimal + result.fronts:
        print(f"{r['purpose']:8} {r['scenario']:10} {r['reference']:28} {r['seed']:>4} {r['tolerance_rms_deg']:>10.4f} "
              f"{r['optimizer_energy_j']:>11.4f} {r['replay_energy_j']:>11.4f} {r['solve_time_s']:>8.1f}  "
              f"{r['solver_status']}")
    print(args.out)


def _retry_unconverged(suite, out, args) -> None:
    """Solve the suite's unconverged cached problems again; keep the converged ones in `out`."""
    import os

    from .optimal.retry import retry_suite

    if args.backend != "local":
        raise UserError("optimal: --retry-unconverged runs in local processes (leave --backend out)")
    for line in retry_suite(suite, out, jobs=args.jobs or os.cpu_count() or 1):
        print(line, flush=True)


def _mpc(args) -> None:
    """Compute (and cache) the MPC episodes of a suite, or list them (--status)."""
    from pathlib import Path

    from .benchmark import load_suite
    from .methods import MPC_METHODS, is_mpc
    from .mpc.campaign import compute_all, status_lines

    _check_jobs(args)
    suite = load_suite(resolve_project_file(args.suite, "suite"))
    if not any(is_mpc(b) for b in suite.baselines):
        raise UserError(f"{args.suite}: baselines lists no MPC method ({', '.join(MPC_METHODS)}); nothing to run")
    if args.status:
        print("\n".join(status_lines(suite, Path(args.out))))
        return
    computed, cached = compute_all(suite, Path(args.out), jobs=args.jobs, backend=args.backend, address=args.address)
    print(f"{computed} MPC episodes computed, {cached} already cached: {args.out}")


def _check_jobs(args) -> None:
    if args.jobs is not None and args.jobs < 1:
        raise UserError(f"--jobs must be >= 1, got {args.jobs}")


def _backend_arguments(parser, what: str) -> None:
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help=f"where the {what} run: local processes (default) or Ray tasks "
                             "(pip install -e .[distributed])")
    parser.add_argument("--address", default=None, help="with --backend ray: a running cluster (default: a local Ray "
                                                        "on this machine's cores)")


def _tune(args) -> None:
    from pathlib import Path

    from .training import load_config
    from .training.quick_suite import load_quick_suite
    from .training.tune import summary_table, tune

    if args.trials < 1:
        raise UserError(f"--trials must be >= 1, got {args.trials}")
    if args.timesteps is not None and args.timesteps < 1:
        raise UserError(f"--timesteps must be >= 1, got {args.timesteps}")
    if args.check_freq < 1:
        raise UserError(f"--check-freq must be >= 1, got {args.check_freq}")
    config_path = resolve_project_file(args.config, "config")
    base = load_config(config_path, args.overrides)
    suite = load_quick_suite(resolve_project_file(args.suite, "suite")) if args.suite else None
    out = Path(args.out) if args.out else Path("runs") / f"tune_{config_path.stem}"
    if args.backend == "ray":
        from .distributed import require_ray

        require_ray()
    study = tune(base, args.trials, out, storage=args.storage, study_name=args.study or config_path.stem,
                 timesteps=args.timesteps, check_freq=args.check_freq, suite=suite, sampler_seed=args.sampler_seed,
                 backend=args.backend, address=args.address, progress=not args.no_progress, with_base=args.with_base)
    print(summary_table(study))
    best = out / "best_config.yaml"
    print(best if best.exists() else f"{out}: no trial finished")


def _distill(args) -> None:
    from .distill import distill, load_distill_config

    config = load_distill_config(args.config)
    if args.seed is not None:
        if args.seed < 0:
            raise UserError(f"--seed must be >= 0, got {args.seed}")
        config["seed"] = args.seed
    out = distill(config, args.out, command=["vts-rl", *args.argv], progress=not args.quiet)
    print(out)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vts-rl", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures", help="write PNG reproductions of the paper's figures")
    fig.add_argument("--out", required=True, help="output folder")
    fig.add_argument("--only", default=None, help="comma-separated subset, e.g. fig3,fig5")
    fig.set_defaults(run=_figures)
    tr = sub.add_parser("train", help="train an SB3 agent from a YAML config")
    tr.add_argument("config", nargs="?", help="YAML config (see configs/)")
    tr.add_argument("overrides", nargs="*", help="key=value overrides, e.g. model_kwargs.learning_rate=1e-4")
    tr.add_argument("--seed", type=int, default=None)
    tr.add_argument("--seeds", default=None, help="several seeds as parallel processes, e.g. 0-4")
    tr.add_argument("--timesteps", type=int, default=None)
    tr.add_argument("--out", default=None, help="run directory (default runs/CONFIG_seedN)")
    tr.add_argument("--resume", default=None, metavar="RUN_DIR", help="continue an interrupted run")
    tr.add_argument("--no-progress", action="store_true", help="no progress bar")
    _backend_arguments(tr, "seeds of --seeds")
    tr.set_defaults(run=_train)
    bm = sub.add_parser("benchmark", help="compare agents and the baseline; write a report")
    bm.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    bm.add_argument("--agents", nargs="*", default=[], help="extra agents: run dirs, agent dirs or model .zip")
    bm.add_argument("--algo", default=None, choices=ALGOS,
                    help="algorithm of bare SB3 .zip files in --agents (with --env-id; runs carry a config.yaml)")
    bm.add_argument("--env-id", default=None, help="env id of bare SB3 .zip files in --agents, e.g. "
                                                   "vts_rl/VTSStiffness-v0")
    bm.add_argument("--no-shipped-agents", action="store_true", help="skip the suite's own agents")
    bm.add_argument("--out", required=True, help="report folder")
    bm.add_argument("--quiet", action="store_true")
    bm.add_argument("--optimal-cache", default=None, metavar="DIR",
                    help="folder for optimal-control solutions the shipped ones lack "
                         "(default $VTS_RL_OPTIMAL_CACHE or ~/.cache/vts_rl/optimal)")
    bm.add_argument("--jobs", type=int, default=None, help="worker processes for missing solves (default: cores)")
    _backend_arguments(bm, "episodes and solves")
    bm.set_defaults(run=_benchmark)
    ev = sub.add_parser("evaluate", help="one agent's leaderboard row against a suite's model-based methods")
    ev.add_argument("agents", nargs="+", help="agent: run dir, agent dir or model .zip (several: seeds of one group)")
    ev.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    ev.add_argument("--report", default=None, metavar="DIR",
                    help="a report of the suite whose model-based episodes to reuse (default: a shipped one whose "
                         "episodes_key matches; else they run)")
    ev.add_argument("--algo", default=None, choices=ALGOS, help="algorithm of a bare SB3 .zip (with --env-id)")
    ev.add_argument("--env-id", default=None, help="env id of a bare SB3 .zip")
    _backend_arguments(ev, "episodes")
    ev.set_defaults(run=_evaluate)
    op = sub.add_parser("optimal", help="solve and cache the optimal-control problems of a suite")
    op.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    op.add_argument("--out", required=True, help="solution folder (a cache: solved cases are skipped)")
    op.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    op.add_argument("--status", action="store_true",
                    help="list the suite's problems the caches hold and those missing; solve nothing")
    op.add_argument("--retry-unconverged", action="store_true",
                    help="solve again the problems whose cached solution did not converge; keep each new "
                         "solution that converged (in --out)")
    _backend_arguments(op, "solves")
    op.set_defaults(run=_optimal)
    mp = sub.add_parser("mpc", help="compute and cache the MPC baselines' episodes of a suite")
    mp.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    mp.add_argument("--out", required=True, help="episode folder (a cache: computed episodes are skipped)")
    mp.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    mp.add_argument("--status", action="store_true", help="list the suite's MPC episodes the caches hold; run nothing")
    _backend_arguments(mp, "episodes")
    mp.set_defaults(run=_mpc)
    di = sub.add_parser("distill", help="clone a model-based baseline into an SB3 agent (behaviour cloning + DAgger)")
    di.add_argument("config", help="distillation YAML (see configs/distill/)")
    di.add_argument("--out", required=True, help="agent directory to write (must not exist)")
    di.add_argument("--seed", type=int, default=None, help="overrides the config's seed")
    di.add_argument("--quiet", action="store_true", help="no per-round lines")
    di.set_defaults(run=_distill)
    tu = sub.add_parser("tune", help="search hyperparameters with Optuna on the quick-suite score")
    tu.add_argument("config", help="base YAML config; its algorithm's search space overrides model_kwargs")
    tu.add_argument("overrides", nargs="*", help="key=value overrides of the base config")
    tu.add_argument("--trials", type=int, required=True, help="trials this worker runs")
    tu.add_argument("--storage", default=None,
                    help="journal file (default OUT/study.journal) or RDB URL shared by workers on many machines")
    tu.add_argument("--study", default=None, help="study name (default: the config's stem)")
    tu.add_argument("--out", default=None, help="folder for trials and best_config.yaml (default runs/tune_CONFIG)")
    tu.add_argument("--timesteps", type=int, default=None, help="training budget per trial (default: the config's)")
    tu.add_argument("--check-freq", type=int, default=100_000, help="timesteps between quick-suite checks")
    tu.add_argument("--suite", default=None, help="suite the checks run (default configs/benchmark_nominal.yaml)")
    tu.add_argument("--sampler-seed", type=int, default=None, help="seed of the TPE sampler (one worker)")
    tu.add_argument("--no-progress", action="store_true")
    tu.add_argument("--with-base", action="store_true",
                    help="first train the base config unchanged with the same budget and checks, as a trial of "
                         "the study (once), so that the best trial is compared with it")
    _backend_arguments(tu, "trials")
    tu.set_defaults(run=_tune)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args.run(args)
    except UserError as exc:  # bad input: one line; anything else is a bug and keeps its traceback
        print(f"vts-rl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vts-rl {args.command}: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
