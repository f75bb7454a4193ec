"""``goal-frame``: forward-to-goal's observation seen from the car, for its tuned networks.

The thesis's observation gives the goal only as a distance and the car's pose in the task frame
(goal on the +y axis), and the lidar twice: as hit fractions and as hit points in task-frame
coordinates, which change with where the world's walls happen to be. The encoder keeps what a
goal-reaching controller needs, in the car's own frame, computed from those 414 values:

| Output | Meaning                                                                  | Unit  |
|--------|--------------------------------------------------------------------------|-------|
| 0      | goal ahead of the nose (body-frame x of the goal)                        | m     |
| 1      | goal to the left of the nose (body-frame y of the goal)                  | m     |
| 2      | planar distance to the goal (the observation's own value)                | m     |
| 3-4    | velocity along and across the nose                                       | m/s   |
| 5      | yaw rate                                                                 | rad/s |
| 6-105  | lidar hit fractions (the observation's 100)                              | -     |

``goal-bearing`` (``GoalBearingEncoder``) adds two outputs after output 5, the goal's bearing as
its sine and cosine (outputs 1 and 0 over output 2): the heading error as a number of the same
scale at 1 m and at 10 m, where the body-frame offset of a 1-degree error is 2 cm or 17 cm.

The goal sits at task-frame ``(0, y + sqrt(d^2 - x^2))``: ahead along +y, as the primitive's
initiation condition promises, or behind when the observation's distance is signed and negative
(``ArriveObjective``'s goal feature; with the thesis's unsigned distance the goal is always ahead).
``goal-bearing-fade`` (``GoalBearingFadeEncoder``) fades the bearing out over the last 0.25 m, where a goal
a centimetre away flips its direction each time the car rocks over it.
``goal-bearing-steady`` (``SteadyGoalBearingEncoder``) is ``goal-bearing`` without the velocity across
the nose and the yaw rate (outputs 4 and 5): the chassis rocks on its suspension at speed, and those
two values jump from step to step by more than the car's own turning does (a trained ``goal-bearing``
actor's steering moves 5 per m/s of sideways velocity, so the rocking becomes steering jitter).

Each encoder defines its left-right mirror (``mirror()``: the features of the world reflected across the
corridor's axis, for ``Actor(symmetric=True)``): the sideways values change sign, the lidar's rays
swap ends (ray i points at the angle ray 99 - i points at, mirrored), and of the actions the steering
changes sign (``action_mirror``).

``goal-bearing-dropout-proof`` (``DropoutProofEncoder``) is ``goal-bearing-fade`` with each ray the nearest hit of
itself and its neighbours, so that a ray dropping out does not read as open space.

Only multiplications, additions, a max-pool and a square root: the exported ONNX graph stays simple.
"""

from __future__ import annotations

import torch
from torch import nn

from envs import NUM_RAYS, OBS_LAYOUT, OBS_SIZE
from primitives.learners.encoders import mirror_reflection

OUT_DIM = 6 + NUM_RAYS
BEARING_OUT_DIM = OUT_DIM + 2


