"""Drawing the scene in a Rerun recording: walls, goal, the racecar from its URDF meshes, lidar and paths.

Shared by the training recording (``primitives.runs.recording``) and the composer's (``composer.recording``),
so a car looks the same in both. Every function logs under the entity path it is given.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

os.environ.setdefault("RERUN_ANALYTICS", "0")

import rerun as rr  # noqa: E402  (analytics must be off before the import)
import rerun.blueprint as rrb  # noqa: E402

from envs.car_parts import CarPart  # noqa: E402

HIT, MISS = (230, 60, 60, 255), (150, 150, 150, 60)
WALL, GOAL, CAR, TRAIL = (140, 140, 155, 255), (40, 200, 80, 255), (50, 110, 230, 255), (240, 170, 40, 255)
TYRE = (35, 35, 35, 255)
"""The wheels' colour (their URDF material is a white that stands for a texture)."""
CAR_BOX = ((-0.08, 0.0, 0.05), (0.23, 0.16, 0.05))
"""Centre and half sizes (m) of the car's box in its base frame, drawn when no URDF parts are given."""
OUTCOME_COLORS = {
    "arrived": (40, 200, 80, 255),
    "passed-through": (240, 170, 40, 255),
    "collided": (230, 60, 60, 255),
    "short": (120, 120, 200, 255),
}
"""A path's colour by its episode's outcome (``primitives.outcome.OUTCOMES``; short: ended away from the goal)."""
STEP_COLORS = ((240, 170, 40, 255), (60, 170, 230, 255), (200, 90, 200, 255), (90, 200, 120, 255),
               (230, 110, 60, 255), (150, 150, 230, 255))
"""Colours of a compound task's steps, in turn: the path is coloured by the primitive that drove it."""


def log_walls(rec: rr.RecordingStream, path: str, walls: Sequence) -> None:
    """The walls (``envs.Wall``) as solid boxes, static."""
    if walls:
        rec.log(path, rr.Boxes3D(
            centers=[[w.center[0], w.center[1], w.height / 2] for w in walls],
            half_sizes=[[w.half_extents[0], w.half_extents[1], w.height / 2] for w in walls],
            colors=[WALL] * len(walls), fill_mode="solid",
        ), static=True)


def log_car_model(rec: rr.RecordingStream, path: str, parts: Sequence[CarPart], static: bool = False) -> None:
    """The car's meshes, one child entity per URDF link (``path/<link>``), or a box without parts.

    Logged at the current time unless ``static``, so that a car shows from its first episode on, not before.
    """
    if not parts:
        centre, half = CAR_BOX
        rec.log(f"{path}/body", rr.Boxes3D(centers=[centre], half_sizes=[half], colors=[CAR], fill_mode="solid"),
                static=static)
        return
    for part in parts:
        color = TYRE if part.name.endswith("_wheel") else part.color
        rec.log(f"{path}/{part.name}", rr.Asset3D(path=part.mesh, albedo_factor=color), static=static)


def log_car_pose(rec: rr.RecordingStream, path: str, position, orientation, parts: Sequence[CarPart] = (),
                 part_poses: np.ndarray | None = None) -> None:
    """The car's base pose at ``path`` and, given the parts' poses in the base frame, each link's."""
    rec.log(path, rr.Transform3D(translation=position, quaternion=rr.Quaternion(xyzw=orientation)))
    if part_poses is not None:
        for part, pose in zip(parts, part_poses, strict=True):
            rec.log(f"{path}/{part.name}", rr.Transform3D(
                translation=pose[:3], quaternion=rr.Quaternion(xyzw=pose[3:]), scale=part.scale))


def log_lidar(rec: rr.RecordingStream, path: str, origin, points: np.ndarray, hit: np.ndarray) -> None:
    """The lidar's fan of rays (red: hit, grey: miss) at ``path/rays`` and its hits at ``path/hits``."""
    strips = np.stack([np.broadcast_to(origin, points.shape), points], axis=1)
    rec.log(f"{path}/rays", rr.LineStrips3D(strips, colors=np.where(hit[:, None], HIT, MISS), radii=0.004))
    rec.log(f"{path}/hits", rr.Points3D(points[hit], colors=HIT, radii=0.02))


