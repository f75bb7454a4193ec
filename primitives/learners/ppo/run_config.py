"""What a PPO run trains and how: ``RUN/config.json`` in the same layout as TD3's and DDPG's ``RunConfig``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from primitives.learners.ppo.config import PPO_PRESETS, PPOConfig
from primitives.registry import get_spec

ALGO = "ppo"
CONFIG_FORMAT = 1
"""Version of ``config.json``'s layout (the off-policy learners' ``CONFIG_FORMAT``)."""


@dataclass(frozen=True)
class PPORunConfig:
    """A PPO run: saved as ``RUN/config.json`` and checked again on resume.

    Attributes:
        primitive: registry name, e.g. ``"forward-to-goal"``.
        preset: the preset the hyperparameters started from (``"thesis"``, ``"tuned"``).
        world: the world trained (and evaluated) in.
        max_episode_steps: time limit of an episode (the spec's unless overridden).
        hyperparameters: every PPO hyperparameter, overrides applied.
        env_kwargs: extra keyword arguments of the primitive's ``make_env`` (e.g. ``goal_distance``).
    """

    primitive: str
    preset: str
    world: str
    max_episode_steps: int
    hyperparameters: PPOConfig
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def algo(self) -> str:
        """Always ``"ppo"``."""
        return ALGO

    def to_dict(self) -> dict[str, Any]:
        """The ``config.json`` content; ``seed`` and ``total_steps`` are repeated at the top for readers."""
        hp = self.hyperparameters
        return {
            "format": CONFIG_FORMAT,
            "primitive": self.primitive,
            "algo": ALGO,
            "preset": self.preset,
            "seed": hp.seed,
            "total_steps": hp.total_steps,
            "world": self.world,
            "max_episode_steps": self.max_episode_steps,
            "env_kwargs": dict(self.env_kwargs),
            "hyperparameters": hp.to_dict(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PPORunConfig:
        """Rebuild from ``to_dict`` output, refusing another format or algorithm, a missing key or a mismatch."""
        if data.get("format") != CONFIG_FORMAT:
            raise ValueError(f"config has format {data.get('format')!r}, expected {CONFIG_FORMAT}")
        if data.get("algo") != ALGO:
            raise ValueError(f"config is of a {data.get('algo')!r} run, not a PPO one")
        keys = ("primitive", "preset", "seed", "total_steps", "world", "max_episode_steps", "hyperparameters")
        missing = [key for key in keys if key not in data]
        if missing:
            raise ValueError(f"config lacks {missing}; a PPO run's config.json holds {list(keys)}")
        hp = PPOConfig.from_dict(data["hyperparameters"])
        for key in ("seed", "total_steps"):
            if data[key] != getattr(hp, key):
                raise ValueError(f"config says {key} {data[key]} but hyperparameters.{key} {getattr(hp, key)}")
        return cls(data["primitive"], data["preset"], data["world"], int(data["max_episode_steps"]), hp,
                   dict(data.get("env_kwargs", {})))


def preset_ppo_config(primitive: str, preset: str) -> PPOConfig:
    """``spec.presets[preset]["ppo"]`` (a ``PPOConfig`` or a mapping of fields), else ``PPO_PRESETS[preset]``."""
    spec = get_spec(primitive)
    entry = spec.presets.get(preset, {}).get(ALGO)
    if entry is None:
        if preset not in PPO_PRESETS:
            known = sorted(set(PPO_PRESETS) | {p for p, algos in spec.presets.items() if ALGO in algos})
            raise ValueError(f"primitive {primitive!r} has no PPO preset {preset!r}; known PPO presets: {known}")
        return PPO_PRESETS[preset]
    if isinstance(entry, PPOConfig):
        return entry
    if isinstance(entry, Mapping):
        return PPOConfig().replace(**entry)
    kind = type(entry).__name__
    raise TypeError(f"presets[{preset!r}]['ppo'] of {primitive!r} is a {kind}; expected a PPOConfig or a dict")


def resolve_ppo_config(
    primitive: str,
    preset: str = "tuned",
    *,
    world: str | None = None,
    max_episode_steps: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    **overrides: Any,
) -> PPORunConfig:
    """A PPO run config: the preset's hyperparameters with ``overrides`` (field name -> value) applied.

    The counterpart of ``primitives.learners.resolve_config``; ``world`` and ``max_episode_steps``
    default to the spec's training world and time limit.
    """
    spec = get_spec(primitive)
    hyperparameters = preset_ppo_config(primitive, preset).replace(**overrides)
    world = world or spec.train_world
    known_worlds = (spec.train_world, *spec.transfer_worlds)
    if world not in known_worlds:
        raise ValueError(f"primitive {primitive!r} has no world {world!r}; expected one of {', '.join(known_worlds)}")
    steps = spec.max_episode_steps if max_episode_steps is None else int(max_episode_steps)
    if steps < 1:
        raise ValueError(f"max_episode_steps must be >= 1, got {steps}")
    return PPORunConfig(primitive, preset, world, steps, hyperparameters, dict(env_kwargs or {}))
