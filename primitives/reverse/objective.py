"""The reverse primitive's reward: back out a commanded distance, nose still pointing where it was, and stop."""

from __future__ import annotations

import math
from dataclasses import dataclass

from envs import Situation
from envs.frame import yaw_of
from envs.objective import signed_goal_distance
from primitives.maneuver_objective import ManeuverObjective

REVERSE_SPEED = 0.5
"""m/s: the speed it backs at (the lidar does not see behind the car)."""


@dataclass
class ReverseObjective(ManeuverObjective):
    r"""Reach the goal behind the car driving backwards, and stop on it; the episode ends there.

    The task frame's +y points from the start to the goal, so the nose starts along -y. Every step's
    terms are costs; the episode ends with ``finish_bonus`` when the car is at rest within
    ``finish_tolerance`` of the goal. With d the distance to the goal, D its start value, v the planar
    velocity and v* = min(``REVERSE_SPEED``, d / ``approach_time``) toward the goal:

    | Component (``info`` key) | Formula                                              | Range   |
    |--------------------------|------------------------------------------------------|---------|
    | ``reward_distance``      | -d / D, clipped                                      | [-1, 0] |
    | ``reward_velocity``      | -abs(v - v*) / ``REVERSE_SPEED``, clipped            | [-1, 0] |
    | ``reward_heading``       | -(1 + sin(yaw)) / 2: 0 with the nose along -y, -1 turned round | [-1, 0] |
    | ``reward_collision``     | -1 - ``collision_penalty`` on a collision (it ends the episode) | |
    | ``reward_finish``        | ``finish_bonus`` on the finishing step               | [0, b]  |
    | reward                   | the sum                                              |         |

    The goal feature (``obs[7]``) is the signed distance to the goal (negative once past it along +y).
    """

    finish_tolerance: float = 0.3
    approach_time: float = 0.8

    goal_feature_kind = "signed-distance"

    def costs(self, s: Situation) -> dict[str, float]:
        """The distance, velocity and heading costs of one step."""
        dx, dy = float(s.goal[0] - s.position[0]), float(s.goal[1] - s.position[1])
        distance = math.hypot(dx, dy)
        wanted = min(REVERSE_SPEED, distance / self.approach_time) / max(distance, 1e-9)
        error = math.hypot(float(s.linear_velocity[0]) - wanted * dx, float(s.linear_velocity[1]) - wanted * dy)
        return {
            "distance": -min(1.0, distance / max(s.start_goal_distance, 1e-6)),
            "velocity": -min(1.0, error / REVERSE_SPEED),
            "heading": -(1.0 + math.sin(yaw_of(s.orientation))) / 2.0,
        }

    def goal_feature(self, s: Situation) -> float:
        """Signed planar distance to the goal (m)."""
        return signed_goal_distance(s.position, s.goal)
