"""The manifest: an exported primitive's contract, written beside ``actor.onnx`` as ``manifest.json``.

format            manifest format (1)
primitive         registry name, e.g. "forward-to-goal"
version           integer, 1, 2, ... per primitive, never reused
description       the spec's one line
created           UTC time of the export (ISO 8601)
observation       size, dtype, named slices [start, stop), frame, sensor (lidar beams, field of
                  view, range) and "hash" (sha256 of the rest, see ``contract.spec_hash``)
control_rate_hz   env steps per second the policy was trained at
initiation        conditions under which the primitive may start   [Condition.to_dict(), ...]
termination       conditions that end it                           [Condition.to_dict(), ...]
success           conditions under which it succeeded              [Condition.to_dict(), ...]
action            size, dtype, names, low, high
algorithm         "td3" | "ddpg"
preset            training preset, e.g. "thesis"
seed              training seed
training_steps    environment steps the exported actor was trained for (its evaluation's step)
evaluation        the run's best/evaluation.json (mean_reward, std_reward, success_rate, ...)
source_run        path (relative to the working directory when under it), name, world, total_steps and
                  the full config of the run
goal_feature      what obs[7] holds for this actor: "distance" (the thesis's), "signed-distance"
                  (negative past the goal) or "heading-error" (a turn's, rad); optional, "distance"
                  when absent (older exports)
goal              a maneuver's goal parameter (``GoalParameter.to_dict()``: key, maneuver, unit,
                  range), or null for a goal point; optional
package_version   version of diffdrive-primitives that exported it
onnx              file, sha256, opset, input and output names, parity (max |ort - torch|)
"""

from __future__ import annotations

import datetime as dt
import json
from collections.abc import Mapping
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as distribution_version
from pathlib import Path
from typing import TYPE_CHECKING, Any

from primitives.export.contract import action_spec, conditions_to_data, observation_spec
from primitives.export.errors import ArtifactError
from primitives.spec import PrimitiveSpec

if TYPE_CHECKING:  # at run time it would import torch (primitives.runs), which loading must not
    from primitives.export.source_run import FinishedRun

MANIFEST_FORMAT = 1
DISTRIBUTION = "diffdrive-primitives"
ONNX_FILE = "actor.onnx"
MANIFEST_FILE = "manifest.json"
INPUT_NAME = "obs"
OUTPUT_NAME = "action"

REQUIRED_FIELDS: dict[str, tuple[str, ...]] = {
    "format": (),
    "primitive": (),
    "version": (),
    "description": (),
    "created": (),
    "observation": ("size", "dtype", "slices", "frame", "sensor", "hash"),
    "control_rate_hz": (),
    "initiation": (),
    "termination": (),
    "success": (),
    "action": ("size", "dtype", "names", "low", "high"),
    "algorithm": (),
    "preset": (),
    "seed": (),
    "training_steps": (),
    "evaluation": ("step", "mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate"),
    "source_run": ("path", "name", "world", "total_steps", "config"),
    "package_version": (),
    "onnx": ("file", "sha256", "opset", "input", "output", "parity"),
}
"""Every manifest key and, for the nested ones, the keys they must hold."""


def package_version() -> str:
    """The installed version of diffdrive-primitives (``"unknown"`` when running from a bare checkout)."""
    try:
        return distribution_version(DISTRIBUTION)
    except PackageNotFoundError:
        return "unknown"


def build_manifest(
    spec: PrimitiveSpec,
    run: FinishedRun,
    version: int,
    *,
    sha256: str,
    opset: int,
    parity: Mapping[str, Any],
    created: dt.datetime | None = None,
) -> dict[str, Any]:
    """The manifest of ``version`` of ``spec``'s primitive exported from ``run`` (see the module doc)."""
    created = created or dt.datetime.now(dt.UTC)
    config = run.config
    return {
        "format": MANIFEST_FORMAT,
        "primitive": spec.name,
        "version": int(version),
        "description": spec.description,
        "created": created.isoformat(timespec="seconds"),
        "observation": observation_spec(spec),
        "control_rate_hz": float(spec.control_rate_hz),
        "initiation": conditions_to_data(spec.initiation),
        "termination": conditions_to_data(spec.termination),
        "success": conditions_to_data(spec.success),
        "action": action_spec(spec),
        "algorithm": str(config["algo"]),
        "preset": str(config["preset"]),
        "seed": int(config["seed"]),
        "training_steps": int(run.evaluation["step"]),
        "evaluation": dict(run.evaluation),
        "source_run": {
            "path": _portable(run.root),
            "name": run.root.name,
            "world": config["world"],
            "total_steps": int(config["total_steps"]),
            "config": dict(config),
        },
        "goal_feature": goal_feature_kind(spec, config),
        "goal": None if spec.goal is None else spec.goal.to_dict(),
        "package_version": package_version(),
        "onnx": {
            "file": ONNX_FILE,
            "sha256": sha256,
            "opset": int(opset),
            "input": INPUT_NAME,
            "output": OUTPUT_NAME,
            "parity": dict(parity),
        },
    }


