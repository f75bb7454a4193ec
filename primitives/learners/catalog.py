"""The algorithm table: ``td3``, ``ddpg`` and ``ppo`` to their hyperparameters, run config and trainer.

The CLI, the learning-curve benchmark and the report dispatch through ``learner(name)`` instead of
branching on the name. Modules are imported on first use, so naming TD3 never imports rsl-rl-lib.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import import_module
from typing import Any


@dataclass(frozen=True)
class Learner:
    """One algorithm: where its pieces live, and how its trainer is built.

    Attributes:
        name: ``"td3"``, ``"ddpg"`` or ``"ppo"``.
        hyperparameters: ``"module:Class"`` of its ``Hyperparameters`` dataclass.
        resolver: ``"module:function"`` making its run config from a primitive's preset.
        trainer: ``"module:Class"`` with ``create(config, run_dir, **options)`` and ``resume(run_dir, **options)``.
        takes_algo: whether the resolver takes the algorithm's name (TD3 and DDPG share one).
        async_env: whether the trainer can step its env in a child process (``async_env=``).
    """

    name: str
    hyperparameters: str
    resolver: str
    trainer: str
    takes_algo: bool
    async_env: bool

    def config_type(self) -> Any:
        """The hyperparameter dataclass (``LearnerConfig`` or ``PPOConfig``)."""
        return _load(self.hyperparameters)

    def trainer_type(self) -> Any:
        """The trainer class (``OffPolicyTrainer`` or ``PPOTrainer``)."""
        return _load(self.trainer)

    def resolve(self, primitive: str, preset: str, **kwargs: Any) -> Any:
        """The run config of ``primitive``'s ``preset`` with ``kwargs`` (world, env_kwargs, overrides)."""
        resolve = _load(self.resolver)
        return resolve(primitive, self.name, preset, **kwargs) if self.takes_algo else resolve(primitive, preset,
                                                                                                **kwargs)

    def options(self, async_env: bool) -> dict[str, Any]:
        """Keyword arguments of the trainer's ``create``/``resume`` for the machine's choice of ``async_env``."""
        return {"async_env": async_env} if self.async_env else {}


_OFF_POLICY = dict(hyperparameters="primitives.learners.config:LearnerConfig",
                   resolver="primitives.learners.resolve:resolve_config",
                   trainer="primitives.learners.loop:OffPolicyTrainer", takes_algo=True, async_env=True)
LEARNERS: dict[str, Learner] = {
    "td3": Learner("td3", **_OFF_POLICY),
    "ddpg": Learner("ddpg", **_OFF_POLICY),
    "ppo": Learner("ppo", hyperparameters="primitives.learners.ppo.config:PPOConfig",
                   resolver="primitives.learners.ppo.run_config:resolve_ppo_config",
                   trainer="primitives.learners.ppo.runner:PPOTrainer", takes_algo=False, async_env=False),
}
"""Algorithm name -> its ``Learner``."""


def learner(name: str) -> Learner:
    """The algorithm called ``name``, or a ValueError listing the known ones."""
    if name not in LEARNERS:
        raise ValueError(f"unknown algorithm {name!r}; expected one of {', '.join(LEARNERS)}")
    return LEARNERS[name]


def _load(path: str) -> Any:
    module, _, attribute = path.partition(":")
    return getattr(import_module(module), attribute)
