"""N racecars in one PyBullet world, each in its own copy of an arena: one physics step and one ray batch for all.

Arena k stands ``ARENA_SPACING`` metres from its neighbours on a square grid, on a ground plane of its own
(``plane.urdf`` is a 200 m square box), so no car, wall or ray of one arena can reach another's: a car
drives at most 16 m in a 400-step episode and its rays reach 8 m further.
"""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np

from envs.arena import CONTACT_TOLERANCE, TIME_STEP, add_walls
from envs.bullet import connect
from envs.episode import EpisodeStart
from envs.lidar import CLEARANCE_RAY_START, Lidar
from envs.racecar import Racecar
from envs.world_distribution import MovableWalls
from envs.worlds import Wall

ARENA_SPACING = 200.0
"""m between neighbouring arenas: the width of the ground plane each one stands on."""
MAX_RAYS_PER_BATCH = 16_384
"""PyBullet's limit on one ``rayTestBatch``; larger fleets cast in chunks of this size."""
SETTLE_STEPS = 50
"""Physics steps the suspensions settle for at construction, as ``Arena`` does."""

_hit_fraction = itemgetter(2)


def _rotation_matrices(q: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` rotation matrices of ``(n, 4)`` unit quaternions (x, y, z, w)."""
    x, y, z, w = q.T
    return np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
    ], axis=1).reshape(-1, 3, 3)


class Fleet:
    """``num_cars`` racecars in one PyBullet client, each with its own arena, walls, lidar and grip.

    Every car's positions are reported relative to its own arena's origin (``origins[k]``), so car k
    sees the world the single-car ``Arena`` builds around the world origin.

    Attributes:
        client: the PyBullet client (DIRECT mode).
        cars: the ``Racecar`` of each arena.
        lidars: each car's ``Lidar`` (its noise, dropout and ray geometry; the fleet casts all rays at once).
        origins: ``(num_cars, 3)`` world position of each arena's origin.
    """

    def __init__(self, num_cars: int, walls: tuple[Wall, ...], *, movable_walls: bool,
                 side_openings: bool = False) -> None:
        if num_cars < 1:
            raise ValueError(f"a fleet needs at least one car, got num_cars={num_cars}")
        self.client = p = connect()
        p.setGravity(0, 0, -9.81)
        p.setTimeStep(TIME_STEP)
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        columns = math.ceil(math.sqrt(num_cars))
        self.origins = np.array([[ARENA_SPACING * (k % columns), ARENA_SPACING * (k // columns), 0.0]
                                 for k in range(num_cars)])
        xy = [(float(o[0]), float(o[1])) for o in self.origins]
        self.cars = [Racecar(p, o, shared_visuals=True) for o in xy]
        for origin in self.origins:
            p.loadURDF("plane.urdf", origin.tolist())
        self.movable_walls = [MovableWalls(p, o, side_openings) for o in xy] if movable_walls else None
        fixed = [add_walls(p, walls, o) for o in xy] if not movable_walls else [None] * num_cars
        self._walls = [tuple(w.bodies) for w in self.movable_walls] if movable_walls else [
            () if body is None else (body,) for body in fixed]
        self.lidars = [Lidar(p, car.body, car.lidar_link) for car in self.cars]
        for _ in range(SETTLE_STEPS):
            p.stepSimulation()
        joints = range(p.getNumJoints(self.cars[0].body))
        self._settled_joints = [[(s[0], s[1]) for s in p.getJointStates(car.body, joints)] for car in self.cars]
        self._step_simulation = p.stepSimulation
        self._contact_points = p.getContactPoints
        self._base_pose = p.getBasePositionAndOrientation
        self._base_velocity = p.getBaseVelocity
        self._link_state = p.getLinkState
        self._ray_test_batch = p.rayTestBatch
        starts, spans = self.lidars[0].local_rays
        nose = np.array([[CLEARANCE_RAY_START, 0.0, 0.0]])
        self._ray_starts = np.concatenate([starts, nose])  # the fan, then the clearance ray
        self._ray_ends = np.concatenate([starts + spans, [[self.lidars[0].max_range, 0.0, 0.0]]])

    @property
    def num_cars(self) -> int:
        """How many cars (and arenas) the world holds."""
        return len(self.cars)

    def reset_car(self, k: int, start: EpisodeStart) -> None:
        """Put car ``k`` at ``start`` in its arena (pose, speed, yaw rate), joints as settled, walls as drawn."""
        car, p = self.cars[k], self.client
        for joint, (position, velocity) in enumerate(self._settled_joints[k]):
            p.resetJointState(car.body, joint, position, velocity)
        if start.layout is not None:
            self.movable_walls[k].place(start.layout)
            self.lidars[k].noise_std, self.lidars[k].dropout = start.layout.lidar_noise_std, start.layout.lidar_dropout
        car.set_wheel_friction(start.wheel_friction)
        ox, oy, _ = self.origins[k]
        car.place(ox + start.x, oy + start.y, start.yaw, start.start_speed, start.start_yaw_rate)

    def step(self, actions: np.ndarray, substeps: int) -> np.ndarray:
        """Hold each car's ``[throttle, steering]`` for ``substeps`` physics steps; which cars touched a wall."""
        for car, (throttle, steering) in zip(self.cars, actions.tolist(), strict=True):
            car.apply_action(throttle, steering)
        collided = np.zeros(self.num_cars, dtype=bool)
        touching = self._contact_points
        for _ in range(substeps):
            self._step_simulation()
            for k, (car, walls) in enumerate(zip(self.cars, self._walls, strict=True)):
                if not collided[k]:  # one query per wall body: the ground's many contacts are never listed
                    collided[k] = any(c[8] <= CONTACT_TOLERANCE for wall in walls for c in touching(car.body, wall))
        return collided

    def base_states(self, cars: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Base position (arena frame) ``(m, 3)``, quaternion ``(m, 4)``, linear and angular velocity of ``cars``."""
        bodies = [self.cars[k].body for k in cars]
        poses = [self._base_pose(body) for body in bodies]
        velocities = [self._base_velocity(body) for body in bodies]
        position = np.array([pose[0] for pose in poses]) - self.origins[cars]
        orientation = np.array([pose[1] for pose in poses])
        return position, orientation, np.array([v[0] for v in velocities]), np.array([v[1] for v in velocities])

    def scan(self, cars: np.ndarray, rngs: list[np.random.Generator]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The lidars of ``cars`` (indices) in one ray batch, each with its noise and dropout drawn from ``rngs[k]``.

        Returns hit fractions ``(m, rays)``, hit points in the arena frame ``(m, rays, 3)`` and the exact
        clearance straight ahead ``(m,)`` (``Lidar.clearance_ahead``: no noise, no dropout).
        """
        links = [self._link_state(self.cars[k].body, self.cars[k].lidar_link)[:2] for k in cars]
        origin = np.array([link[0] for link in links])
        rotation = _rotation_matrices(np.array([link[1] for link in links]))
        starts = np.einsum("rj,nij->nri", self._ray_starts, rotation) + origin[:, None, :]
        ends = np.einsum("rj,nij->nri", self._ray_ends, rotation) + origin[:, None, :]
        starts, ends = starts.reshape(-1, 3), ends.reshape(-1, 3)  # arrays: PyBullet reads them faster than lists
        results = []
        for i in range(0, len(starts), MAX_RAYS_PER_BATCH):
            results += self._ray_test_batch(starts[i:i + MAX_RAYS_PER_BATCH], ends[i:i + MAX_RAYS_PER_BATCH])
        fraction = np.fromiter(map(_hit_fraction, results), dtype=np.float64, count=len(results))
        fraction = fraction.reshape(len(cars), -1)
        max_range = self.lidars[0].max_range
        clearance = CLEARANCE_RAY_START + (max_range - CLEARANCE_RAY_START) * fraction[:, -1]
        fan = fraction[:, :-1]
        for row, k in enumerate(cars):
            lidar = self.lidars[k]
            if lidar.noise_std > 0.0 or lidar.dropout > 0.0:
                fan[row] = lidar.corrupt(fan[row], rngs[k])
        local_starts, local_spans = self.lidars[0].local_rays
        local = local_starts + fan[:, :, None] * local_spans
        hits = np.einsum("nrj,nij->nri", local, rotation) + (origin - self.origins[cars])[:, None, :]
        return fan, hits, clearance

    def close(self) -> None:
        """Disconnect the client."""
        self.client.disconnect()
