"""The env's action and observation spaces, and the check every action passes."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from envs.layout import ACTION_SIZE, OBS_LAYOUT, OBS_LIMIT, OBS_SIZE


def action_space() -> gym.spaces.Box:
    """``Box(-1, 1, (2,), float32)``: throttle and steering."""
    return gym.spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)


def observation_space() -> gym.spaces.Box:
    """``Box(414,)`` float32: quaternion in [-1, 1], hit fractions in [0, 1], the rest within ``OBS_LIMIT``."""
    low = np.full(OBS_SIZE, -OBS_LIMIT, dtype=np.float32)
    high = np.full(OBS_SIZE, OBS_LIMIT, dtype=np.float32)
    low[OBS_LAYOUT["orientation"]], high[OBS_LAYOUT["orientation"]] = -1.0, 1.0
    low[OBS_LAYOUT["lidar_hit_fraction"]], high[OBS_LAYOUT["lidar_hit_fraction"]] = 0.0, 1.0
    return gym.spaces.Box(low, high, dtype=np.float32)


def validate_action(action: Any) -> np.ndarray:
    """Check an action and clip it into [-1, 1]; a wrong shape or a non-finite value raises ValueError."""
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (ACTION_SIZE,):
        raise ValueError(f"action has shape {a.shape}, expected ({ACTION_SIZE},) = [throttle, steering]")
    if not np.isfinite(a).all():
        raise ValueError(f"action {a.tolist()} is not finite; expected two finite values in [-1, 1]")
    return np.minimum(np.maximum(a, -1.0), 1.0)
