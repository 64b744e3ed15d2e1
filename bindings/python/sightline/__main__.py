"""``python3 -m sightline fly|campaign ...``: the ``sightline fly`` and ``sightline campaign`` commands.

``fly`` has the same options, defaults and exit codes as the C++ CLI (bindings/cli/fly_command.cpp):
0 for a completed flight (a collision is a result), 2 for bad input (the error on stderr, nothing
written), 1 for an internal error. ``campaign`` is where the C++ program's ``sightline campaign``
lands (Dask lives on the Python side): 0 when every run completed (collisions are results), 2 for a
bad campaign file or option (before any run), 1 when a run or the engine failed, 130 on Ctrl-C
(what finished is kept; rerun the same command to finish).
"""

import argparse
import math
import os
import pathlib
import sys
import time

import sightline


def _default_run_folder(name):
    """runs/<scenario>-<local time>/, with a counter when two runs start in the same second."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    folder = pathlib.Path("runs") / f"{name}-{stamp}"
    i = 2
    while folder.exists():
        folder, i = pathlib.Path("runs") / f"{name}-{stamp}-{i}", i + 1
    return folder


class _Progress:
    """A progress line: rewritten in place on a terminal, plain lines (at events and every 5 simulated
    seconds) otherwise."""

    def __init__(self, quiet):
        self.quiet, self.terminal = quiet, sys.stderr.isatty()
        self.next_time, self.written = 0.0, False

    def __call__(self, p):
        line = f"frame {p['frame']:5d}  t {p['time']:6.2f} s  {p['fps']:5.1f} fps  {p['message']}"
        if self.terminal:
            sys.stderr.write(f"\r\033[K{line}" + ("\n" if p["event"] else ""))
            self.written = not p["event"]
        elif p["event"] or p["frame"] == 0 or p["time"] >= self.next_time:
            sys.stderr.write(line + "\n")
            if p["time"] >= self.next_time:
                self.next_time = math.floor(p["time"] / 5 + 1) * 5
        sys.stderr.flush()

    def finish(self):
        if self.written:
            sys.stderr.write("\n")


def _number(value, digits):
    """A summary figure as the CLI prints it; "n/a" where the JSON has null (no data, not finite)."""
    return "n/a" if value is None else f"{value:.{digits}f}"


def _paragraph(s):
    """The one-paragraph summary the CLI prints."""
    backend = (s.get("run") or {}).get("backend", "?")
    f = s.get("features") or {}
    text = (
        f"Flew {s['frames']} frames ({_number(s.get('duration_s'), 1)} s simulated) at {_number(s.get('fps'), 1)} "
        f"frames/s on {backend}: {'COLLIDED with an obstacle' if s['collided'] else 'no collision'}, "
        f"{'reached the final waypoint' if s['reached_final_waypoint'] else 'did NOT reach the final waypoint'}; "
        f"closest approach to an obstacle {_number(s.get('min_clearance_m'), 1)} m. "
        f"Localised {f.get('localized', 0)} features: {_number(100 * (f.get('outlier_fraction') or 0), 1)}% "
        f"outliers, median error {_number(f.get('median_error_m'), 2)} m. "
    )
    for a in s.get("avoidance") or []:
        text += (f"Avoided an obstacle {a['direction']} at {_number(a.get('orbit_radius_m'), 1)} m from "
                 f"t = {_number(a.get('began_s'), 1)} s")
        if a.get("resumed_s") is not None:
            text += f", resumed the path at t = {_number(a['resumed_s'], 1)} s"
        text += ". "
    c, t = s.get("cylinder"), s.get("cylinder_truth")
    if c:
        truth = (f"({_number(t['center_n'], 1)}, {_number(t['center_e'], 1)}) radius {_number(t['radius'], 1)} m"
                 if t else "none")
        text += (f"Its cylinder: centre ({_number(c['center_n'], 1)}, {_number(c['center_e'], 1)}) radius "
                 f"{_number(c['radius'], 1)} m (truth of the same features: {truth}).")
    return text.rstrip()


def _environment(threads):
    if threads:
        sightline.set_num_threads(threads)
    try:
        opencl = sightline.opencl_device()
    except RuntimeError as e:
        opencl = f"none ({e})"
    return (f"  threads     {sightline.num_threads()}\n"
            f"  backends    {', '.join(sightline.backends())}\n"
            f"  SIMD        {', '.join(sightline.simd_targets())} (running {sightline.simd_target()})\n"
            f"  OpenCL      {opencl}\n")


def _fly(args):
    scenario = args.scenario
    if scenario is not None and not os.path.isfile(scenario):
        raise sightline.Error(f"scenario {scenario} does not exist")
    overrides = list(args.set)
    shown = sightline.scenario(scenario, overrides=overrides)  # bad input fails here, before any folder
    if args.backend not in ("auto", "scalar", "simd", "opencl"):
        raise sightline.Error(f"backend '{args.backend}' is not one of: auto, scalar, simd, opencl")
    if args.backend != "auto" and args.backend not in sightline.backends():
        raise sightline.BackendUnavailableError(f"backend '{args.backend}' is not available here: "
                                                f"{sightline.opencl_unavailable_reason()}")
    out = pathlib.Path(args.out) if args.out else _default_run_folder(shown["name"])
    if not args.quiet:
        camera = shown.get("camera") or {}
        print(f"Sightline fly: scenario {shown['name']} ({scenario or '<built-in>'}), seed {shown.get('seed')}")
        print(f"  camera      {camera.get('width')}x{camera.get('height')} at {camera.get('frame_rate')} frames/s")
        print(_environment(args.threads), end="")
        print(f"  running     {args.backend}\n", flush=True)
    progress = _Progress(args.quiet)
    try:
        summary = sightline.simulate(scenario, out, backend=args.backend, threads=args.threads,
                                     video=not args.no_video, progress=None if args.quiet else progress,
                                     overrides=overrides)
    finally:
        progress.finish()
    if not args.no_figures:
        later = f"draw them later with: python3 -m sightline.figures {out}"
        try:
            paths = sightline.figures(out)
            if not args.quiet:
                print("\n".join(f"figure: {p}" for p in paths))
        except ImportError:
            print(f"figures: not drawn (is python3-matplotlib installed?); {later}")
    files = "summary.json, trajectory.csv, features.csv, cylinders.csv" + ("" if args.no_video else ", overlay.mp4")
    files += "" if args.no_figures else ", figures/*.png"
    print(f"\n{_paragraph(summary)}\n\nResults in {out}/ ({files})")
    return 0


def _thread_count(text):
    """--threads: an integer in [0, 1024], as the CLI checks it."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 1024:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 1024], got {text!r}")
    return value