class GoalFrameEncoder(nn.Module):
    """``(batch, 414) -> (batch, 106)``: goal, velocity and lidar ranges in the car's frame (table above)."""

    action_mirror = (1.0, -1.0)
    """throttle kept, steering turned round by the left-right mirror"""

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__()
        if obs_dim != OBS_SIZE:
            raise ValueError(f"the goal-frame encoder reads forward-to-goal's {OBS_SIZE} values, got obs_dim {obs_dim}")
        self.obs_dim, self.out_dim = obs_dim, OUT_DIM
        self._lidar = OBS_LAYOUT["lidar_hit_fraction"]

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 106)`` for observations ``(batch, 414)``."""
        scalars, _, _, _ = self._scalars(obs)
        return torch.cat([scalars, obs[:, self._lidar]], dim=1)

    def mirror(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Index and sign of the left-right reflection: left, lateral velocity and yaw rate flip."""
        return mirror_reflection(self.out_dim, (1, 4, 5), 6)

    def _scalars(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Outputs 0-5 ``(batch, 6)``, and the goal's body-frame x, y and its distance ``(batch,)`` each."""
        x = obs[:, 0]
        qx, qy, qz, qw = obs[:, 3], obs[:, 4], obs[:, 5], obs[:, 6]
        signed = obs[:, 7]
        distance = signed.abs()
        cos_yaw = 1.0 - 2.0 * (qy * qy + qz * qz)
        sin_yaw = 2.0 * (qw * qz + qx * qy)
        norm = torch.sqrt(cos_yaw * cos_yaw + sin_yaw * sin_yaw).clamp_min(1e-6)
        cos_yaw, sin_yaw = cos_yaw / norm, sin_yaw / norm
        dx = -x
        dy = torch.sqrt((distance * distance - x * x).clamp_min(0.0))
        dy = torch.where(signed < 0.0, -dy, dy)
        ahead = cos_yaw * dx + sin_yaw * dy
        left = -sin_yaw * dx + cos_yaw * dy
        vx, vy = obs[:, 8], obs[:, 9]
        forward = cos_yaw * vx + sin_yaw * vy
        lateral = -sin_yaw * vx + cos_yaw * vy
        scalars = torch.stack([ahead, left, distance, forward, lateral, obs[:, 13]], dim=1)
        return scalars, ahead, left, distance


class GoalBearingEncoder(GoalFrameEncoder):
    """``(batch, 414) -> (batch, 108)``: ``GoalFrameEncoder``'s features with the goal's bearing (sin, cos)."""

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__(obs_dim)
        self.out_dim = BEARING_OUT_DIM

    fade_radius = 1e-3
    """metres: nearer the goal, the bearing's sine and cosine shrink with the distance (``GoalBearingFadeEncoder``)"""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 108)`` for observations ``(batch, 414)``."""
        scalars, ahead, left, distance = self._scalars(obs)
        scale = distance.clamp_min(self.fade_radius)
        bearing = torch.stack([left / scale, ahead / scale], dim=1)
        return torch.cat([scalars, bearing, obs[:, self._lidar]], dim=1)

    def mirror(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Index and sign of the left-right reflection: also the bearing's sine flips."""
        return mirror_reflection(self.out_dim, (1, 4, 5, 6), 8)


class GoalBearingFadeEncoder(GoalBearingEncoder):
    """``goal-bearing`` whose bearing fades out over the last ``fade_radius`` (0.25 m) to the goal.

    The direction of a goal a centimetre away is not a heading error: it flips by half a turn each time the
    rocking chassis crosses the goal, and with it the bearing's cosine (+1 -> -1) and sine. An actor of the
    ``goal-bearing`` encoder holding on the goal read that flip, and answered it with throttle +0.5 / -0.4 on
    alternate steps for the rest of the episode (seed 1 of the @8 recipe, continuous-path). Here outputs 6 and
    7 are the body-frame offsets over max(distance, 0.25 m): the sine and cosine beyond 0.25 m, shrinking
    continuously to zero at the goal.
    """

    fade_radius = 0.25


class DropoutProofEncoder(GoalBearingFadeEncoder):
    """``goal-bearing-fade`` whose lidar rays each read the nearest hit within ``window`` rays of their own.

    A lidar ray that drops out reports "no hit", the same as open space: an actor of the preset stopping
    before a wall read one dropped ray straight ahead as the way clear and drove into it (5-7% dropout, a wall
    before the goal; ``benchmarks/variation_sweep.py``). Here ray i is the minimum of the hit fractions of rays
    i - window to i + window (the fan's ends take what they have): up to ``window`` neighbouring dropouts in a
    row are filled from the rays beside them, and an obstacle widens by at most ``window`` rays (2.7 degrees each)
    on either side. The window is symmetric, so the mirror of the features is unchanged.
    """

    window = 2

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 108)`` for observations ``(batch, 414)``: the rays min-filtered."""
        features = super().forward(obs)
        farthest_of_negated = nn.functional.max_pool1d(
            -features[:, None, 8:], 2 * self.window + 1, stride=1, padding=self.window)  # pads with -inf
        return torch.cat([features[:, :8], -farthest_of_negated[:, 0]], dim=1)


class SteadyGoalBearingEncoder(GoalBearingEncoder):
    """``(batch, 414) -> (batch, 106)``: ``GoalBearingEncoder``'s features without outputs 4 and 5 (the rates)."""

    def __init__(self, obs_dim: int = OBS_SIZE) -> None:
        super().__init__(obs_dim)
        self.out_dim = BEARING_OUT_DIM - 2

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Features ``(batch, 106)`` for observations ``(batch, 414)``."""
        features = super().forward(obs)
        return torch.cat([features[:, :4], features[:, 6:]], dim=1)

    def mirror(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Index and sign of the left-right reflection: left and the bearing's sine flip."""
        return mirror_reflection(self.out_dim, (1, 4), 6)
