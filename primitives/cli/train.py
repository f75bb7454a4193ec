"""``primitives train``: train a primitive with TD3, DDPG or PPO, or resume an interrupted run.

primitives train [PRIMITIVE] [--algo td3|ddpg|ppo] [--preset thesis|tuned] [--steps N] [--seed S]
[--out DIR] [--world W] [--max-episode-steps N] [--env KEY=VALUE ...]
[--<hyperparameter> VALUE ...] [--register [--store DIR]]
primitives train --resume DIR [--register [--store DIR]]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from primitives.assignments import parse_key_values
from primitives.learners.catalog import LEARNERS, learner

DEFAULT_PRIMITIVE = "forward-to-goal"
DEFAULT_ALGO = "td3"
DEFAULT_PRESET = "tuned"
ALGOS = tuple(LEARNERS)
_OWN_FLAGS = {"seed": "--seed", "total_steps": "--steps"}
"""Hyperparameters with a flag of their own name."""


def _flag(name: str) -> str:
    return _OWN_FLAGS.get(name, "--" + name.replace("_", "-"))


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``train`` command."""
    parser = subparsers.add_parser(
        "train",
        help="train a primitive with TD3, DDPG or PPO (or resume a run)",
        description="Train a primitive's policy with TD3, DDPG or PPO from a preset, into a run directory with its "
        "config, metrics, checkpoints, best actor, plots and Rerun recording. Ctrl-C stops it; "
        "`--resume DIR` continues it exactly.",
    )
    parser.add_argument("primitive", nargs="?", default=None, help=f"primitive to train (default {DEFAULT_PRIMITIVE})")
    parser.add_argument("--algo", choices=ALGOS, default=None, help=f"learner (default {DEFAULT_ALGO})")
    parser.add_argument("--preset", default=None, help=f"hyperparameters: thesis or tuned (default {DEFAULT_PRESET})")
    parser.add_argument("--steps", type=int, default=None, metavar="N", help="environment steps (default: preset's)")
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="seed of every random stream (default 0)")
    parser.add_argument(
        "--out", type=Path, default=None, metavar="DIR", help="run directory (default runs/PRIMITIVE-ALGO-PRESET-sSEED)"
    )
    parser.add_argument("--world", default=None, help="world to train in (default: the primitive's training world)")
    parser.add_argument("--max-episode-steps", type=int, default=None, metavar="N", help="episode time limit")
    parser.add_argument(
        "--env", action="append", default=[], metavar="KEY=VALUE", help="extra env argument, e.g. goal_distance=2.0"
    )
    parser.add_argument("--resume", type=Path, default=None, metavar="DIR", help="continue the run in DIR")
    parser.add_argument("--register", action="store_true", help="export and register the best actor when done")
    parser.add_argument("--store", type=Path, default=None, metavar="DIR", help="artifact store for --register")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--sync-env", action="store_true",
        help="step the env and run the evaluations in this process (default on 2+ CPUs: each in a child "
             "process, beside the updates; TD3/DDPG)",
    )
    live = parser.add_mutually_exclusive_group()
    live.add_argument("--viewer", action="store_true",
                      help="spawn a Rerun viewer and stream the run to it as it trains (RUN/training.rrd is kept too)")
    live.add_argument("--connect", default=None, metavar="URL",
                      help="stream the run to a running Rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy")
    group = parser.add_argument_group("hyperparameters", "override the preset's value of any field (see config.json)")
    for name, doc in _field_docs("td3").items():
        if name not in _OWN_FLAGS:
            group.add_argument(_flag(name), dest=f"hp_{name}", default=None, metavar="VALUE", help=doc)
    ppo_group = parser.add_argument_group("PPO hyperparameters", "with --algo ppo (shared names above apply too)")
    for name, doc in _field_docs("ppo").items():
        if name not in _OWN_FLAGS and name not in _field_docs("td3"):
            ppo_group.add_argument(_flag(name), dest=f"hp_{name}", default=None, metavar="VALUE", help=doc)
    parser.set_defaults(func=handler)


def _field_docs(algo: str) -> dict[str, str]:
    return learner(algo).config_type().field_docs()


def _given_hyperparameters(args: argparse.Namespace) -> set[str]:
    every = {name for algo in LEARNERS for name in _field_docs(algo)}
    return {name for name in every - set(_OWN_FLAGS) if getattr(args, f"hp_{name}", None) is not None}


