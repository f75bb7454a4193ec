"""The turn primitive's reward: change heading by the commanded angle along an arc and leave it straight."""

from __future__ import annotations

import math
from dataclasses import dataclass

from envs import Situation
from envs.frame import yaw_of
from primitives.maneuver_objective import ManeuverObjective

CRUISE = 0.4
"""m/s: the speed a turn is driven at (half throttle with full steering holds about 0.4 m/s)."""
TURN_RATE = 0.6
"""rad/s: the yaw rate of a full-steering arc at ``CRUISE``."""


def heading_error(s: Situation) -> float:
    """Signed radians from the nose to the target heading (positive: still to turn left), in [-pi, pi)."""
    return (s.target_heading - yaw_of(s.orientation) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class TurnObjective(ManeuverObjective):
    r"""Turn the nose to ``Situation.target_heading`` while driving, then stop turning; the episode ends there.

    Every step's terms are costs (at most 0), so finishing sooner is worth more than lingering; the
    episode ends with ``finish_bonus`` on the step the turn is finished: the heading within
    ``finish_tolerance`` and the yaw rate under ``settle_rate``. With e the heading error, w the yaw
    rate, w* = clip(e / ``turn_time``, +-``TURN_RATE``) and v the speed along the nose:

    | Component (``info`` key) | Formula                                              | Range      |
    |--------------------------|------------------------------------------------------|------------|
    | ``reward_heading``       | -abs(e) / pi                                         | [-1, 0]    |
    | ``reward_turn_rate``     | -abs(w - w*) / ``TURN_RATE``, clipped                | [-1, 0]    |
    | ``reward_speed``         | -abs(v - ``CRUISE``) / ``CRUISE``, clipped           | [-1, 0]    |
    | ``reward_collision``     | -1 - ``collision_penalty`` on a collision (it ends the episode) | |
    | ``reward_finish``        | ``finish_bonus`` on the finishing step               | [0, b]     |
    | reward                   | the sum                                              |            |

    The goal feature (``obs[7]``) is e (``goal_feature_kind = "heading-error"``): what is left to turn.
    """

    finish_tolerance: float = 0.1
    settle_rate: float = 0.2
    turn_time: float = 0.5

    goal_feature_kind = "heading-error"

    def costs(self, s: Situation) -> dict[str, float]:
        """The heading, turn-rate and speed costs of one step."""
        error = heading_error(s)
        rate = float(s.angular_velocity[2])
        wanted = min(TURN_RATE, max(-TURN_RATE, error / self.turn_time))
        yaw = yaw_of(s.orientation)
        along = math.cos(yaw) * float(s.linear_velocity[0]) + math.sin(yaw) * float(s.linear_velocity[1])
        return {
            "heading": -abs(error) / math.pi,
            "turn_rate": -min(1.0, abs(rate - wanted) / TURN_RATE),
            "speed": -min(1.0, abs(along - CRUISE) / CRUISE),
        }

    def goal_feature(self, s: Situation) -> float:
        """The heading error (rad, positive: turn left)."""
        return heading_error(s)

    def finish_error(self, s: Situation) -> float:
        """abs(heading error) (rad)."""
        return abs(heading_error(s))

    def settled(self, s: Situation) -> bool:
        """Not turning any more: yaw rate under ``settle_rate``."""
        return abs(float(s.angular_velocity[2])) <= self.settle_rate
