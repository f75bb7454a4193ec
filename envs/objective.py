"""The contract between the simulator and a primitive: what it is rewarded for and when it ends."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

REST_SPEED = 0.05
"""m/s: at or below this planar speed the car counts as at rest."""


@dataclass(frozen=True)
class Situation:
    """What the simulator knows after a step, in the episode's task frame (+y toward the goal).

    Attributes:
        position: (3,) base position, metres.
        orientation: (4,) base orientation quaternion (x, y, z, w).
        linear_velocity: (3,) base linear velocity, m/s.
        angular_velocity: (3,) base angular velocity, rad/s.
        goal: (2,) goal position (x, y), metres.
        start_goal_distance: distance from the start to the goal along +y at the episode's start, metres.
        top_speed: the car's top speed, m/s, for normalising velocities.
        collided: the car touched or penetrated a wall during the step.
        goal_reached: the base is within the goal radius of the goal.
        action: (2,) the [throttle, steering] applied during the step, after clipping (zeros at reset).
        clearance_ahead: metres from the lidar straight along the nose to the nearest wall, exact (the
            lidar's blind zone and noise do not apply; not in the observation). Infinite when unknown.
        target_heading: the task-frame angle (radians, counter-clockwise from +x; pi/2 is +y) the car's
            nose must end at, for a primitive whose goal is a heading (``turn``); NaN for the others.
    """

    position: np.ndarray
    orientation: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray
    goal: np.ndarray
    start_goal_distance: float
    top_speed: float
    collided: bool
    goal_reached: bool
    action: np.ndarray = field(default_factory=lambda: np.zeros(2))
    clearance_ahead: float = math.inf
    target_heading: float = math.nan

    @property
    def speed(self) -> float:
        """Planar speed of the base (m/s)."""
        return math.hypot(float(self.linear_velocity[0]), float(self.linear_velocity[1]))

    @property
    def goal_distance(self) -> float:
        """Planar distance from the base to the goal (m)."""
        return math.hypot(float(self.goal[0] - self.position[0]), float(self.goal[1] - self.position[1]))


class Objective(ABC):
    """A primitive's objective: its reward, its termination rule and its goal feature.

    The simulator computes the physics and the events (collision, goal reached); the objective turns
    them into the learning signal, so each primitive brings its own without touching the world.

    ``goal_feature_kind`` names what ``goal_feature`` reports, so that whoever rebuilds an
    observation outside this env (the composer, in a task step's frame) can compute the same value.

    Its finish rule says when the primitive is done: the car is *finished* while ``finish_error(s)``
    is within ``finish_tolerance`` (None: the env's goal radius) and it is ``settled(s)``. By default
    that is forward-to-goal's arrive rule: within the goal radius, at rest. The env reports both in
    ``info`` (``finish_error``, ``settled``) for the evaluations' arrive rule.
    """

    goal_feature_kind: str = "distance"
    finish_tolerance: float | None = None

    def finish_error(self, s: Situation) -> float:
        """How far the car is from its goal in the finish rule's unit (default: planar metres)."""
        return s.goal_distance

    def settled(self, s: Situation) -> bool:
        """Whether the car is steady enough to finish (default: at rest)."""
        return s.speed <= REST_SPEED

    @abstractmethod
    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """The step's reward and its named components (each reported in ``info``)."""

    @abstractmethod
    def terminated(self, s: Situation) -> bool:
        """Whether the episode ends for good (not a time limit)."""

    @abstractmethod
    def goal_feature(self, s: Situation) -> float:
        """The observation's goal value (the thesis's "distance to goal")."""


def signed_goal_distance(position, goal) -> float:
    """Planar distance from ``position`` to ``goal`` (task frame, goal on +y), negative once past it along +y."""
    distance = math.hypot(float(goal[0] - position[0]), float(goal[1] - position[1]))
    return -distance if float(goal[1] - position[1]) < 0.0 else distance
