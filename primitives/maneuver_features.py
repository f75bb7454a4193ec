"""``maneuver-heading`` and ``maneuver-distance``: a maneuver's observation seen from the car, with its mirror.

The maneuvers' goals are relative to the car's start pose, so what a controller needs is the goal value,
where the car is and how it faces in the task frame and how it moves in its own frame:

| Output | Meaning                                                                  | Unit  |
|--------|--------------------------------------------------------------------------|-------|
| 0      | the goal value ``obs[7]`` (a turn's heading error, a distance)           | rad, m|
| 1-2    | position in the task frame (x across, y along the start's +y)            | m     |
| 3-4    | sine and cosine of the nose's angle from the task frame's +y             | -     |
| 5-6    | velocity along and across the nose                                       | m/s   |
| 7      | yaw rate                                                                 | rad/s |

Not the lidar: a maneuver needs none (its task gives it room, the composer's guard watches the walls),
and a turn that read it failed where the walls stood nearer than in its training distribution: an actor
with the lidar (seed 1, 100% finished in its own worlds) timed out in 3 of 5 episodes of the L-corridor,
whose walls stand 1 m from the car, overshooting the heading by 0.3 rad and not coming back.

The left-right mirror (``mirror()``, for ``Actor(symmetric=True)``) flips outputs 1, 3, 6 and 7;
``maneuver-heading`` (``turn``) flips the goal value too: a left turn's mirror is a right turn. A
symmetric actor then turns left exactly as it turns right.
"""

from __future__ import annotations

import torch
from torch import nn

from envs import OBS_SIZE
from primitives.learners.encoders import mirror_reflection

OUT_DIM = 8


class ManeuverEncoder(nn.Module):
    """``(batch, 414) -> (batch, 8)``: the table above; ``goal_is_odd``: the goal value flips in the mirror."""

    action_mirror = (1.0, -1.0)
    """throttle kept, steering turned round by the left-right mirror"""
    goal_is_odd = False

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__()
        if obs_dim != OBS_SIZE:
            raise ValueError(f"the maneuver encoders read the {OBS_SIZE} observation values, got obs_dim {obs_dim}")
        self.obs_dim, self.out_dim = obs_dim, OUT_DIM

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 8)`` for observations ``(batch, 414)``."""
        qx, qy, qz, qw = obs[:, 3], obs[:, 4], obs[:, 5], obs[:, 6]
        cos_yaw = 1.0 - 2.0 * (qy * qy + qz * qz)
        sin_yaw = 2.0 * (qw * qz + qx * qy)
        norm = torch.sqrt(cos_yaw * cos_yaw + sin_yaw * sin_yaw).clamp_min(1e-6)
        cos_yaw, sin_yaw = cos_yaw / norm, sin_yaw / norm
        vx, vy = obs[:, 8], obs[:, 9]
        forward = cos_yaw * vx + sin_yaw * vy
        lateral = -sin_yaw * vx + cos_yaw * vy
        # the nose's angle from +y: sin(yaw - pi/2) = -cos(yaw), cos(yaw - pi/2) = sin(yaw)
        return torch.stack([obs[:, 7], obs[:, 0], obs[:, 1], -cos_yaw, sin_yaw, forward, lateral, obs[:, 13]], dim=1)

    def mirror(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Index and sign of the left-right reflection."""
        return mirror_reflection(self.out_dim, (0, 1, 3, 6, 7) if self.goal_is_odd else (1, 3, 6, 7))


class HeadingManeuverEncoder(ManeuverEncoder):
    """``maneuver-heading``: the goal value is a signed heading error, which the mirror flips."""

    goal_is_odd = True


__all__ = ["HeadingManeuverEncoder", "ManeuverEncoder"]
