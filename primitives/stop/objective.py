"""The stop primitive's reward: come to rest from speed, straight, before a commanded distance."""

from __future__ import annotations

from dataclasses import dataclass

from envs import Situation
from envs.objective import signed_goal_distance
from primitives.maneuver_objective import ManeuverObjective


@dataclass
class StopObjective(ManeuverObjective):
    r"""Brake to rest without swerving, before the goal ``D`` metres ahead; the episode ends at rest.

    The task frame's +y is the nose at the start and the goal (the limit) lies at (0, D). Every step's
    terms are costs; the episode ends with ``finish_bonus`` once the car is at rest no more than
    ``finish_tolerance`` past the limit. With v the planar speed, y the distance along +y and w the yaw
    rate:

    | Component (``info`` key) | Formula                                              | Range   |
    |--------------------------|------------------------------------------------------|---------|
    | ``reward_speed``         | -v / top speed, clipped                              | [-1, 0] |
    | ``reward_overrun``       | -max(0, y - D) / ``overrun_scale``, clipped          | [-1, 0] |
    | ``reward_yaw_rate``      | -abs(w) / ``yaw_rate_scale``, clipped                | [-1, 0] |
    | ``reward_collision``     | -1 - ``collision_penalty`` on a collision (it ends the episode) | |
    | ``reward_finish``        | ``finish_bonus`` on the finishing step               | [0, b]  |
    | reward                   | the sum                                              |         |

    The goal feature (``obs[7]``) is the signed distance to the limit (negative once past it).
    """

    finish_tolerance: float = 0.05
    overrun_scale: float = 0.5
    yaw_rate_scale: float = 0.5

    goal_feature_kind = "signed-distance"

    def costs(self, s: Situation) -> dict[str, float]:
        """The speed, overrun and yaw-rate costs of one step."""
        return {
            "speed": -min(1.0, s.speed / s.top_speed),
            "overrun": -min(1.0, self.finish_error(s) / self.overrun_scale),
            "yaw_rate": -min(1.0, abs(float(s.angular_velocity[2])) / self.yaw_rate_scale),
        }

    def goal_feature(self, s: Situation) -> float:
        """Signed planar distance to the limit (m)."""
        return signed_goal_distance(s.position, s.goal)

    def finish_error(self, s: Situation) -> float:
        """Metres past the limit along +y (0 before it)."""
        return max(0.0, float(s.position[1] - s.goal[1]))
