"""``primitives export RUN_DIR [--store DIR]``: register a finished run's best actor in the store."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

STORE_HELP = "artifact store directory (default: $PRIMITIVES_STORE, else the project's exports/, else ./exports)"


def add_store_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--store DIR`` option shared by export, list and show."""
    parser.add_argument("--store", type=Path, default=None, metavar="DIR", help=STORE_HELP)


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``export`` command."""
    parser = subparsers.add_parser(
        "export",
        help="export a finished run's best actor to ONNX and register it",
        description="Export RUN_DIR's best actor (TD3, DDPG or PPO) to ONNX, check it, and add it to the store "
        "as the next version of its primitive.",
    )
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a finished training run directory")
    add_store_argument(parser)
    parser.set_defaults(func=handler)


def describe_registration(manifest: dict[str, Any], store_root: Path) -> str:
    """Lines telling what ``register_run`` produced (also printed by ``train --register``)."""
    evaluation, onnx_info = manifest["evaluation"], manifest["onnx"]
    parity = ", ".join(f"{err:.1e} ({name})" for name, err in onnx_info["parity"].items())
    version_dir = store_root / manifest["primitive"] / str(manifest["version"])
    return "\n".join(
        [
            f"registered {manifest['primitive']}@{manifest['version']} from {manifest['source_run']['path']}",
            f"  {manifest['algorithm']} (preset {manifest['preset']}), seed {manifest['seed']}, "
            f"{manifest['training_steps']} steps; mean reward {evaluation['mean_reward']:.2f} "
            f"± {evaluation['std_reward']:.2f}, success {evaluation['success_rate']:.0%}, "
            f"collisions {evaluation['collision_rate']:.0%}",
            f"  max |onnxruntime - torch| {parity}; sha256 {onnx_info['sha256'][:16]}…",
            f"  -> {version_dir}",
        ]
    )


def handler(args: argparse.Namespace) -> int:
    """Run ``primitives export``."""
    from primitives.export import register_run, resolve_store_root

    store_root = resolve_store_root(args.store)
    manifest = register_run(args.run_dir, store_root)
    print(describe_registration(manifest, store_root))
    return 0
