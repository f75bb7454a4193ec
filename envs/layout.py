"""The 414-value observation of the thesis (section 4.3), slice by slice."""

from __future__ import annotations

NUM_RAYS = 100
"""Lidar rays per scan."""

OBS_LAYOUT: dict[str, slice] = {
    "position": slice(0, 3),
    "orientation": slice(3, 7),
    "goal_distance": slice(7, 8),
    "linear_velocity": slice(8, 11),
    "angular_velocity": slice(11, 14),
    "lidar_hit_fraction": slice(14, 14 + NUM_RAYS),
    "lidar_hit_point": slice(14 + NUM_RAYS, 14 + 4 * NUM_RAYS),
}
"""Named slices of the observation vector, in the thesis's order."""

OBS_SIZE = 14 + 4 * NUM_RAYS
"""Length of the observation vector (414)."""

OBS_LIMIT = 1.0e6
"""Largest magnitude of any observation value (m, m/s, rad/s): a world 1000 km across. The
observation space's bounds, and what an exported policy accepts: its float32 layers overflow to
NaN from about 1e37."""

ACTION_SIZE = 2
"""[throttle, steering], each in [-1, 1]."""
