"""A hand-written forward-to-goal controller: the classical baseline the thesis only discusses (table 1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs import NUM_RAYS, OBS_LAYOUT
from primitives.scripted import PerObservationController

_ANGLES = np.linspace(-0.75 * np.pi, 0.75 * np.pi, NUM_RAYS)
_LEFT = (_ANGLES > np.radians(30)) & (_ANGLES < np.radians(110))
_RIGHT = (_ANGLES < -np.radians(30)) & (_ANGLES > -np.radians(110))
_FRONT = np.abs(_ANGLES) < np.radians(15)
_SPAN = 8.0 - 0.25


@dataclass
class GoalSeekingController(PerObservationController):
    """Proportional steering toward the goal, lidar wall keeping and slowing down at the goal.

    Works on the primitive's own observation (task frame, goal on the +y axis), so it runs anywhere a
    learned forward-to-goal actor runs. ``act(obs)`` takes ``(414,)`` or ``(batch, 414)`` float32 and
    returns actions of the same leading shape, each in [-1, 1].

    - steering = ``k_heading`` x (bearing of the goal from the nose) + ``k_wall`` x (left clearance
      - right clearance, when a side wall is nearer than ``wall_margin``);
    - throttle = ``cruise`` until ``slow_radius`` from the goal, then proportional to the distance;
      full brake (-1) while moving forward with the front clearance under ``front_stop`` +
      ``brake_time`` x speed, and zero once at rest there. The lidar sees nothing nearer than its
      rays' start (0.25 m): a car that coasts into that blind zone reads open space and drives on
      into the wall, so it must stop before it.
    """

    k_heading: float = 2.0
    k_wall: float = 1.5
    wall_margin: float = 0.6
    cruise: float = 1.0
    slow_radius: float = 1.0
    front_stop: float = 0.5
    brake_time: float = 0.3

    def _act_one(self, obs: np.ndarray) -> np.ndarray:
        x, y = obs[OBS_LAYOUT["position"]][:2]
        qx, qy, qz, qw = obs[OBS_LAYOUT["orientation"]]
        distance = float(obs[OBS_LAYOUT["goal_distance"]][0])
        ahead = np.sqrt(max(distance * distance - x * x, 0.0))
        heading = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        bearing = np.arctan2(ahead, -x) - heading  # the goal sits at (0, y + ahead)
        bearing = (bearing + np.pi) % (2 * np.pi) - np.pi

        ranges = 0.25 + obs[OBS_LAYOUT["lidar_hit_fraction"]] * _SPAN
        left, right, front = ranges[_LEFT].min(), ranges[_RIGHT].min(), ranges[_FRONT].min()
        wall = 0.0
        if min(left, right) < self.wall_margin:
            wall = np.clip(left - right, -1.0, 1.0)
        steering = np.clip(self.k_heading * bearing + self.k_wall * wall, -1.0, 1.0)

        throttle = self.cruise if distance > self.slow_radius else self.cruise * distance / self.slow_radius
        vx, vy = obs[OBS_LAYOUT["linear_velocity"]][:2]
        speed = np.cos(heading) * vx + np.sin(heading) * vy  # along the nose
        if front < self.front_stop + self.brake_time * max(speed, 0.0):
            throttle = -1.0 if speed > 0.05 else min(throttle, 0.0)
        return np.array([throttle, steering])
