"""``primitives sweep``: train every run of a sweep file on Ray Tune, locally or on a cluster.

primitives sweep SWEEP.toml [--address auto|HOST:PORT] [--resume] [--storage PATH_OR_URI] [--cpus N]
[--max-concurrent N]
"""

from __future__ import annotations

import argparse
import sys

from primitives.sweep.parser import load_sweep


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` command."""
    from primitives.sweep.runner import DEFAULT_STORAGE, SWEEP_EXTRA

    parser = subparsers.add_parser(
        "sweep",
        help="train seeds x presets x hyperparameters of a sweep file on Ray Tune",
        description="Train every run a sweep file names (algorithms x presets x seeds x search space), one trial "
        "per core on this machine or on a Ray cluster (--address). Each trial is an ordinary run directory "
        "(STORAGE/NAME/runs/<trial>) that `primitives export` and `primitives train --resume` read. "
        f"Needs the {SWEEP_EXTRA!r} extra (Ray Tune). See primitives/sweep/parser.py for the file format.",
    )
    parser.add_argument("sweep", help="the sweep file (TOML), e.g. sweeps/tuned_seeds.toml")
    parser.add_argument("--address", default=None, metavar="auto|HOST:PORT",
                        help="run on an existing Ray cluster (started by `ray start`); default: Ray on this machine")
    parser.add_argument("--resume", action="store_true",
                        help="restore the interrupted sweep: finished trials are kept, the others resume from "
                        "their checkpoints")
    parser.add_argument("--storage", default=str(DEFAULT_STORAGE), metavar="PATH_OR_URI",
                        help=f"where the sweep lives, as STORAGE/NAME: a directory every machine sees, or an "
                        f"object-store URI (default {DEFAULT_STORAGE})")
    parser.add_argument("--cpus", type=int, default=None, metavar="N",
                        help="CPUs of the Ray started on this machine (default: all); ignored with --address")
    parser.add_argument("--max-concurrent", type=int, default=None, metavar="N",
                        help="most trials at once (default: the file's, else as many as the CPUs allow)")
    parser.add_argument("--refresh", type=float, default=15.0, metavar="S",
                        help="seconds between refreshes of the trial lines (default 15)")
    parser.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``primitives sweep``; exits 1 when a trial failed or the sweep was interrupted."""
    from primitives.sweep.runner import SweepOptions, require_ray, run_sweep
    from primitives.sweep.summary import describe_outcome

    sweep = load_sweep(args.sweep)  # refused before Ray starts
    require_ray()
    for flag, value in (("--cpus", args.cpus), ("--max-concurrent", args.max_concurrent)):
        if value is not None and value < 1:
            raise ValueError(f"{flag} must be an integer >= 1, got {value}")
    verb = "resuming" if args.resume else "starting"
    print(f"{verb} sweep {sweep.name!r}: {sweep.trial_count()} runs of {sweep.primitive} "
          f"({', '.join(sweep.algos)} x {', '.join(sweep.presets)} x seeds {list(sweep.seeds)}"
          f"{' x ' + ', '.join(d.name for d in sweep.search) if sweep.search else ''}) "
          f"into {args.storage}/{sweep.name}",
          file=sys.stderr)
    options = SweepOptions(storage=args.storage, address=args.address, resume=args.resume, cpus=args.cpus,
                           max_concurrent=args.max_concurrent, progress_interval=args.refresh)
    outcome = run_sweep(sweep, options)
    print(describe_outcome(outcome, sweep))
    stopped_early = sweep.scheduler is not None and len(outcome.trial_states) == outcome.trial_count
    return 0 if outcome.complete or (stopped_early and not outcome.errors) else 1
