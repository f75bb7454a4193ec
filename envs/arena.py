"""The physics world of one env: gravity, ground, the racecar, the walls and the goal marker."""

from __future__ import annotations

import math

import numpy as np

from envs.bullet import connect
from envs.racecar import Racecar
from envs.world_distribution import MovableWalls
from envs.worlds import Wall

TIME_STEP = 0.01
"""Physics time step (s): 100 Hz."""
CONTACT_TOLERANCE = 1e-3
"""A contact point closer than this (m) counts as touching a wall."""
_WALL_COLOR = [0.55, 0.55, 0.6, 1]
_GOAL_COLOR = [0.1, 0.8, 0.2, 0.6]
_PARKED_BEYOND = 100.0  # m: a movable wall this far out is parked (absent from the episode)


class Arena:
    """A PyBullet client of its own holding one world, settled once and restored at every reset.

    The walls are a fixed world's walls as one static compound body, or, for a world distribution
    (``movable_walls``), four boxes that ``MovableWalls.place`` moves at each reset (seven with
    ``side_openings``: a side wall's far part and a branch's two walls).

    Attributes:
        client: the PyBullet client (DIRECT mode).
        car: the ``Racecar``.
        ground: the plane's body id.
        walls: the fixed walls' body id, or None.
        movable_walls: the distribution's ``MovableWalls``, or None.
        goal_marker: the goal disc's body id (visual only).
    """

    def __init__(self, walls: tuple[Wall, ...], *, movable_walls: bool, goal_radius: float,
                 side_openings: bool = False) -> None:
        self.client = p = connect()
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(TIME_STEP)
        # restoreState keeps the contact manifolds' order, which earlier episodes shuffle and the solver
        # follows; sorted pairs make an episode depend on its seed and actions only (exact resume).
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        self.car = Racecar(p)
        self.ground = p.loadURDF("plane.urdf")
        self.movable_walls = MovableWalls(p, openings=side_openings) if movable_walls else None
        self.walls = add_walls(p, walls)
        self._wall_bodies = frozenset(
            self.movable_walls.bodies if self.movable_walls else (() if self.walls is None else (self.walls,))
        )
        marker = p.createVisualShape(p.GEOM_CYLINDER, radius=goal_radius, length=0.01, rgbaColor=_GOAL_COLOR)
        self.goal_marker = p.createMultiBody(baseMass=0, baseVisualShapeIndex=marker, basePosition=[0, 0, 0.005])
        for _ in range(50):  # let the suspension settle once; every reset restores this state
            p.stepSimulation()
        self._settled = p.saveState()
        self._contact_points = p.getContactPoints  # bound once: BulletClient's lookup costs more than the call

    def restore(self) -> None:
        """Back to the settled state of construction (the car at rest at the origin)."""
        self.client.restoreState(self._settled)

    def touching_wall(self) -> bool:
        """Whether the car touches any wall now (a contact closer than ``CONTACT_TOLERANCE``)."""
        car = self.car.body
        if self.walls is not None:
            return any(c[8] <= CONTACT_TOLERANCE for c in self._contact_points(car, self.walls))
        if self.movable_walls is None:
            return False
        walls = self._wall_bodies
        return any(c[2] in walls and c[8] <= CONTACT_TOLERANCE for c in self._contact_points(car))

    def move_goal_marker(self, x: float, y: float) -> None:
        """Put the goal disc at world ``(x, y)``."""
        self.client.resetBasePositionAndOrientation(self.goal_marker, [x, y, 0.005], [0, 0, 0, 1])

    def wall_boxes(self) -> np.ndarray:
        """``(n, 2, 3)``: the centre and half sizes (world frame, m) of every standing wall, as the physics has them.

        A distribution's absent walls (parked far away) are left out.
        """
        p, boxes = self.client, []
        for body in sorted(self._wall_bodies):
            origin = np.asarray(p.getBasePositionAndOrientation(body)[0])
            if np.abs(origin[:2]).max() >= _PARKED_BEYOND:
                continue
            for shape in p.getCollisionShapeData(body, -1):
                boxes.append((origin + np.asarray(shape[5]), np.asarray(shape[3]) / 2.0))
        return np.array(boxes, dtype=np.float64).reshape(-1, 2, 3)

    def chase_camera_frame(self) -> np.ndarray:
        """An RGB frame (240, 320, 3) uint8 from a camera 3 m behind and above the car (TinyRenderer)."""
        p = self.client
        position, orientation = p.getBasePositionAndOrientation(self.car.body)
        yaw = math.degrees(self.car.heading_of(orientation))
        view = p.computeViewMatrixFromYawPitchRoll(position, 3.0, yaw - 90.0, -35.0, 0.0, 2)
        projection = p.computeProjectionMatrixFOV(60.0, 320 / 240, 0.1, 50.0)
        _, _, rgba, _, _ = p.getCameraImage(320, 240, view, projection, renderer=p.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(240, 320, 4)[:, :, :3]

    def close(self) -> None:
        """Disconnect the client."""
        self.client.disconnect()


def add_walls(client, walls: tuple[Wall, ...], origin: tuple[float, float] = (0.0, 0.0)) -> int | None:
    """All ``walls`` as one static body with a compound shape (one contact query per substep), at ``origin``."""
    if not walls:
        return None
    p = client
    n = len(walls)
    halves = [[w.half_extents[0], w.half_extents[1], w.height / 2] for w in walls]
    centres = [[w.center[0], w.center[1], w.height / 2] for w in walls]
    shape = p.createCollisionShapeArray([p.GEOM_BOX] * n, halfExtents=halves, collisionFramePositions=centres)
    visual = p.createVisualShapeArray(
        [p.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=centres, rgbaColors=[_WALL_COLOR] * n
    )
    return p.createMultiBody(0, shape, visual, [origin[0], origin[1], 0])
