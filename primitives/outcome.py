"""What a goal-reaching episode did: arrived and stayed, passed through, or never got there.

The rule (``ArrivalTracker``): an episode *arrives* when the car comes to rest (planar speed at most
``rest_speed``) within the goal radius and stays within the radius from then until the episode
ends. Entering the radius and leaving it again, or crossing it without stopping, is a *pass-through*.
A collision is reported apart (an episode can collide after arriving, then it did not stay).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from envs.objective import REST_SPEED

OUTCOMES = ("arrived", "passed-through", "collided", "short")
"""An episode's verdict: arrived; entered the goal radius without arriving; collided before either;
ended without ever entering the radius."""


@dataclass
class ArrivalTracker:
    """Feeds on one step at a time (``update``) and tells how the episode went.

    Attributes:
        radius: the goal radius (m).
        rest_speed: planar speed (m/s) at or below which the car is at rest.
        steps: steps seen.
        arrived_at: the step (1-based) at which the current stay began, or None.
        entered: whether the car was ever within the radius.
        collided: whether any step touched a wall.
        final_distance: distance to the goal after the last step (m).
    """

    radius: float
    rest_speed: float = REST_SPEED
    steps: int = 0
    arrived_at: int | None = None
    entered: bool = False
    collided: bool = False
    final_distance: float = math.inf

    def update(self, distance: float, speed: float, collided: bool = False, settled: bool | None = None) -> None:
        """One step's distance to the goal (m), planar speed (m/s) and collision flag.

        ``settled`` replaces "at rest" (speed <= ``rest_speed``) for a primitive with its own finish rule
        (``envs.Objective.settled``; the distance is then its ``finish_error``, the radius its tolerance).
        """
        self.steps += 1
        inside = distance <= self.radius
        self.entered |= inside
        self.collided |= bool(collided)
        at_rest = speed <= self.rest_speed if settled is None else bool(settled)
        if not inside or collided:
            self.arrived_at = None
        elif self.arrived_at is None and at_rest:
            self.arrived_at = self.steps
        self.final_distance = float(distance)

    @property
    def arrived(self) -> bool:
        """At rest within the radius, and still within it at the last step."""
        return self.arrived_at is not None

    @property
    def outcome(self) -> str:
        """One of ``OUTCOMES``."""
        if self.arrived:
            return "arrived"
        if self.entered:
            return "passed-through"
        return "collided" if self.collided else "short"


__all__ = ["OUTCOMES", "REST_SPEED", "ArrivalTracker"]
