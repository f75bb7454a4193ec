"""``front-clearance``: forward-to-goal's throttle capped by the clearance the lidar sees in the car's path.

A learned forward-to-goal actor has to tell a wall it must stop for from one it only sees: trained to stop
before walls between it and its goal, the tuned actors also stopped for walls beside their path (the side
branch of ``composer/tasks/dead-end.toml``, 1.0-1.2 m short of the goal), and some seeds drove into a wall
straight ahead that training had taught them to stop for (a blocked corridor in
``benchmarks/variation_sweep.py``, 6-34% of its episodes). The shield takes the wall out of what the actor
must learn: a fixed rule, part of the actor and of its export, that no action can drive the car's nose into
what lies in its path.

| Step      | What it computes from the 414 values                                                       |
|-----------|--------------------------------------------------------------------------------------------|
| rays      | each of the 100 rays' hit point in the lidar's frame: range = 0.25 + fraction x 7.75 m     |
| path      | the rays whose hit lies ahead of the lidar and within ``half_width`` of its axis            |
| clearance | the nearest of those hits along the nose (8 m when the path reads clear)                    |
| cap       | throttle <= (clearance - ``stop_distance``) / ``approach_time`` / top speed, in [0, 1]     |

Steering passes unchanged, and so does any throttle under the cap (braking, reversing). Throttle sets the
wheels' target speed (1 = 1 m/s), so the cap is a speed limit that falls linearly from full speed at
``stop_distance`` + ``approach_time`` x 1 m/s to zero at ``stop_distance``. A ray that drops out reads as
no hit, and a wall across the path is seen by every ray within ``half_width`` of the axis (19 rays at
0.45 m, 9 at 1 m), so a dropout removes one of them. The car is 0.32 m wide and its nose 0.15 m ahead of
the lidar: at ``stop_distance`` 0.45 m the nose stops 0.3 m from the wall, outside the lidar's 0.25 m blind
zone. The rule is symmetric, so
a mirror-symmetric actor stays symmetric.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from envs import NUM_RAYS, OBS_LAYOUT, OBS_SIZE, TOP_SPEED
from envs.lidar import FIELD_OF_VIEW_DEG, MAX_RANGE, MIN_RANGE


class FrontClearanceShield(nn.Module):
    """``(obs (batch, 414), action (batch, 2)) -> action (batch, 2)`` with the throttle capped (table above)."""

    half_width = 0.22
    """m: half the width of the path the rays are read in (the car's 0.16 m and a margin)"""
    stop_distance = 0.45
    """m from the lidar: the speed limit is zero this near a wall in the path"""
    approach_time = 0.5
    """s: the limit rises by 1 m/s for every this many seconds of clearance past ``stop_distance``"""

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__()
        if obs_dim != OBS_SIZE:
            raise ValueError(f"the front-clearance shield reads forward-to-goal's {OBS_SIZE} values, got {obs_dim}")
        self.obs_dim = obs_dim
        half = math.radians(FIELD_OF_VIEW_DEG) / 2
        angles = torch.linspace(-half, half, NUM_RAYS)
        self.register_buffer("cos", torch.cos(angles), persistent=False)
        self.register_buffer("sin", torch.sin(angles), persistent=False)
        self._lidar = OBS_LAYOUT["lidar_hit_fraction"]

    def ranges(self, obs: torch.Tensor) -> torch.Tensor:
        """Each ray's range in metres ``(batch, NUM_RAYS)``, from its hit fraction."""
        return MIN_RANGE + obs[:, self._lidar] * (MAX_RANGE - MIN_RANGE)

    def clearance(self, obs: torch.Tensor) -> torch.Tensor:
        """Metres from the lidar to the nearest hit in the car's path ``(batch,)`` (``MAX_RANGE`` if none)."""
        ranges = self.ranges(obs)
        return self.nearest_along(ranges * self.cos, ranges * self.sin)

    def nearest_along(self, along: torch.Tensor, across: torch.Tensor) -> torch.Tensor:
        """The nearest hit ahead within ``half_width`` of a line, from the hits' coordinates along and across it."""
        in_path = (along > 0.0) & (across.abs() <= self.half_width)
        return torch.where(in_path, along, torch.full_like(along, MAX_RANGE)).amin(dim=1)

    def speed_limit(self, obs: torch.Tensor) -> torch.Tensor:
        """The throttle cap ``(batch,)`` in [0, 1]."""
        limit = (self.clearance(obs) - self.stop_distance) / self.approach_time / TOP_SPEED
        return limit.clamp(0.0, 1.0)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """``action`` with its throttle (column 0) at most ``speed_limit(obs)``."""
        throttle = torch.minimum(action[:, 0], self.speed_limit(obs).to(action.dtype))
        return torch.cat([throttle[:, None], action[:, 1:]], dim=1)
