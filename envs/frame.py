"""Task frames: a planar rigid transform whose +y axis points toward a goal."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from envs.layout import OBS_LAYOUT


def yaw_of(orientation) -> float:
    """World angle (radians) of the car's nose for an (x, y, z, w) quaternion."""
    x, y, z, w = (float(v) for v in orientation)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions in PyBullet's (x, y, z, w) order; broadcasts over leading axes."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


@dataclass(frozen=True)
class TaskFrame:
    """A frame in the ground plane: origin ``(x, y)`` and the world yaw of its +y axis.

    ``heading`` is the world angle (radians, counter-clockwise from world +x) of the direction the
    frame calls +y, so a goal straight along ``heading`` from ``origin`` lies on the frame's +y axis.
    Heights (z) are left unchanged.
    """

    origin: tuple[float, float] = (0.0, 0.0)
    heading: float = math.pi / 2
    origin_xyz: np.ndarray = field(init=False, repr=False, compare=False)
    """(3,) the origin as a point at ground height."""

    def __post_init__(self) -> None:
        c, s = math.cos(self.yaw_offset), math.sin(self.yaw_offset)
        half = -0.5 * self.yaw_offset
        # cached: the env transforms every step's observation with these
        object.__setattr__(self, "_world_to_frame", np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]))
        object.__setattr__(self, "_inverse_yaw", np.array([0.0, 0.0, math.sin(half), math.cos(half)]))
        object.__setattr__(self, "origin_xyz", np.array([self.origin[0], self.origin[1], 0.0]))

    @staticmethod
    def toward(origin: tuple[float, float], goal: tuple[float, float]) -> TaskFrame:
        """The frame at ``origin`` whose +y axis points at ``goal``."""
        dx, dy = goal[0] - origin[0], goal[1] - origin[1]
        if dx == 0.0 and dy == 0.0:
            raise ValueError(f"goal {goal} equals the frame origin {origin}: no direction to point +y at")
        return TaskFrame((float(origin[0]), float(origin[1])), math.atan2(dy, dx))

    @property
    def yaw_offset(self) -> float:
        """Rotation (radians) from the world frame to this frame's axes."""
        return self.heading - math.pi / 2

    def vectors_to_frame(self, v: np.ndarray) -> np.ndarray:
        """World vectors ``(..., 3)`` (velocities, directions) expressed in this frame."""
        return v @ self._world_to_frame.T

    def points_to_frame(self, p: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` expressed in this frame."""
        return (np.asarray(p, dtype=np.float64) - self.origin_xyz) @ self._world_to_frame.T

    def points_to_world(self, p: np.ndarray) -> np.ndarray:
        """Points ``(..., 3)`` of this frame expressed in the world."""
        return np.asarray(p, dtype=np.float64) @ self._world_to_frame + self.origin_xyz

    def quaternion_to_frame(self, q: np.ndarray) -> np.ndarray:
        """A world orientation ``(..., 4)`` (x, y, z, w) expressed in this frame, with ``w >= 0``.

        q and -q are the same rotation; keeping the sign with ``w >= 0`` gives a policy one input for
        one orientation, whichever frame it was expressed from.
        """
        q = np.asarray(q, dtype=np.float64)
        if q.ndim == 1:  # the env's per-step case, without the broadcasting machinery
            _, _, bz, bw = self._inverse_yaw
            x, y, z, w = q
            out = np.array([bw * x - bz * y, bw * y + bz * x, bw * z + bz * w, bw * w - bz * z])
            return -out if out[3] < 0.0 else out
        out = _quat_multiply(self._inverse_yaw, q)
        return np.where(out[..., 3:4] < 0.0, -out, out)

    def relative_to(self, parent: TaskFrame) -> TaskFrame:
        """The same frame described in the coordinates of ``parent`` (both given in the world)."""
        (x, y, _), = parent.points_to_frame(np.array([[self.origin[0], self.origin[1], 0.0]]))
        return TaskFrame((float(x), float(y)), self.heading - parent.yaw_offset)


def reframe_observation(obs: np.ndarray, frame: TaskFrame, goal_distance: float | None = None) -> np.ndarray:
    """Re-express observations ``(..., 414)`` given in some frame F into ``frame`` (described in F).

    Positions, hit points, velocities and the orientation are transformed; the lidar hit fractions
    do not depend on the frame. ``goal_distance``, when given, replaces the goal-distance value,
    since a new frame usually comes with a new goal. Returns a new float32 array.
    """
    obs = np.asarray(obs, dtype=np.float64)
    out = obs.copy()
    out[..., OBS_LAYOUT["position"]] = frame.points_to_frame(obs[..., OBS_LAYOUT["position"]])
    out[..., OBS_LAYOUT["orientation"]] = frame.quaternion_to_frame(obs[..., OBS_LAYOUT["orientation"]])
    for name in ("linear_velocity", "angular_velocity"):
        out[..., OBS_LAYOUT[name]] = frame.vectors_to_frame(obs[..., OBS_LAYOUT[name]])
    hits = obs[..., OBS_LAYOUT["lidar_hit_point"]].reshape(*obs.shape[:-1], -1, 3)
    out[..., OBS_LAYOUT["lidar_hit_point"]] = frame.points_to_frame(hits).reshape(*obs.shape[:-1], -1)
    if goal_distance is not None:
        out[..., OBS_LAYOUT["goal_distance"]] = goal_distance
    return out.astype(np.float32)


class FrameBatch:
    """One ``TaskFrame`` per car, stacked: the same transforms as ``TaskFrame``'s, for ``(n, ..., 3)`` arrays."""

    def __init__(self, frames: list[TaskFrame]) -> None:
        self._rotations = np.stack([f._world_to_frame for f in frames])  # (n, 3, 3)
        self._inverse_yaws = np.stack([f._inverse_yaw for f in frames])  # (n, 4)
        self._origins = np.stack([f.origin_xyz for f in frames])  # (n, 3)

    def set(self, k: int, frame: TaskFrame) -> None:
        """Car ``k``'s frame becomes ``frame``."""
        self._rotations[k] = frame._world_to_frame
        self._inverse_yaws[k] = frame._inverse_yaw
        self._origins[k] = frame.origin_xyz

    def vectors_to_frame(self, v: np.ndarray, cars=slice(None)) -> np.ndarray:
        """World vectors ``(m, 3)`` or ``(m, r, 3)`` of the cars ``cars`` (indices), each in its own frame."""
        return np.einsum("n...j,nij->n...i", v, self._rotations[cars])

    def points_to_frame(self, p: np.ndarray, cars=slice(None)) -> np.ndarray:
        """World points ``(m, 3)`` or ``(m, r, 3)`` of the cars ``cars``, each in its own frame."""
        origins = self._origins[cars]
        return self.vectors_to_frame(p - (origins if p.ndim == 2 else origins[:, None, :]), cars)

    def quaternion_to_frame(self, q: np.ndarray, cars=slice(None)) -> np.ndarray:
        """World orientations ``(m, 4)`` (x, y, z, w) of the cars ``cars``, each in its frame, with ``w >= 0``."""
        out = _quat_multiply(self._inverse_yaws[cars], q)
        return np.where(out[:, 3:4] < 0.0, -out, out)