def _overrides(args: argparse.Namespace, algo: str | None = None) -> dict[str, Any]:
    """The hyperparameter flags given, parsed for ``algo``'s config; a flag of the other family is refused."""
    config_type = learner(algo or DEFAULT_ALGO).config_type()
    docs = config_type.field_docs()
    given = _given_hyperparameters(args)
    foreign = sorted(given - set(docs))
    if foreign and algo is not None:
        raise ValueError(
            f"{', '.join(_flag(n) for n in foreign)} do not apply to --algo {algo}; its hyperparameters are listed "
            "in `primitives train --help`"
        )
    values = {name: config_type.parse_value(name, getattr(args, f"hp_{name}")) for name in given & set(docs)}
    if args.seed is not None:
        values["seed"] = args.seed
    if args.steps is not None:
        values["total_steps"] = args.steps
    return values


def _check_resume_alone(args: argparse.Namespace) -> None:
    given = [flag for flag, value in (
        ("PRIMITIVE", args.primitive), ("--algo", args.algo), ("--preset", args.preset), ("--out", args.out),
        ("--world", args.world), ("--max-episode-steps", args.max_episode_steps), ("--env", args.env or None),
    ) if value is not None]
    given += [_flag(name) for name in sorted(_given_hyperparameters(args))]
    given += [flag for flag, value in (("--seed", args.seed), ("--steps", args.steps)) if value is not None]
    if given:
        raise ValueError(
            f"--resume continues {args.resume} with its own config.json; drop {', '.join(given)} "
            "(or start a new run with another --out)"
        )


def _run_algo(run_dir: Path) -> str:
    """The ``algo`` recorded in a run's config.json."""
    config = Path(run_dir) / "config.json"
    if not config.is_file():
        raise FileNotFoundError(f"{run_dir} is not a run directory: it has no config.json")
    try:
        return str(json.loads(config.read_text(encoding="utf-8"))["algo"])
    except (json.JSONDecodeError, KeyError) as error:
        raise ValueError(f"{config} is corrupt or has no 'algo' field: {error}") from error


def default_run_dir(primitive: str, algo: str, preset: str, seed: int) -> Path:
    """``runs/<primitive>-<algo>-<preset>-s<seed>``, relative to the working directory."""
    return Path("runs") / f"{primitive}-{algo}-{preset}-s{seed}"


def handler(args: argparse.Namespace) -> int:
    """Run ``primitives train``."""
    async_env = not args.sync_env and (os.cpu_count() or 1) >= 2
    if args.register:
        from primitives.atomic import check_writable
        from primitives.export import resolve_store_root

        check_writable(resolve_store_root(args.store))  # before training, not after it
    if args.resume is not None:
        _check_resume_alone(args)
        from primitives.runs.lifecycle import complete_finished_run

        if complete_finished_run(args.resume):
            print(f"{args.resume} had finished; wrote its missing plots and recording", file=sys.stderr)
            return 0
        algorithm = learner(_run_algo(args.resume))
        trainer = algorithm.trainer_type().resume(args.resume, **algorithm.options(async_env))
        print(f"resuming {trainer.layout.root} at step {trainer.step} of {trainer.hp.total_steps}", file=sys.stderr)
    else:
        primitive = args.primitive or DEFAULT_PRIMITIVE
        algo, preset = args.algo or DEFAULT_ALGO, args.preset or DEFAULT_PRESET
        algorithm = learner(algo)
        config = algorithm.resolve(
            primitive, preset, world=args.world, max_episode_steps=args.max_episode_steps,
            env_kwargs=parse_key_values(args.env, "--env"), **_overrides(args, algo),
        )
        out = args.out or default_run_dir(primitive, algo, preset, config.hyperparameters.seed)
        trainer = algorithm.trainer_type().create(config, out, **algorithm.options(async_env))
        hp = config.hyperparameters
        print(f"training {primitive} with {algo} ({preset}) for {hp.total_steps} steps into {out}", file=sys.stderr)
    if args.viewer or args.connect:
        from primitives.runs.recording import LiveRecording

        trainer.live = LiveRecording(trainer.layout, args.connect)
    try:
        best = trainer.run(progress=not args.no_progress)
    except KeyboardInterrupt:
        print(
            f"stopped at step {trainer.step}; the last checkpoint is step {trainer.checkpoint_step}. "
            f"Continue with: primitives train --resume {trainer.layout.root}",
            file=sys.stderr,
        )
        raise
    print(
        f"finished {trainer.layout.root}: best evaluation at step {best['step']}: mean reward "
        f"{best['mean_reward']:.2f} ± {best['std_reward']:.2f}, success {best['success_rate']:.0%}, "
        f"collisions {best['collision_rate']:.0%}"
    )
    if args.register:
        from primitives.cli.export import describe_registration
        from primitives.export import register_run, resolve_store_root

        manifest = register_run(trainer.layout.root, args.store)
        print(describe_registration(manifest, resolve_store_root(args.store)))
    else:
        print(f"export it with: primitives export {trainer.layout.root}")
    return 0
