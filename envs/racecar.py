"""PyBullet's differential-drive racecar: loading, the gear constraints, actuation and state."""

from __future__ import annotations

import math

from envs.bullet import pybullet
from envs.car_parts import CarPartPoses
from envs.frame import yaw_of

URDF = "racecar/racecar_differential.urdf"

WHEEL_SPEED = 20.0
"""Wheel target angular velocity (rad/s) at full throttle."""
WHEEL_RADIUS = 0.05
TOP_SPEED = WHEEL_SPEED * WHEEL_RADIUS
"""Forward speed at full throttle on flat ground (m/s), used to normalise velocities."""
MOTOR_FORCE = 20.0
"""Maximum motor force (N·m) on each driven differential ring."""
STEERING_ANGLE = 0.5
"""Steering hinge angle (rad) at full steering; positive steering turns left."""

_DRIVEN = (8, 15)
_WHEELS = (1, 3, 12, 14)
_STEERING = (0, 2)
_GEARS = (  # (parent link, child link, gear ratio, aux link): PyBullet's racecar differential
    (9, 11, 1, None),
    (10, 13, -1, None),
    (9, 13, -1, None),
    (16, 18, 1, None),
    (16, 19, -1, None),
    (17, 19, -1, None),
    (1, 18, -1, 15),
    (3, 19, -1, 15),
)
LIDAR_JOINT = "hokuyo_joint"
REST_HEIGHT = 0.051
"""Base height (m) of the car resting on flat ground."""


class Racecar:
    """One racecar in one PyBullet client, loaded at rest at ``origin`` (x, y) facing world +x.

    ``shared_visuals`` loads the meshes' graphics once per client (``URDF_ENABLE_CACHED_GRAPHICS_SHAPES``):
    a fleet of cars builds in half the time; the physics is the same.
    """

    def __init__(self, client, origin: tuple[float, float] = (0.0, 0.0), *, shared_visuals: bool = False) -> None:
        self._p = client
        flags = client.URDF_ENABLE_CACHED_GRAPHICS_SHAPES if shared_visuals else 0
        self.body = client.loadURDF(URDF, [origin[0], origin[1], REST_HEIGHT], [0, 0, 0, 1], flags=flags)
        for joint in range(client.getNumJoints(self.body)):
            client.setJointMotorControl2(self.body, joint, client.VELOCITY_CONTROL, targetVelocity=0, force=0)
        for parent, child, ratio, aux in _GEARS:
            c = client.createConstraint(
                self.body, parent, self.body, child,
                jointType=client.JOINT_GEAR, jointAxis=[0, 1, 0],
                parentFramePosition=[0, 0, 0], childFramePosition=[0, 0, 0],
            )
            extra = {} if aux is None else {"gearAuxLink": aux}
            client.changeConstraint(c, gearRatio=ratio, maxForce=10000, **extra)
        names = [client.getJointInfo(self.body, j)[1].decode() for j in range(client.getNumJoints(self.body))]
        self.lidar_link = names.index(LIDAR_JOINT)
        self._motor_control = client.setJointMotorControl2  # bound once: the client's lookup is slow
        self._wheel_friction = {w: client.getDynamicsInfo(self.body, w)[1] for w in _WHEELS}
        self.wheel_friction = 1.0
        """The wheels' lateral friction as a multiple of the URDF's (``set_wheel_friction``)."""
        self.parts = CarPartPoses(client, self.body)
        """The drawn links and their poses in the base frame (``envs.car_parts``)."""

    def set_wheel_friction(self, multiplier: float) -> None:
        """Scale every wheel's lateral friction to ``multiplier`` times the URDF's (1 restores it)."""
        if not (math.isfinite(multiplier) and multiplier > 0.0):
            raise ValueError(f"wheel friction multiplier must be a positive finite number, got {multiplier}")
        if multiplier == self.wheel_friction:
            return
        for wheel, nominal in self._wheel_friction.items():
            self._p.changeDynamics(self.body, wheel, lateralFriction=nominal * multiplier)
        self.wheel_friction = float(multiplier)

    def apply_action(self, throttle: float, steering: float) -> None:
        """Set the motor targets for ``throttle`` and ``steering``, each in [-1, 1]."""
        control, body = self._motor_control, self.body
        target = throttle * WHEEL_SPEED
        for joint in _DRIVEN:
            control(body, joint, pybullet.VELOCITY_CONTROL, targetVelocity=target, force=MOTOR_FORCE)
        angle = steering * STEERING_ANGLE
        for joint in _STEERING:
            control(body, joint, pybullet.POSITION_CONTROL, targetPosition=angle)

    def place(self, x: float, y: float, yaw: float, speed: float = 0.0, yaw_rate: float = 0.0) -> None:
        """Put the car at ``(x, y)``, nose at world angle ``yaw``, rolling ``speed`` m/s, turning ``yaw_rate`` rad/s.

        A rolling start spins the wheels and the differentials' rings with the base, so the first step
        does not skid.
        """
        quat = self._p.getQuaternionFromEuler([0.0, 0.0, yaw])
        self._p.resetBasePositionAndOrientation(self.body, [x, y, REST_HEIGHT], quat)
        self._p.resetBaseVelocity(self.body, [speed * math.cos(yaw), speed * math.sin(yaw), 0.0], [0, 0, yaw_rate])
        if speed != 0.0:
            for joint in (*_WHEELS, *_DRIVEN):
                angle = self._p.getJointState(self.body, joint)[0]
                self._p.resetJointState(self.body, joint, angle, speed / WHEEL_RADIUS)

    def heading_of(self, orientation) -> float:
        """World yaw (radians) of the car's nose for a base orientation quaternion."""
        return yaw_of(orientation)


def friction_range(value: float | tuple[float, float]) -> tuple[float, float]:
    """A wheel-friction argument (a multiplier, or a range to draw from) as ``(low, high)``, checked."""
    low, high = (value, value) if isinstance(value, int | float) else tuple(value)
    if not (math.isfinite(low) and math.isfinite(high) and 0.0 < low <= high):
        raise ValueError(f"wheel_friction must be a positive multiplier or a range 0 < low <= high, got {value}")
    return float(low), float(high)