def goal_feature_kind(spec: PrimitiveSpec, config: Mapping[str, Any]) -> str:
    """What the run's objective puts in the observation's goal value (``Objective.goal_feature_kind``)."""
    env = spec.make_env(config["world"], **dict(config.get("env_kwargs", {})))
    try:
        return str(env.objective.goal_feature_kind)
    finally:
        env.close()


def check_manifest(manifest: Any, where: str) -> dict[str, Any]:
    """Return ``manifest`` if it holds every ``REQUIRED_FIELDS`` entry, else raise an ArtifactError."""
    if not isinstance(manifest, dict):
        raise ArtifactError(f"manifest {where} is a JSON {type(manifest).__name__}, expected an object")
    missing = []
    for key, inner in REQUIRED_FIELDS.items():
        if key not in manifest:
            missing.append(key)
            continue
        value = manifest[key]
        missing += [f"{key}.{sub}" for sub in inner if not isinstance(value, dict) or sub not in value]
    if missing:
        raise ArtifactError(f"manifest {where} lacks field(s) {', '.join(missing)}; re-export the run")
    if manifest["format"] != MANIFEST_FORMAT:
        raise ArtifactError(
            f"manifest {where} has format {manifest['format']!r}; this package reads format {MANIFEST_FORMAT}"
        )
    return manifest


def read_manifest(path: Path) -> dict[str, Any]:
    """Read and check ``manifest.json`` at ``path``; missing, unreadable or incomplete files raise clearly."""
    if not path.is_file():
        raise ArtifactError(f"no manifest at {path}; every exported version holds {MANIFEST_FILE}")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ArtifactError(f"manifest {path} is not readable JSON ({error}); re-export the run") from error
    return check_manifest(manifest, str(path))


METADATA_KEYS = (
    "primitive",
    "version",
    "observation_size",
    "observation_hash",
    "action_size",
    "action_low",
    "action_high",
    "control_rate_hz",
    "algorithm",
    "preset",
    "seed",
    "training_steps",
    "package_version",
    "manifest_format",
)
"""Manifest fields copied into the ONNX model's ``metadata_props`` (strings; numbers and lists as JSON)."""


def onnx_metadata(manifest: Mapping[str, Any]) -> dict[str, str]:
    """The essential manifest fields as ONNX ``metadata_props`` (key -> string)."""
    values = {
        "primitive": manifest["primitive"],
        "version": manifest["version"],
        "observation_size": manifest["observation"]["size"],
        "observation_hash": manifest["observation"]["hash"],
        "action_size": manifest["action"]["size"],
        "action_low": manifest["action"]["low"],
        "action_high": manifest["action"]["high"],
        "control_rate_hz": manifest["control_rate_hz"],
        "algorithm": manifest["algorithm"],
        "preset": manifest["preset"],
        "seed": manifest["seed"],
        "training_steps": manifest["training_steps"],
        "package_version": manifest["package_version"],
        "manifest_format": manifest["format"],
    }
    return {key: value if isinstance(value, str) else json.dumps(value) for key, value in values.items()}


def index_entry(manifest: Mapping[str, Any]) -> dict[str, Any]:
    """The short record of a version kept in the store's index (what ``primitives list`` prints)."""
    evaluation = manifest["evaluation"]
    return {
        "version": manifest["version"],
        "created": manifest["created"],
        "algorithm": manifest["algorithm"],
        "preset": manifest["preset"],
        "seed": manifest["seed"],
        "training_steps": manifest["training_steps"],
        "mean_reward": evaluation["mean_reward"],
        "std_reward": evaluation["std_reward"],
        "success_rate": evaluation["success_rate"],
        "collision_rate": evaluation["collision_rate"],
        "sha256": manifest["onnx"]["sha256"],
        "source_run": manifest["source_run"]["path"],
    }


def _portable(path: Path) -> str:
    """``path`` relative to the working directory when it lies under it (a checkout's ``runs/...``), else absolute."""
    path = Path(path).absolute()
    return str(path.relative_to(Path.cwd())) if path.is_relative_to(Path.cwd()) else str(path)
