"""``python3 -m sightline ...``: the ``sightline`` program.

Every command but ``campaign`` (``fly``, ``replay``, ``harris``, ``--help``, ``--version``) is the C++
program itself (bindings/cli), run inside this interpreter: the same options, output and exit codes
(0 success, a collision included; 2 bad input, nothing written; 1 internal error), because it is the
same code. Its figures are drawn by this interpreter's package. ``campaign`` lives here, on the
Python side with Dask, and the C++ ``sightline campaign`` lands here too: 0 when every run
completed (collisions are results), 2 for a bad campaign file or option (before any run), 1 when a
run or the engine failed, 130 on Ctrl-C (what finished is kept; rerun the same command to finish).
"""

import argparse
import os
import signal
import sys

import sightline


def _parser():
    parser = argparse.ArgumentParser(prog="sightline campaign",
                                     description="fly a Monte-Carlo campaign of sampled scenarios on Dask")
    parser.add_argument("campaign", help="campaign file (YAML, see scenarios/README.md), e.g. scenarios/encounters.yaml")
    parser.add_argument("--runs", type=_positive, metavar="N", help="fly the first N runs (default: the file's runs)")
    parser.add_argument("--out", help="output folder (default: campaigns/<name>/); a rerun skips the runs done there")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 "
                        "(default: a LocalCluster on this machine)")
    parser.add_argument("--workers", type=_positive, metavar="N", help="LocalCluster worker processes (default: cores)")
    parser.add_argument("--keep-runs", action="store_true", help="keep each run's folder under <out>/runs/")
    parser.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _positive(text):
    """--runs, --workers: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return value


def _campaign(argv):
    from .campaign import campaign, report

    args = _parser().parse_args(argv)
    try:
        if not args.quiet:
            print(f"Sightline campaign: {args.campaign}", flush=True)
        result = campaign(args.campaign, args.out, runs=args.runs, scheduler=args.scheduler, workers=args.workers,
                          keep_runs=args.keep_runs, figures=not args.no_figures, quiet=args.quiet)
        print(report(result))
        return 1 if result["errors"] else 0
    except (sightline.Error, ValueError) as e:
        print(f"sightline campaign: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("sightline campaign: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - the CLI's contract: anything else is an internal error
        print(f"sightline campaign: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1


def _program(argv):
    """The C++ program's command line, in this process. Ctrl-C ends it as it ends the program (the
    default signal action), since the flight runs without the interpreter's attention."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(sightline.__file__)))
    sys.stdout.flush()
    sys.stderr.flush()
    previous = signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        return sightline._sightline._run_cli(["sightline", *argv], package, sys.executable)
    finally:
        signal.signal(signal.SIGINT, previous)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    return _campaign(argv[1:]) if argv[:1] == ["campaign"] else _program(argv)


if __name__ == "__main__":
    sys.exit(main())
