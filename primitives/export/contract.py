"""A primitive's interface as plain data: the observation, action and condition parts of a manifest."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any

from primitives.spec import Condition, PrimitiveSpec

OBS_DTYPE = "float32"
ACTION_DTYPE = "float32"


def observation_spec(spec: PrimitiveSpec) -> dict[str, Any]:
    """The observation spec of ``spec`` with its hash: size, dtype, named slices, frame and sensor.

    Slices are ``[start, stop)`` index pairs, e.g. ``"position": [0, 3]``.
    """
    body = {
        "size": int(spec.obs_size),
        "dtype": OBS_DTYPE,
        "slices": {name: [int(s.start), int(s.stop)] for name, s in spec.obs_layout.items()},
        "frame": spec.frame,
        "sensor": dict(spec.sensor),
    }
    return {**body, "hash": spec_hash(body)}


def spec_hash(obs_spec: Mapping[str, Any]) -> str:
    """``"sha256:<hex>"`` of the canonical JSON of an observation spec (its ``hash`` key left out)."""
    body = {key: value for key, value in obs_spec.items() if key != "hash"}
    canonical = json.dumps(body, sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def action_spec(spec: PrimitiveSpec) -> dict[str, Any]:
    """The action spec of ``spec``: size, dtype, component names and bounds."""
    return {
        "size": len(spec.action_low),
        "dtype": ACTION_DTYPE,
        "names": list(spec.action_names),
        "low": [float(v) for v in spec.action_low],
        "high": [float(v) for v in spec.action_high],
    }


def conditions_to_data(conditions: tuple[Condition, ...]) -> list[dict[str, Any]]:
    """Conditions in their evaluable JSON form (``Condition.to_dict``)."""
    return [c.to_dict() for c in conditions]


def conditions_from_data(data: list[Mapping[str, Any]]) -> tuple[Condition, ...]:
    """Rebuild ``Condition`` objects from a manifest's list (the inverse of ``conditions_to_data``)."""
    return tuple(Condition(d["quantity"], d["op"], float(d["value"]), d.get("description", "")) for d in data)


def spec_differences(expected: Mapping[str, Any], found: Mapping[str, Any]) -> list[str]:
    """Human-readable differences between two observation (or action) specs, key by key."""
    differences = []
    for key in sorted(set(expected) | set(found)):
        if key == "hash" or expected.get(key) == found.get(key):
            continue
        if key == "slices" and isinstance(expected.get(key), dict) and isinstance(found.get(key), dict):
            for name in sorted(set(expected[key]) | set(found[key])):
                want, got = expected[key].get(name), found[key].get(name)
                if want != got:
                    differences.append(f"slice {name!r}: expected {want}, got {got}")
            continue
        differences.append(f"{key}: expected {expected.get(key)!r}, got {found.get(key)!r}")
    return differences
