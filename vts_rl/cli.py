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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vts-rl", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures", help="write PNG reproductions of the paper's figures")
    fig.add_argument("--out", required=True, help="output folder")
    fig.add_argument("--only", default=None, help="comma-separated subset, e.g. fig3,fig5")
    fig.set_defaults(run=_figures)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.run(args)
    except (UserError, ValueError, FileNotFoundError, PermissionError) as exc:
        print(f"vts-rl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vts-rl {args.command}: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
