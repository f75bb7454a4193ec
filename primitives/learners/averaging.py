"""The run's actor as the mean of its evaluated actors' weights (stochastic weight averaging, SWA).

Izmailov et al. (2018) average the weights a run visits late in training; Nikishin et al. (2018) carry it to
deep RL, where the actor's weights keep moving between evaluations long after its score has stopped rising.
The forward-to-goal actors do that: their thesis reward in an unseen world swings by up to 11 from one
evaluation to the next (``benchmarks/results/checkpoint_spread.md``); against the best-scoring actor, the
average scored more in one world and less in another (``benchmarks/results/actor_averaging.md``). Only the
weights are averaged; the observation normaliser is the newest actor's, as
``torch.optim.swa_utils.AveragedModel`` keeps buffers by default.
"""

from __future__ import annotations

import math
from typing import Any

from torch.optim.swa_utils import AveragedModel

from primitives.learners.networks import Actor


def first_averaged_step(share: float, total_steps: int) -> int:
    """The first env step whose evaluated actor is averaged in, for ``average_actors_over`` = ``share``."""
    return math.ceil((1.0 - share) * total_steps)


class ActorAverage:
    """The running mean of the actors evaluated at or after env step ``start``.

    Args:
        actor: the learner's actor (copied; its later updates are added by ``add``).
        start: the first env step whose evaluated actor is averaged in.
    """

    def __init__(self, actor: Actor, start: int) -> None:
        self.start = int(start)
        self.model = AveragedModel(actor)
        self.steps: list[int] = []
        """The env steps of the actors averaged so far."""

    def add(self, actor: Actor, step: int) -> None:
        """Average in ``actor``, evaluated at env step ``step``, if that is at or after ``start``."""
        if step >= self.start:
            self.model.update_parameters(actor)
            self.steps.append(int(step))

    @property
    def actor(self) -> Actor:
        """The averaged actor (weights: the mean; normaliser: the newest added actor's)."""
        return self.model.module

    def state_dict(self) -> dict[str, Any]:
        """What a checkpoint keeps, for an exact resume."""
        return {"model": self.model.state_dict(), "steps": list(self.steps)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Put back ``state_dict()``."""
        self.model.load_state_dict(state["model"])
        self.steps = [int(step) for step in state["steps"]]