def send_car_poses(rec: rr.RecordingStream, path: str, indexes: Sequence[rr.TimeColumn], positions: np.ndarray,
                   orientations: np.ndarray, parts: Sequence[CarPart] = (), part_poses: np.ndarray | None = None) -> None:
    """``log_car_pose`` for a whole episode in one message per entity: row i at ``indexes``' i-th times.

    ``positions`` is ``(n, 3)``, ``orientations`` ``(n, 4)`` xyzw and ``part_poses`` ``(n, parts, 7)``.
    """
    rec.send_columns(path, indexes=indexes, columns=rr.Transform3D.columns(
        translation=positions, quaternion=orientations))
    if part_poses is not None:
        n = len(positions)
        for k, part in enumerate(parts):
            rec.send_columns(f"{path}/{part.name}", indexes=indexes, columns=rr.Transform3D.columns(
                translation=part_poses[:, k, :3], quaternion=part_poses[:, k, 3:],
                scale=np.broadcast_to(np.asarray(part.scale, dtype=np.float32), (n, 3))))


def send_lidar(rec: rr.RecordingStream, path: str, indexes: Sequence[rr.TimeColumn], origins: np.ndarray,
               points: np.ndarray, hits: np.ndarray) -> None:
    """``log_lidar`` for a whole episode in one message per entity: ``origins`` ``(n, 3)``, ``points``
    ``(n, rays, 3)``, ``hits`` ``(n, rays)``."""
    n, rays = hits.shape
    strips = np.stack([np.broadcast_to(origins[:, None, :], points.shape), points], axis=2).reshape(n * rays, 2, 3)
    flat_hits = hits.reshape(-1)
    rec.send_columns(f"{path}/rays", indexes=indexes, columns=rr.LineStrips3D.columns(
        strips=strips, colors=np.where(flat_hits[:, None], HIT, MISS),
        radii=np.full(n * rays, 0.004, dtype=np.float32)).partition(np.full(n, rays)))
    count = int(flat_hits.sum())
    rec.send_columns(f"{path}/hits", indexes=indexes, columns=rr.Points3D.columns(
        positions=points[hits].reshape(count, 3), colors=np.tile(HIT, (count, 1)),
        radii=np.full(count, 0.02, dtype=np.float32)).partition(hits.sum(axis=1)))


def log_goal(rec: rr.RecordingStream, path: str, goal, radius: float | None = None) -> None:
    """The goal as a post at ``path`` and, given ``radius``, its ring at ``path/radius``."""
    rec.log(path, rr.Boxes3D(centers=[[goal[0], goal[1], 0.15]], half_sizes=[[0.08, 0.08, 0.15]], colors=[GOAL],
                             fill_mode="solid"))
    if radius is not None:
        angles = np.linspace(0.0, 2.0 * math.pi, 33)
        ring = np.stack([goal[0] + radius * np.cos(angles), goal[1] + radius * np.sin(angles),
                         np.full_like(angles, 0.01)], axis=1)
        rec.log(f"{path}/radius", rr.LineStrips3D([ring], colors=[GOAL], radii=0.01))


def chase_view(car: str, name: str, contents: Sequence[str] | str = "$origin/**", origin: str = "world",
               start=(0.0, 0.0)) -> rrb.Spatial3DView:
    """A 3D view whose eye follows ``car`` (an entity path), from behind and above a car starting at ``start``
    facing +y."""
    x, y = start
    eye = rrb.EyeControls3D(position=[x - 0.4, y - 1.0, 1.4], look_target=[x, y + 1.2, 0.0], eye_up=[0.0, 0.0, 1.0],
                            tracking_entity=car)
    return rrb.Spatial3DView(name=name, origin=origin, contents=contents, eye_controls=eye)


def map_view(name: str, centre=(0.0, 4.0), height: float = 14.0, origin: str = "world",
             contents: Sequence[str] | str = "$origin/**") -> rrb.Spatial3DView:
    """A top-down view (a map) of the ground around ``centre``, seen from ``height`` metres up, +y up the screen."""
    x, y = centre
    eye = rrb.EyeControls3D(position=[x, y - 0.01, height], look_target=[x, y, 0.0], eye_up=[0.0, 1.0, 0.0])
    return rrb.Spatial3DView(name=name, origin=origin, contents=contents, eye_controls=eye)
