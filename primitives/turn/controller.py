"""A hand-written turn: full steering toward the target heading, easing off as the error closes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs import OBS_LAYOUT


@dataclass
class TurnController:
    """steering = clip(``k_heading`` x e - ``k_rate`` x yaw rate), throttle ``cruise``; e is ``obs[7]``.

    ``act(obs)`` takes ``(414,)`` or ``(batch, 414)`` and returns actions of the same leading shape.
    """

    k_heading: float = 3.0
    k_rate: float = 0.8
    cruise: float = 0.5

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions ``(..., 2)`` for observations ``(..., 414)``."""
        obs = np.asarray(obs, dtype=np.float64)
        error = obs[..., OBS_LAYOUT["goal_distance"].start]
        rate = obs[..., OBS_LAYOUT["angular_velocity"].start + 2]
        steering = np.clip(self.k_heading * error - self.k_rate * rate, -1.0, 1.0)
        throttle = np.full_like(steering, self.cruise)
        return np.stack([throttle, steering], axis=-1).astype(np.float32)
