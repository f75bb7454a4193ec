"""What the maneuver primitives' objectives share: costs each step, a bonus and the episode's end on finishing."""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

from envs import Objective, Situation


@dataclass
class ManeuverObjective(Objective):
    """An objective whose every step's terms are costs and whose episode ends when its finish rule holds.

    ``reward`` is the sum of the subclass's ``costs`` plus two terms of its own: ``collision``, -1 -
    ``collision_penalty`` on a collision (which ends the episode unless ``terminate_on_collision`` is off),
    and ``finish``, ``finish_bonus`` on the step the car is finished (``finish_error`` within
    ``finish_tolerance`` and ``settled``, without a collision). Finishing sooner is then worth more than
    lingering, whatever the costs.
    """

    finish_tolerance: float = 0.1
    finish_bonus: float = 10.0
    collision_penalty: float = 10.0
    terminate_on_collision: bool = True

    @abstractmethod
    def costs(self, s: Situation) -> dict[str, float]:
        """The step's named costs (each at most 0)."""

    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """The costs, the collision and the finish terms, and their sum."""
        components = {
            **self.costs(s),
            "collision": -(1.0 + self.collision_penalty) if s.collided else 0.0,
            "finish": self.finish_bonus if self.finished(s) else 0.0,
        }
        return sum(components.values()), components

    def terminated(self, s: Situation) -> bool:
        """Finished, or (by default) collided."""
        return self.finished(s) or (self.terminate_on_collision and s.collided)

    def finished(self, s: Situation) -> bool:
        """The finish rule holds and the car did not collide this step."""
        return not s.collided and self.finish_error(s) <= self.finish_tolerance and self.settled(s)


__all__ = ["ManeuverObjective"]
