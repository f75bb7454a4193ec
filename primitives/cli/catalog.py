"""``primitives list`` and ``primitives show NAME[@VERSION]``: what the store holds."""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import textwrap
from typing import Any

from primitives.cli.export import add_store_argument


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``list`` and ``show`` commands."""
    listing = subparsers.add_parser(
        "list",
        help="list registered primitives and their exported versions",
        description="Every registered primitive and every exported version, with its evaluation.",
    )
    add_store_argument(listing)
    listing.set_defaults(func=list_handler)

    show = subparsers.add_parser(
        "show",
        help="print an exported version's manifest",
        description="Print the manifest of NAME@VERSION (default: the latest version) and check its hash; a "
        "primitive not exported yet prints its goal, conditions and worlds.",
    )
    show.add_argument("ref", metavar="NAME[@VERSION]", help="e.g. forward-to-goal or forward-to-goal@3")
    show.add_argument("--json", action="store_true", help="print the manifest as JSON")
    add_store_argument(show)
    show.set_defaults(func=show_handler)


def list_handler(args: argparse.Namespace) -> int:
    """Run ``primitives list``."""
    from primitives.export import ArtifactStore
    from primitives.registry import get_spec, primitive_names
    from primitives.tables import format_table

    store = ArtifactStore(args.store)
    index = store.index()
    rows = [["PRIMITIVE", "VERSION", "ALGO", "PRESET", "SEED", "STEPS", "MEAN REWARD", "SUCCESS", "CREATED"]]
    for name in sorted(set(primitive_names()) | set(index)):
        versions = index.get(name, {})
        if not versions:
            rows.append([name, "-", "", "", "", "", "", "", "(not exported yet)"])
        for version, entry in sorted(versions.items()):
            rows.append(
                [
                    name,
                    str(version),
                    entry["algorithm"],
                    entry["preset"],
                    str(entry["seed"]),
                    str(entry["training_steps"]),
                    f"{entry['mean_reward']:.2f} ± {entry['std_reward']:.2f}",
                    f"{entry['success_rate']:.0%}",
                    entry["created"].replace("T", " ")[:16],
                ]
            )
    print(f"store: {store.root}")
    print(format_table(rows[0], rows[1:]))
    for name in primitive_names():
        print()
        print(format_spec(get_spec(name), sorted(index.get(name, {}))))
    return 0


def format_spec(spec, versions: list) -> str:
    """A registered primitive as readable lines: its goal, conditions, worlds and exported versions."""
    if spec.goal is not None:
        goal = f"{{ {spec.goal.describe()} }}, relative to the car's pose when it starts"
    else:
        goal = '{ ahead = M }, { point = [X, Y] } or "world": a goal point'
    rows = [
        ("goal", goal),
        ("frame", spec.frame),
        ("initiation", _conditions([c.to_dict() for c in spec.initiation])),
        ("success", _conditions([c.to_dict() for c in spec.success])),
        ("termination", _conditions([c.to_dict() for c in spec.termination])),
        ("trains in", f"{spec.train_world} (preset tuned: {spec.run_setup('tuned')[0]})"),
        ("evaluated in", ", ".join(spec.transfer_worlds)),
        ("scripted", spec.baseline.__name__ if spec.baseline is not None else "none"),
        ("versions", ", ".join(map(str, versions)) or "none exported yet"),
    ]
    return _aligned(f"{spec.name}: {spec.description}", rows)


def _aligned(title: str, rows: list[tuple[str, Any]]) -> str:
    """``title``, then each ``(key, value or [values])`` as aligned, indented lines."""
    width = max(len(key) for key, _ in rows)
    lines = [title]
    for key, value in rows:
        values = value if isinstance(value, list) else [value]
        lines += [f"  {(key if i == 0 else '').ljust(width)}  {v}" for i, v in enumerate(values)]
    return "\n".join(lines)


def _conditions(conditions: list[dict[str, Any]]) -> list[str]:
    return [
        f"{c['quantity']} {c['op']} {c['value']:g}" + (f"  ({c['description']})" if c.get("description") else "")
        for c in conditions
    ] or ["none"]


def _goal_value(manifest: dict[str, Any]) -> str:
    feature = manifest.get("goal_feature", "distance")
    line = f"obs[7] is the goal {feature} ({'rad' if feature == 'heading-error' else 'm'})"
    goal = manifest.get("goal")
    if goal:
        sign = "±" if goal["signed"] else ""
        line += f"; task files give {goal['key']} = {sign}{goal['low']:g} to {sign}{goal['high']:g} {goal['unit']}"
    return line


def format_manifest(manifest: dict[str, Any], integrity: str) -> str:
    """A manifest as aligned, readable lines; ``integrity`` says whether actor.onnx matched its sha256."""
    obs, action, onnx_info, evaluation = (
        manifest["observation"],
        manifest["action"],
        manifest["onnx"],
        manifest["evaluation"],
    )
    run = manifest["source_run"]
    sensor = obs["sensor"]
    slices = textwrap.wrap(", ".join(f"{name} [{a}:{b}]" for name, (a, b) in obs["slices"].items()), 80)
    bounds = ", ".join(
        f"{n} [{lo:g}, {hi:g}]" for n, lo, hi in zip(action["names"], action["low"], action["high"], strict=True)
    )
    rows = [
        ("description", manifest["description"]),
        ("created", f"{manifest['created']} by diffdrive-primitives {manifest['package_version']}"),
        (
            "training",
            f"{manifest['algorithm']}, preset {manifest['preset']}, seed {manifest['seed']}, "
            f"{manifest['training_steps']} steps of {run['total_steps']} in world {run['world']!r}",
        ),
        ("source run", run["path"]),
        (
            "evaluation",
            f"step {evaluation['step']}: mean reward {evaluation['mean_reward']:.2f} ± "
            f"{evaluation['std_reward']:.2f} over {len(evaluation['episode_rewards'])} episodes, "
            f"success {evaluation['success_rate']:.0%}, collisions {evaluation['collision_rate']:.0%}",
        ),
        ("control rate", f"{manifest['control_rate_hz']:g} Hz"),
        ("observation", f"({obs['size']},) {obs['dtype']}, {obs['frame']}"),
        ("  slices", slices),
        (
            "  lidar",
            f"{sensor.get('beams')} beams, {sensor.get('field_of_view_deg')}° field of view, "
            f"{sensor.get('min_range_m')}-{sensor.get('max_range_m')} m",
        ),
        ("  hash", obs["hash"]),
        ("  goal value", _goal_value(manifest)),
        ("action", f"({action['size']},) {action['dtype']}: {bounds}"),
        ("initiation", _conditions(manifest["initiation"])),
        ("termination", _conditions(manifest["termination"])),
        ("success", _conditions(manifest["success"])),
        (
            "onnx",
            f"{onnx_info['file']}, opset {onnx_info['opset']}, {onnx_info['input']} (batch, {obs['size']}) "
            f"-> {onnx_info['output']} (batch, {action['size']})",
        ),
        ("  sha256", f"{onnx_info['sha256']} ({integrity})"),
        (
            "  parity",
            ", ".join(f"{name} {err:.1e}" for name, err in onnx_info["parity"].items()) + " max |onnxruntime - torch|",
        ),
    ]
    return _aligned(f"{manifest['primitive']}@{manifest['version']}", rows)


def show_handler(args: argparse.Namespace) -> int:
    """Run ``primitives show``; exits 1 when actor.onnx does not match its recorded sha256."""
    from primitives.export import ArtifactStore
    from primitives.registry import get_spec

    store = ArtifactStore(args.store)
    if "@" not in args.ref and not store.index().get(args.ref) and not args.json:
        print(format_spec(get_spec(args.ref), []))  # registered but not exported: its spec alone
        return 0
    name, version = store.resolve(args.ref)
    manifest = store.manifest(f"{name}@{version}")
    onnx_path = store.version_dir(name, version) / manifest["onnx"]["file"]
    digest = hashlib.sha256(onnx_path.read_bytes()).hexdigest() if onnx_path.is_file() else None
    ok = digest == manifest["onnx"]["sha256"]
    if args.json:
        print(json.dumps(manifest, indent=2))
        if not ok:
            print(f"primitives show: {onnx_path} does not match the manifest's sha256", file=sys.stderr)
    else:
        integrity = (
            "verified" if ok else f"MISMATCH: {onnx_path} " + (f"has sha256 {digest}" if digest else "is missing")
        )
        print(format_manifest(manifest, integrity))
    return 0 if ok else 1
