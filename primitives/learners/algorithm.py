"""The contract between the shared off-policy loop and an algorithm's update rule."""

from __future__ import annotations

import abc
from typing import Any, NamedTuple

import torch

from primitives.learners.buffer import Batch
from primitives.learners.networks import Actor


class Losses(NamedTuple):
    """What one update reports: scalar tensors (``actor_loss`` is None when the actor did not move)."""

    critic_loss: torch.Tensor
    actor_loss: torch.Tensor | None


class OffPolicyAlgorithm(abc.ABC):
    """An update rule the loop drives: one ``update`` per environment step after the warm-up.

    Attributes:
        actor: the online policy ``obs (batch, obs_dim) -> action (batch, action_dim)``; the loop acts
            with it (plus exploration noise), evaluates it and saves it as the run's best.
        updates: how many updates have run.
    """

    actor: Actor
    updates: int

    @abc.abstractmethod
    def update(self, batch: Batch) -> Losses:
        """One gradient step on ``batch``."""

    @abc.abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly: networks, targets, optimisers, counters."""

    @abc.abstractmethod
    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore what ``state_dict`` returned."""
