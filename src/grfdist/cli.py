"""Command line: ``grfdist demo``, ``grfdist strategies``, ``grfdist --version``."""

from __future__ import annotations

import argparse
import sys

import pandas as pd

from . import __version__
from .registry import available_strategies, solve, strategy_class


def _demo(_args) -> int:
    from .examples import double_support_transfer
    from .metrics import summary_table

    problem = double_support_transfer()
    solutions = [solve(problem, name) for name in available_strategies()
                 if strategy_class(name).supports(problem.n_contacts)]
    table = summary_table(problem, solutions)
    print(f"grfdist {__version__}: one double-support phase, {problem.n_samples} samples, "
          f"mass {problem.mass:g} kg, load passing from foot {problem.names[1]} to {problem.names[0]}")
    with pd.option_context("display.width", 200, "display.max_columns", None,
                           "display.float_format", "{:.4g}".format):
        print(table.set_index("strategy").T.to_string())
    return 0


def _strategies(_args) -> int:
    rows = []
    for name in available_strategies():
        cls = strategy_class(name)
        contacts = "any" if cls.max_contacts is None else f"<= {cls.max_contacts}"
        params = ", ".join(f"{k}={v!r}" for k, v in cls.parameters().items())
        rows.append({"name": name, "summary": cls.summary, "contacts": contacts, "parameters": params})
    with pd.option_context("display.width", 250, "display.max_colwidth", 120):
        print(pd.DataFrame(rows).to_string(index=False))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="grfdist", description=__doc__)
    parser.add_argument("--version", action="version", version=f"grfdist {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="compare every strategy on a built-in double-support phase"
                   ).set_defaults(func=_demo)
    sub.add_parser("strategies", help="list the registered strategies").set_defaults(func=_strategies)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
