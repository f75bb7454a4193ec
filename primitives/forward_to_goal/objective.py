"""The forward-to-goal reward: the thesis's equations 1 to 5 (section 4.5), in the task frame."""

from __future__ import annotations

import math
from dataclasses import dataclass

from envs import Objective, Situation

ANGULAR_THRESHOLD = 0.09
"""rad/s: above this summed |angular velocity| the angular component is -1 (equation 4)."""


@dataclass
class ForwardToGoalObjective(Objective):
    r"""Drive forward along +y to a goal ahead without touching a wall.

    | Component (``info`` key)       | Equation | Formula                                             | Range   |
    |--------------------------------|----------|-----------------------------------------------------|---------|
    | ``reward_collision``           | (1)      | -1 if the car touched a wall this step, else 1         | {-1, 1} |
    | ``reward_closeness``           | (2)      | 1 - |goal_y - y| / start distance, clipped           | [-1, 1] |
    | ``reward_linear_velocity``     | (3)      | 2 (v_y - |v_x|) / top speed, clipped                 | [-2, 2] |
    | ``reward_angular_velocity``    | (4)      | -1 if |w_x|+|w_y|+|w_z| > 0.09, else 1 - that sum  | [-1, 1] |
    | reward                         | (5)      | sum of the four / 5                                    | [-1, 1] |

    Choices where the thesis is ambiguous:
    - "current distance is the perpendicular distance between the car base and the goal": we take
      the distance along the goal axis (task +y), so sideways offset is left to equation 3.
    - Equation 4 is printed as ``1 - |Y| + |X| + |Z|``; the text says the reward "approaches 1 if
      angular velocities in all directions are suppressed to zero", so we read ``1 - (|X|+|Y|+|Z|)``.
    - What ends an episode is not stated. A collision ends it (``terminate_on_collision``, the
      thesis's "sharp -1 signal" then stops the run); reaching the goal does not by default
      (``terminate_on_goal``), matching its 400-step test episodes whose
      totals approach 240.
    - The goal feature in the observation ("distance to goal") is the planar distance to the goal.
    """

    terminate_on_collision: bool = True
    terminate_on_goal: bool = False
    angular_threshold: float = ANGULAR_THRESHOLD

    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """Equations 1 to 5 for one step."""
        collision = -1.0 if s.collided else 1.0
        closeness = 1.0 - abs(float(s.goal[1] - s.position[1])) / s.start_goal_distance
        closeness = min(1.0, max(-1.0, closeness))
        vx, vy = float(s.linear_velocity[0]) / s.top_speed, float(s.linear_velocity[1]) / s.top_speed
        linear = min(2.0, max(-2.0, 2.0 * (vy - abs(vx))))
        spin = float(abs(s.angular_velocity).sum())
        angular = -1.0 if spin > self.angular_threshold else 1.0 - spin
        components = {
            "collision": collision,
            "closeness": closeness,
            "linear_velocity": linear,
            "angular_velocity": angular,
        }
        return (collision + closeness + linear + angular) / 5.0, components

    def terminated(self, s: Situation) -> bool:
        """A collision ends the episode (by default); reaching the goal only if asked."""
        return (self.terminate_on_collision and s.collided) or (self.terminate_on_goal and s.goal_reached)

    def goal_feature(self, s: Situation) -> float:
        """Planar distance from the base to the goal (m)."""
        return math.hypot(s.goal[0] - s.position[0], s.goal[1] - s.position[1])
