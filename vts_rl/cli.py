"""The `vts-rl` command: one subcommand per job."""

from __future__ import annotations

import argparse
import sys


class UserError(Exception):
    """An error caused by the user's input: printed as one line, exit status 2."""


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

    import yaml

    from .training import Interrupted, load_config, train, validate_config

    if args.resume:
        run_dir = Path(args.resume)
        cfg_path = run_dir / "config.yaml"
        if not cfg_path.exists():
            raise UserError(f"--resume {run_dir}: not a run directory (config.yaml missing)")
        config = validate_config(yaml.safe_load(cfg_path.read_text()), origin=str(cfg_path))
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
        if args.seed is not None:
            overrides.append(f"seed={args.seed}")
        config = load_config(args.config, overrides)
        run_dir = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}_seed{config['seed']}"
        resume = False
    try:
        train(config, run_dir, command=sys.argv, resume=resume, progress_bar=not args.no_progress)
    except Interrupted:
        print(f"vts-rl train: interrupted; resume with: vts-rl train --resume {run_dir}", file=sys.stderr)
        raise SystemExit(130) from None
    print(run_dir)


def _train_seeds(args, seeds) -> None:
    """Train several seeds as parallel processes, one core's worth of threads each."""
    import os
    import subprocess
    from pathlib import Path

    base = Path(args.out) if args.out else Path("runs") / Path(args.config).stem
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    procs = []
    for seed in seeds:
        cmd = [sys.executable, "-m", "vts_rl.cli", "train", args.config, *args.overrides, "--seed", str(seed),
               "--out", str(base / f"seed_{seed}"), "--no-progress"]
        if args.timesteps is not None:
            cmd += ["--timesteps", str(args.timesteps)]
        procs.append((seed, subprocess.Popen(cmd, env=env)))
    failed = [seed for seed, p in procs if p.wait() != 0]
    if failed:
        raise UserError(f"seeds {failed} failed; see their output above")
    print(base)


DEFAULT_SUITE = "configs/benchmark_suite.yaml"


def _benchmark(args) -> None:
    import shlex
    from pathlib import Path

    from .benchmark import load_suite, run_suite, write_report

    suite_path = Path(args.suite)
    suite = load_suite(suite_path)
    if args.no_shipped_agents:
        suite["agents"] = []
    root = suite_path.resolve().parent.parent  # agent paths in a suite are relative to the project root

    def progress(done, total):
        if not args.quiet:
            print(f"\r  {done}/{total} episodes", end="", file=sys.stderr, flush=True)

    result = run_suite(suite, extra_agents=args.agents or (), root=root, progress=progress,
                       optimal_cache=args.optimal_cache, jobs=args.jobs, solve_progress=not args.quiet)
    if not args.quiet:
        print(file=sys.stderr)
    command = "vts-rl " + " ".join(shlex.quote(a) for a in (args.argv or []))
    print(write_report(args.out, suite, result, command=command))


def _optimal(args) -> None:
    """Solve (and cache) the optimal-control problems of a suite; print a summary table."""
    from pathlib import Path

    from .benchmark import load_suite, run_suite
    from .benchmark.suite import OPTIMAL

    suite = load_suite(Path(args.suite))
    if OPTIMAL not in suite["baselines"]:
        raise UserError(f"{args.suite}: baselines does not list {OPTIMAL!r}; nothing to solve")
    keep = {OPTIMAL, suite["optimal"]["tolerance"]}
    suite["baselines"] = [b for b in suite["baselines"] if b in keep]
    suite["agents"] = []
    result = run_suite(suite, optimal_cache=Path(args.out), jobs=args.jobs, solve_progress=True)
    print(f"{'purpose':8} {'scenario':10} {'reference':28} {'seed':>4} {'RMS bound':>10} {'energy [J]':>11} "
          f"{'replayed':>11} {'time [s]':>8}  status")
    for r in result.optimal + result.fronts:
        print(f"{r['purpose']:8} {r['scenario']:10} {r['reference']:28} {r['seed']:>4} {r['tolerance_rms_deg']:>10.4f} "
              f"{r['optimizer_energy_j']:>11.4f} {r['replay_energy_j']:>11.4f} {r['solve_time_s']:>8.1f}  "
              f"{r['solver_status']}")
    print(args.out)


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
    tr.set_defaults(run=_train)
    bm = sub.add_parser("benchmark", help="compare agents and the baseline; write a report")
    bm.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    bm.add_argument("--agents", nargs="*", default=[], help="extra agents: run dirs, agent dirs or model .zip")
    bm.add_argument("--no-shipped-agents", action="store_true", help="skip the suite's own agents")
    bm.add_argument("--out", required=True, help="report folder")
    bm.add_argument("--quiet", action="store_true")
    bm.add_argument("--optimal-cache", default=None, metavar="DIR",
                    help="folder for optimal-control solutions the shipped ones lack "
                         "(default $VTS_RL_OPTIMAL_CACHE or ~/.cache/vts_rl/optimal)")
    bm.add_argument("--jobs", type=int, default=None, help="worker processes for missing solves (default: cores)")
    bm.set_defaults(run=_benchmark)
    op = sub.add_parser("optimal", help="solve and cache the optimal-control problems of a suite")
    op.add_argument("--suite", default=DEFAULT_SUITE, help=f"suite YAML (default {DEFAULT_SUITE})")
    op.add_argument("--out", required=True, help="solution folder (a cache: solved cases are skipped)")
    op.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    op.set_defaults(run=_optimal)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args.run(args)
    except (UserError, ValueError, FileNotFoundError, FileExistsError, PermissionError) as exc:
        print(f"vts-rl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vts-rl {args.command}: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
