"""Variations of a world and its env, so a primitive can be tested where a user means to use it.

``primitives evaluate --set front_wall=none --set goal_distance=7`` or ``--variations FILE.toml``
(a flat TOML table of the same keys) change the worlds of a transfer test:

- world keys (``envs.worlds.WORLD_VARIATIONS``): ``goal_distance``, ``start_jitter``, ``yaw_jitter``,
  ``start_speed``, ``half_width``, ``front_wall``, ``back_wall``, ``side_walls``;
- env keys (``ENV_VARIATIONS``): ``goal_radius``, ``lidar_noise_std``, ``lidar_dropout``,
  ``wheel_friction``.

An unknown key is refused with the list of known ones before anything runs.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from envs import World, get_world
from envs.worlds import WORLD_VARIATIONS, vary_world
from primitives.assignments import parse_key_values

ENV_VARIATIONS = {
    "goal_radius": "metres within which the goal counts as reached",
    "lidar_noise_std": "Gaussian range noise on lidar hits (m)",
    "lidar_dropout": "probability that a ray reports no hit",
    "wheel_friction": "wheel lateral friction x the URDF's: a number, or [low, high] drawn per episode",
}
"""Env settings a variation may change, with what each value means."""

KNOWN = {**WORLD_VARIATIONS, **ENV_VARIATIONS}
"""Every variation key and its meaning."""


def check_variations(variations: Mapping[str, Any]) -> dict[str, Any]:
    """``variations`` as a dict, or a ValueError naming the unknown keys and listing the known ones."""
    unknown = sorted(set(variations) - set(KNOWN))
    if unknown:
        listing = "; ".join(f"{k}: {v}" for k, v in KNOWN.items())
        raise ValueError(f"unknown variation key(s) {unknown}; known keys: {listing}")
    for key in ENV_VARIATIONS:
        if key in variations:
            values = variations[key] if isinstance(variations[key], list | tuple) else [variations[key]]
            if not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in values):
                raise ValueError(f"variation {key} must be a finite number, got {variations[key]!r}")
    return dict(variations)


def apply_variations(world: str | World, variations: Mapping[str, Any]) -> tuple[World, dict[str, Any]]:
    """The varied world and the env options for ``world`` under ``variations``."""
    variations = check_variations(variations)
    base = get_world(world) if isinstance(world, str) else world
    varied = vary_world(base, **{k: v for k, v in variations.items() if k in WORLD_VARIATIONS})
    env_options = {k: (tuple(v) if isinstance(v, list) else v) for k, v in variations.items() if k in ENV_VARIATIONS}
    return varied, env_options


def parse_assignments(pairs: list[str]) -> dict[str, Any]:
    """``["KEY=VALUE", ...]`` as a checked dict; values are JSON (``7``, ``[1, 2]``, ``true``) or plain strings."""
    return check_variations(parse_key_values(pairs, "--set", KNOWN))


def load_variations(path: str | Path) -> dict[str, Any]:
    """A flat TOML table of variation keys, checked."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as error:
        raise ValueError(f"cannot read variations file {path}: {error}") from None
    return check_variations(data)


__all__ = ["ENV_VARIATIONS", "KNOWN", "apply_variations", "check_variations", "load_variations", "parse_assignments"]
