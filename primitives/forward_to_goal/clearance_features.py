"""The ``goal-clearance`` encoders: forward-to-goal's observation as the goal, the car's motion and its clearances.

Every tuned encoder before this one handed the actor the lidar's 100 rays, and the actors read the scene from
their pattern: trained to stop before a wall across the corridor, seeds stopped 0.9-1.2 m short of a goal where
walls stood beside or oblique to their path (a side branch, a lane change after a turn), and crept in where the
rays saw nothing at all (open ground, 2% of training's episodes). The reward depends on walls through one number,
the clearance in the car's path (``Situation.clearance_ahead``), and the scripted controller keeps off walls
with two more, the nearest wall on either side. These encoders give the actor those instead of the rays:

| Output | Meaning                                                                         | Unit  |
|--------|---------------------------------------------------------------------------------|-------|
| 0-7    | ``goal-bearing-fade``'s outputs 0-7 (goal ahead / left, distance, velocity along |       |
|        | and across the nose, yaw rate, the goal's fading bearing as sine and cosine)    |       |
| 8      | clearance in the car's path (the ``front-clearance`` shield's), at most 3 m     | m     |
| 9      | nearest hit of the rays 20-135 degrees to the left, at most 2 m                 | m     |
| 10     | the same to the right                                                           | m     |
| 11     | ``goal-clearance-line`` only: clearance along the line to the goal, at most 3 m | m     |

A wall farther than the caps reads as the cap, so open ground, a wide corridor and a corridor with no wall
ahead look alike, as they should to a car that needs no wall to reach its goal. ``goal-clearance-near``
(``NearClearanceEncoder``) reads the sides to 0.8 m only, 20-110 degrees off the nose, and ``goal-clearance-line``
(``GoalLineClearanceEncoder``, the tuned preset's) adds output 11 to it. A ray that drops out reads as
no hit and a wall is seen by many rays, so a clearance, a minimum, ignores single dropouts. The mirror swaps
outputs 9 and 10 and turns the sideways values round.
"""

from __future__ import annotations

import torch
from torch import nn

from envs import NUM_RAYS, OBS_LAYOUT, OBS_SIZE
from envs.lidar import FIELD_OF_VIEW_DEG, MAX_RANGE, MIN_RANGE
from primitives.forward_to_goal.features import GoalBearingFadeEncoder
from primitives.forward_to_goal.shield import FrontClearanceShield

GOAL_FEATURES = 8
"""the first outputs, ``goal-bearing-fade``'s own"""


class GoalClearanceEncoder(nn.Module):
    """``(batch, 414) -> (batch, 11)``: the goal, the car's motion and three clearances (table above)."""

    action_mirror = GoalBearingFadeEncoder.action_mirror
    path_cap = 3.0
    """m: the path clearance reads at most this (a wall farther ahead asks nothing of the speed)"""
    side_cap = 2.0
    """m: a side clearance reads at most this"""
    side_angles = (20.0, 135.0)
    """degrees off the nose of the rays a side clearance is the nearest hit of"""

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__()
        self.goal = GoalBearingFadeEncoder(obs_dim)
        self.path = FrontClearanceShield(obs_dim)
        self.obs_dim, self.out_dim = obs_dim, GOAL_FEATURES + 3
        angles = torch.linspace(-FIELD_OF_VIEW_DEG / 2, FIELD_OF_VIEW_DEG / 2, NUM_RAYS)
        left = torch.nonzero((angles >= self.side_angles[0]) & (angles <= self.side_angles[1]))[:, 0]
        lidar = OBS_LAYOUT["lidar_hit_fraction"]
        # the rays run from the right to the left, so each side is a slice of them (a plain slice in ONNX)
        self._left = slice(lidar.start + int(left[0]), lidar.start + int(left[-1]) + 1)
        self._right = slice(lidar.start + NUM_RAYS - 1 - int(left[-1]), lidar.start + NUM_RAYS - int(left[0]))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 11)`` for observations ``(batch, 414)``."""
        goal = self.goal(obs)[:, :GOAL_FEATURES]
        path = self.path.clearance(obs).clamp(max=self.path_cap)
        left, right = (
            (MIN_RANGE + obs[:, side].amin(dim=1) * (MAX_RANGE - MIN_RANGE)).clamp(max=self.side_cap)
            for side in (self._left, self._right)
        )
        return torch.cat([goal, path[:, None], left[:, None], right[:, None]], dim=1)

    def mirror(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Index and sign of the left-right reflection: the sideways values flip, the side clearances swap."""
        index = torch.arange(self.out_dim)
        index[GOAL_FEATURES + 1], index[GOAL_FEATURES + 2] = GOAL_FEATURES + 2, GOAL_FEATURES + 1
        sign = torch.ones(self.out_dim)
        sign[[1, 4, 5, 6]] = -1.0
        return index, sign


class NearClearanceEncoder(GoalClearanceEncoder):
    """``goal-clearance`` whose side clearances see only walls within 0.8 m, 20-110 degrees off the nose.

    Read out to 2 m, the side walls of a 2 m corridor (1 m from the lidar) were one more thing to steer by: two
    seeds in five weaved in continuous-path's corridor (mean yaw rate at cruise 0.016-0.024 rad/s against the
    controller's 0.007), charged by equation 4, where on open ground they did not. The controller keeps off a
    side wall only nearer than 0.6 m; here a corridor wider than about 1.6 m reads as open ground, and the rays
    behind the car (a back wall) are left out.
    """

    side_cap = 0.8
    side_angles = (20.0, 110.0)


class GoalLineClearanceEncoder(NearClearanceEncoder):
    """``goal-clearance-near`` and a twelfth output: the clearance along the straight line to the goal, at most 3 m.

    The path clearance is read along the nose. Facing a side wall of a 1.1 m corridor after a start 1 rad off, it
    reads the wall 0.3-0.5 m ahead, as it does for a wall across the corridor before the goal, and one seed in five
    held still there (the shield caps its throttle at zero) where the way to the goal was open. Output 11 reads
    the rays' hits within the shield's ``half_width`` of the line from the lidar toward the goal: that line is
    clear up to the goal when the way is open, and stops at the wall when a wall stands before the goal. It is its
    own mirror image, so the reflection is ``goal-clearance-near``'s with output 11 kept.
    """

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__(obs_dim)
        self.out_dim = GOAL_FEATURES + 4

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 12)`` for observations ``(batch, 414)``."""
        features = super().forward(obs)
        ahead, left, distance = features[:, 0], features[:, 1], features[:, 2].clamp_min(1e-3)
        toward_x, toward_y = ahead / distance, left / distance
        ranges = self.path.ranges(obs)
        hit_x, hit_y = ranges * self.path.cos, ranges * self.path.sin
        along = hit_x * toward_x[:, None] + hit_y * toward_y[:, None]
        across = hit_y * toward_x[:, None] - hit_x * toward_y[:, None]
        line = self.path.nearest_along(along, across).clamp(max=self.path_cap)
        return torch.cat([features, line[:, None]], dim=1)
