"""Command line of grfdist.

    grfdist run [CONFIG] [--out DIR] [--set KEY=VALUE ...] [--quiet] [--debug]
    grfdist check CONFIG [--set KEY=VALUE ...]
    grfdist strategies
    grfdist inspect PATH...
    grfdist calibrate CONFIG --strategy NAME [--out params.yaml]
    grfdist --version
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys

log = logging.getLogger("grfdist")


def _run(args) -> int:
    from .experiment.runner import run_experiment
    result = run_experiment(args.config, overrides=args.set or [], out_dir=args.out,
                            progress=not args.quiet and sys.stderr.isatty(),
                            dask_address=args.dask_address)
    if not args.quiet:  # a few columns in 100 characters; every column is in the folder's tables
        from .experiment.terminal import result_table
        print(result_table(result))
        print(f"results in {result.out_dir}/ ({result.timings.get('total', 0.0):.1f} s)")
    if result.failed:
        which = ", ".join(repr(k) for k in result.failed)
        reasons = "; ".join(result.failed.values()) if len(result.failed) == 1 else \
            "; ".join(f"{k}: {v}" for k, v in result.failed.items())
        noun = "strategy" if len(result.failed) == 1 else "strategies"
        print(f"grfdist: error: {noun} {which} failed: {reasons} (the other strategies' results "
              f"are in {result.out_dir}/)", file=sys.stderr)
        return 1
    return 0


def _check(args) -> int:
    from .experiment.config import load_config
    cfg, raw = load_config(args.config, args.set or [])
    points = 0
    if cfg.sweep:  # each point validated as run would
        from .experiment.sweep_plan import sweep_points
        points = len(sweep_points(cfg, raw))
    notes = []
    if cfg.data is not None:  # the files' headers, as run would read them
        from .experiment.data_check import check_data
        notes = check_data(cfg)
    kind = f"{cfg.motion.source} motion" if cfg.motion else "validation on recorded data"
    print(f"{args.config}: valid ({kind}"
          + (f", sweep of {points} points" if points else "") + ")")
    for note in notes:
        print(f"  note: {note}")
    return 0


def _strategies(_args) -> int:
    from .registry import available_strategies, strategy_class
    rows = []
    for name in available_strategies():
        cls = strategy_class(name)
        contacts = "any" if cls.max_contacts is None else f"<= {cls.max_contacts}"
        params = ", ".join(f"{k}={v!r}" for k, v in cls.parameters().items())
        frames = "flat coplanar" if cls.assumes_flat_coplanar else "any"
        rows.append({"name": name, "summary": cls.summary, "contacts": contacts, "frames": frames,
                     "parameters": params})
    print(_text_table(rows))
    return 0


def _text_table(rows: list[dict]) -> str:
    """Rows of equal keys as right-aligned text columns under their keys (no pandas: it
    would be most of the command's start-up)."""
    if not rows:
        return ""
    keys = list(rows[0])
    widths = {k: max(len(k), *(len(str(r[k])) for r in rows)) for k in keys}
    lines = [" ".join(k.rjust(widths[k]) for k in keys)]
    lines += [" ".join(str(r[k]).rjust(widths[k]) for k in keys) for r in rows]
    return "\n".join(lines)


def _calibrate(args) -> int:
    from .experiment.calibrate import main as calibrate_main
    return calibrate_main(args)


def _inspect(args) -> int:
    from .human.recordings.inspect import inspect_paths, suggested_yaml
    from .human.recordings.readers import ReaderError
    try:
        report, config = inspect_paths(args.paths)
    except (OSError, ReaderError) as exc:  # a path or file it cannot describe: bad input
        print(f"grfdist: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    print(report)
    todo = "fill in the mass, check the feet" if "mass" in config["data"] else "check the feet and masses"
    print(f"\n# a configuration for `grfdist run` ({todo}):")
    print(suggested_yaml(config), end="")
    return 0


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, ``grfdist: error: ...``, and
    exit status 2, like every other bad input (``--help`` shows the usage)."""

    def error(self, message):
        command = self.prog.partition(" ")[2]
        self.exit(2, f"grfdist: error: {command + ': ' if command else ''}{_one_line(message)} "
                  f"(see {self.prog} --help)\n")


class _Version(argparse.Action):
    """``--version``: ``grfdist VERSION`` on stdout, exit 0; the version is read only when
    asked for (:mod:`importlib.metadata` would be a good part of ``--help``'s start-up)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from .version import __version__
        print(f"grfdist {__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="grfdist", description="Ground-reaction-force distribution "
                                     "strategies compared on the same equilibrium equations.")
    parser.add_argument("--version", action=_Version, nargs=0, default=argparse.SUPPRESS,
                        help="show program's version number and exit")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logging")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run an experiment (default: the packaged default experiment, configs/default.yaml)")
    run.add_argument("config", nargs="?", default=None, help="YAML experiment configuration")
    run.add_argument("--out", default=None, help="result folder (default: results/<name>/)")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a config key")
    run.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    run.add_argument("--dask-address", default=None, metavar="ADDRESS",
                     help="dask scheduler of a sweep (a config file may only name one on this machine)")
    run.set_defaults(func=_run)
    check = sub.add_parser("check", help="validate a configuration without running it")
    check.add_argument("config")
    check.add_argument("--set", action="append", metavar="KEY=VALUE")
    check.set_defaults(func=_check)
    sub.add_parser("strategies", help="list the registered strategies").set_defaults(func=_strategies)
    inspect = sub.add_parser("inspect", help="describe marker and force files and suggest a data: section")
    inspect.add_argument("paths", nargs="+", metavar="PATH", help="a .trc, .mot or .sto file, or a folder")
    inspect.set_defaults(func=_inspect)
    cal = sub.add_parser("calibrate", help="fit a strategy's declared parameters on a lab's own "
                         "plate trials, held out by subject")
    cal.add_argument("config", help="YAML configuration with a data: section")
    cal.add_argument("--strategy", required=True)
    cal.add_argument("--out", default="params.yaml")
    cal.add_argument("--points", type=int, default=5, help="values per parameter and pass")
    cal.add_argument("--set", action="append", metavar="KEY=VALUE")
    cal.set_defaults(func=_calibrate)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (one line, status 2)
        return exc.code if isinstance(exc.code, int) else 2
    quiet = getattr(args, "quiet", False)
    logging.basicConfig(level=logging.DEBUG if args.debug else logging.WARNING if quiet else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s")
    previous = _exit_on_sigterm()
    try:
        return args.func(args)
    except MemoryError as exc:
        if args.debug:
            raise
        print(f"grfdist: error: out of memory ({_one_line(exc)}); shorten the motion or raise dt",
              file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        if args.debug:
            raise
        print("grfdist: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of the output went away (`grfdist inspect . | head`)
        _silence_stdout()
        return 128 + 13  # as if killed by SIGPIPE
    except SystemExit as exc:
        if exc.code == 128 + signal.SIGTERM:  # from _exit_on_sigterm
            print("grfdist: terminated", file=sys.stderr)
        raise
    except _expected_errors() as exc:  # evaluated only when an Exception was raised
        if args.debug:
            raise
        print(f"grfdist: error: {_one_line(exc)}", file=sys.stderr)
        return 1 if isinstance(exc, _run_failure()) else 2
    except Exception as exc:  # a bug: still one line, the traceback with --debug
        if args.debug:
            raise
        print(f"grfdist: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return 3
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _expected_errors() -> tuple[type[Exception], ...]:
    """The errors grfdist raises on purpose, one line each: bad input (exit status 2),
    except a :class:`~grfdist.experiment.results.RunFailure` (1)."""
    from .errors import GrfdistError
    return (GrfdistError,)


def _run_failure() -> type[Exception]:
    """Imported when an error is being handled: the experiment layer is not needed by
    ``strategies`` or ``inspect``."""
    from .experiment.results import RunFailure
    return RunFailure


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that flushing it at exit raises nothing more."""
    import os
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _exit_on_sigterm():
    """Turn SIGTERM into SystemExit(143) so staging folders and sweep workers are
    cleaned up; returns the previous handler (None off the main thread)."""
    def terminated(signum, frame):
        raise SystemExit(128 + signum)
    try:
        return signal.signal(signal.SIGTERM, terminated)
    except ValueError:
        return None


if __name__ == "__main__":
    sys.exit(main())
