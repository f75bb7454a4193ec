"""What a PPO run trains and how: ``RUN/config.json`` in the same layout as TD3's and DDPG's ``RunConfig``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from primitives.learners.config import RunConfig
from primitives.learners.ppo.config import PPO_PRESETS, PPOConfig
from primitives.registry import get_spec

ALGO = "ppo"


@dataclass(frozen=True)
class PPORunConfig(RunConfig):
    """A PPO run: ``RunConfig``'s ``config.json`` layout with ``algo`` "ppo" and ``PPOConfig`` hyperparameters."""

    hyperparameters: PPOConfig

    def __post_init__(self) -> None:
        if self.algo != ALGO:
            raise ValueError(f"config is of a {self.algo!r} run, not a PPO one")

    @classmethod
    def hyperparameter_type(cls) -> type:
        """``PPOConfig``."""
        return PPOConfig

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PPORunConfig:
        """``RunConfig.from_dict``, refusing another algorithm's config first."""
        if data.get("algo") != ALGO:
            raise ValueError(f"config is of a {data.get('algo')!r} run, not a PPO one")
        return super().from_dict(data)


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

    The counterpart of ``primitives.learners.resolve_config``; ``world``, ``env_kwargs`` and
    ``max_episode_steps`` default to the preset's training setup (``PrimitiveSpec.run_setup``).
    """
    spec = get_spec(primitive)
    hyperparameters = preset_ppo_config(primitive, preset).replace(**overrides)
    world, env_kwargs, steps = spec.run_setup(preset, world, env_kwargs, max_episode_steps)
    return PPORunConfig(primitive, ALGO, preset, world, steps, hyperparameters, env_kwargs)
