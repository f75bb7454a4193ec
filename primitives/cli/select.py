"""``primitives select RUN_DIR --by RULE``: choose a finished run's actor again among those it evaluated."""

from __future__ import annotations

import argparse
from pathlib import Path

from primitives.learners.config import SELECTIONS


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``select`` command."""
    parser = subparsers.add_parser(
        "select",
        help="choose a finished run's actor again by another rule (no retraining)",
        description="Apply the selection rule RULE to RUN_DIR's evaluations and make the actor it keeps the "
        "run's best (the run must have kept every evaluated actor: --keep-evaluated-actors true). The chosen "
        "actor is evaluated again on the run's evaluation episodes and must score what it scored in training.",
    )
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a finished TD3 or DDPG run directory")
    parser.add_argument("--by", required=True, choices=SELECTIONS, metavar="RULE",
                        help=f"the selection rule: one of {', '.join(SELECTIONS)} (see select_by)")
    parser.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Run ``primitives select``."""
    from primitives.learners.reselect import reselect

    result = reselect(args.run_dir, args.by)
    print(f"{args.run_dir}: best actor now step {result['step']} by {args.by}: mean reward "
          f"{result['mean_reward']:.2f}, arrived {result['success_rate']:.0%}, "
          f"collisions {result['collision_rate']:.0%}")
    return 0