def _parser():
    parser = argparse.ArgumentParser(prog="python3 -m sightline",
                                     description="Sightline: vision-based obstacle avoidance for small UAVs")
    commands = parser.add_subparsers(dest="command", required=True)
    fly = commands.add_parser("fly", help="fly a scenario in closed loop and write its run folder")
    fly.add_argument("scenario", nargs="?", help="scenario file (YAML, see scenarios/README.md). Default: the "
                     "built-in reproduction of the reference paper's experiment")
    fly.add_argument("--out", help="output folder (default: runs/<scenario>-<time>/)")
    fly.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scenario field: key.path=value (repeatable), e.g. camera.width=320")
    fly.add_argument("--backend", default="auto", help="kernel backend: auto, scalar, simd or opencl")
    fly.add_argument("--threads", type=_thread_count, default=0, metavar="N",
                     help="threads for the CPU backends and the renderer (0: all cores)")
    fly.add_argument("--no-video", action="store_true", help="do not write the overlay video")
    fly.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    fly.add_argument("--quiet", action="store_true", help="no progress lines")

    campaign = commands.add_parser("campaign", help="fly a Monte-Carlo campaign of sampled scenarios on Dask")
    campaign.add_argument("campaign", help="campaign file (YAML, see scenarios/README.md), e.g. scenarios/encounters.yaml")
    campaign.add_argument("--runs", type=_positive, metavar="N", help="fly the first N runs (default: the file's runs)")
    campaign.add_argument("--out", help="output folder (default: campaigns/<name>/); a rerun skips the runs done there")
    campaign.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 "
                          "(default: a LocalCluster on this machine)")
    campaign.add_argument("--workers", type=_positive, metavar="N", help="LocalCluster worker processes (default: cores)")
    campaign.add_argument("--keep-runs", action="store_true", help="keep each run's folder under <out>/runs/")
    campaign.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    campaign.add_argument("--quiet", action="store_true", help="no progress bar")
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


def _campaign(args):
    from .campaign import campaign, report

    if not args.quiet:
        print(f"Sightline campaign: {args.campaign}", flush=True)
    result = campaign(args.campaign, args.out, runs=args.runs, scheduler=args.scheduler, workers=args.workers,
                      keep_runs=args.keep_runs, figures=not args.no_figures, quiet=args.quiet)
    print(report(result))
    return 1 if result["errors"] else 0


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        return _campaign(args) if args.command == "campaign" else _fly(args)
    except (sightline.Error, ValueError) as e:
        print(f"sightline {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sightline {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - the CLI's contract: anything else is an internal error
        print(f"sightline {args.command}: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
