"""From names to objects: an algorithm by name, a run config from a primitive's preset plus overrides."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from primitives.learners.algorithm import OffPolicyAlgorithm
from primitives.learners.config import LearnerConfig, RunConfig
from primitives.learners.ddpg import check_ddpg_config, make_ddpg
from primitives.learners.td3 import TD3
from primitives.registry import get_spec

ALGORITHMS: dict[str, Callable[[int, int, LearnerConfig], OffPolicyAlgorithm]] = {"td3": TD3, "ddpg": make_ddpg}
"""Algorithm name -> ``factory(obs_dim, action_dim, config)``."""


def build_algorithm(algo: str, obs_dim: int, action_dim: int, config: LearnerConfig) -> OffPolicyAlgorithm:
    """The learner called ``algo``, or a ValueError listing the known ones."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; expected one of {', '.join(ALGORITHMS)}")
    return ALGORITHMS[algo](obs_dim, action_dim, config)


def preset_config(primitive: str, algo: str, preset: str) -> LearnerConfig:
    """The hyperparameters ``primitive``'s spec lists for ``preset`` and ``algo``."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; expected one of {', '.join(ALGORITHMS)}")
    presets = get_spec(primitive).presets
    if preset not in presets:
        known = ", ".join(presets) or "none"
        raise ValueError(f"primitive {primitive!r} has no preset {preset!r}; its presets: {known}")
    if algo not in presets[preset]:
        has = ", ".join(presets[preset])
        raise ValueError(f"preset {preset!r} of {primitive!r} has no {algo!r} config; it has {has}")
    return presets[preset][algo]


def resolve_config(
    primitive: str,
    algo: str = "td3",
    preset: str = "tuned",
    *,
    world: str | None = None,
    max_episode_steps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    **overrides: Any,
) -> RunConfig:
    """A run config: the preset's hyperparameters with ``overrides`` (field name -> value) applied.

    ``world``, ``env_kwargs`` and ``max_episode_steps`` default to the preset's training setup
    (``PrimitiveSpec.run_setup``).
    """
    spec = get_spec(primitive)
    hyperparameters = preset_config(primitive, algo, preset).replace(**overrides)
    if algo == "ddpg":
        check_ddpg_config(hyperparameters)
    world, env_kwargs, steps = spec.run_setup(preset, world, env_kwargs, max_episode_steps)
    return RunConfig(primitive, algo, preset, world, steps, hyperparameters, env_kwargs)
