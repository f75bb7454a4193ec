"""The racecar's visible parts (the URDF links that carry a mesh) and their poses, to draw the car as it is."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

DRAWN_LINKS = (
    "chassis", "left_steering_hinge", "right_steering_hinge", "left_front_wheel", "right_front_wheel",
    "left_rear_wheel", "right_rear_wheel", "laser",
)
"""The links drawn: body, steering hinges, wheels and lidar (the differential's inner gears are hidden)."""


@dataclass(frozen=True)
class CarPart:
    """One drawn link of the racecar, from PyBullet's visual shape data of its URDF.

    Attributes:
        name: the URDF link name, e.g. ``"left_front_wheel"``.
        link: PyBullet's link index (-1 for the base, the chassis).
        mesh: the mesh file (STL or OBJ) the URDF names.
        scale: (3,) the mesh scale.
        color: RGBA in 0-255, the URDF material's colour.
    """

    name: str
    link: int
    mesh: Path
    scale: tuple[float, float, float]
    color: tuple[int, int, int, int]


class CarPartPoses:
    """Reads the parts of a loaded racecar and, at any moment, their poses in the car's base frame.

    A part's pose is its mesh frame (the URDF link frame composed with the visual origin) relative to
    the base's pose as ``getBasePositionAndOrientation`` reports it (the chassis's centre of mass).
    """

    def __init__(self, client, body: int) -> None:
        self._p, self._body = client, body
        names = {-1: client.getBodyInfo(body)[0].decode()}
        names.update({j: client.getJointInfo(body, j)[12].decode() for j in range(client.getNumJoints(body))})
        parts, visual = [], {}
        for shape in client.getVisualShapeData(body):
            link, mesh = int(shape[1]), shape[4].decode()
            if names[link] not in DRAWN_LINKS or not mesh or link in visual:
                continue
            visual[link] = (shape[5], shape[6])
            color = tuple(int(round(255 * c)) for c in shape[7])
            parts.append(CarPart(names[link], link, Path(mesh), tuple(float(s) for s in shape[3]), color))
        self.parts: tuple[CarPart, ...] = tuple(sorted(parts, key=lambda part: part.link))
        self._links = [part.link for part in self.parts if part.link >= 0]
        self._is_link = [part.link >= 0 for part in self.parts]
        self._offsets = [None if visual[part.link] == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)) else visual[part.link]
                         for part in self.parts]  # the visual origin in the link frame; None where it is the identity
        self._base_link = client.invertTransform(*client.getDynamicsInfo(body, -1)[3:5])  # seen from the base's CoM

    def poses(self) -> np.ndarray:
        """``(len(parts), 7)``: each part's position (x, y, z) and quaternion (x, y, z, w) in the base frame."""
        p = self._p
        inverse = p.invertTransform(*p.getBasePositionAndOrientation(self._body))
        states = iter(p.getLinkStates(self._body, self._links, computeForwardKinematics=1))
        out = np.empty((len(self.parts), 7))
        for i, (is_link, offset) in enumerate(zip(self._is_link, self._offsets, strict=True)):
            if is_link:
                state = next(states)
                frame = p.multiplyTransforms(*inverse, state[4], state[5])
            else:
                frame = self._base_link
            if offset is not None:
                frame = p.multiplyTransforms(*frame, *offset)
            out[i, :3], out[i, 3:] = frame
        return out
