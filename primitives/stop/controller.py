"""A hand-written stop: full brake while rolling forward, then hold; steering damps any turning."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs import OBS_LAYOUT
from envs.frame import yaw_of
from primitives.scripted import PerObservationController


@dataclass
class StopController(PerObservationController):
    """Full brake while rolling, then hold; steering damps the turning.

    throttle = -1 while the speed along the nose is over ``brake_until``, else 0 (the wheels hold);
    steering = -``k_rate`` x yaw rate. ``act(obs)`` takes ``(414,)`` or ``(batch, 414)`` and returns actions of
    the same leading shape.
    """

    brake_until: float = 0.15
    k_rate: float = 1.0

    def _act_one(self, obs: np.ndarray) -> np.ndarray:
        yaw = yaw_of(obs[OBS_LAYOUT["orientation"]])
        vx, vy = obs[OBS_LAYOUT["linear_velocity"]][:2]
        along = np.cos(yaw) * vx + np.sin(yaw) * vy
        throttle = -1.0 if along > self.brake_until else 0.0
        steering = np.clip(-self.k_rate * obs[OBS_LAYOUT["angular_velocity"]][2], -1.0, 1.0)
        return np.array([throttle, steering])
