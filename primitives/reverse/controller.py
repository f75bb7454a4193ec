"""A hand-written reverse: back toward the goal at a walking pace, holding the heading, braking onto it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs import OBS_LAYOUT
from envs.frame import yaw_of
from primitives.scripted import PerObservationController


@dataclass
class ReverseController(PerObservationController):
    """Backs along the task frame's +y (the nose along -y), steering the tail back onto the axis.

    throttle = -min(``speed``, d / ``slow_distance``) with d the goal distance ahead along +y (``obs[7]``);
    steering = clip(``k_heading`` x (yaw - yaw*)), where yaw* = -pi/2 + clip(``k_lateral`` x, +-0.4)
    points the tail back at the axis. Reversing, left steering turns the nose clockwise.
    """

    speed: float = 0.5
    slow_distance: float = 0.6
    k_heading: float = 2.0
    k_lateral: float = 1.0

    def _act_one(self, obs: np.ndarray) -> np.ndarray:
        x = float(obs[OBS_LAYOUT["position"]][0])
        remaining = float(obs[OBS_LAYOUT["goal_distance"]][0])
        wanted = -np.pi / 2 + np.clip(self.k_lateral * x, -0.4, 0.4)
        error = (yaw_of(obs[OBS_LAYOUT["orientation"]]) - wanted + np.pi) % (2 * np.pi) - np.pi
        steering = np.clip(self.k_heading * error, -1.0, 1.0)
        throttle = -np.clip(remaining / self.slow_distance, -1.0, 1.0) * self.speed
        return np.array([throttle, steering])
