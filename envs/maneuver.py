"""Maneuvers: goals given relative to the car's own pose (turn by an angle, back out, stop) as data.

A maneuver's goal is a number in the car's frame at the moment it starts: a heading change for
``turn``, a distance behind for ``reverse``, a distance ahead to stop within for ``stop``.
``maneuver_target`` turns the car's pose and that number into the task frame the primitive sees and
the goal in it; the training distributions (``ManeuverDistribution``) and the composer's task steps
both call it, so a primitive runs in a task exactly as it trained.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from envs.frame import TaskFrame
from envs.world_distribution import EpisodeLayout, Range, _check_probability, _check_range, replace_fields

MANEUVERS = ("turn", "reverse", "stop")
"""The maneuver kinds ``maneuver_target`` knows."""

TURN_RADIUS = 0.65
"""m: the car's turning circle at full steering (measured: a 90-degree turn at half throttle)."""

TURN_LEAD = 1.0
"""m: a turn's goal marker stands this far along the new heading past the arc's end."""


@dataclass(frozen=True)
class ManeuverTarget:
    """Where a maneuver starting now ends, in its own task frame.

    Attributes:
        frame: the task frame (described in the parent frame the pose was given in). ``turn`` and
            ``stop``: +y along the car's nose; ``reverse``: +y toward the goal behind the car.
        goal: (x, y) the goal in the task frame (for ``turn`` only a marker on its way out).
        target_heading: task-frame angle the nose must end at (``turn``), else None.
        end: (x, y) where the car nominally finishes, in the task frame (a turn's arc end; the goal for
            the others).
    """

    frame: TaskFrame
    goal: tuple[float, float]
    target_heading: float | None = None
    end: tuple[float, float] | None = None


def maneuver_target(kind: str, position: tuple[float, float], yaw: float, command: float) -> ManeuverTarget:
    """The task frame and goal of maneuver ``kind`` started at ``position`` with the nose at ``yaw``.

    ``command``: ``turn``: the heading change (radians, positive turns left); ``reverse``: metres to
    back out; ``stop``: metres ahead to come to rest within.
    """
    x, y = float(position[0]), float(position[1])
    if kind == "turn":
        frame = TaskFrame((x, y), float(yaw))
        side = 1.0 if command >= 0.0 else -1.0
        turn = abs(float(command))
        end_x, end_y = -side * TURN_RADIUS * (1.0 - math.cos(turn)), TURN_RADIUS * math.sin(turn)
        target = math.pi / 2 + float(command)
        goal = (end_x + TURN_LEAD * math.cos(target), end_y + TURN_LEAD * math.sin(target))
        return ManeuverTarget(frame, goal, target, (end_x, end_y))
    if kind == "reverse":
        behind = (x - command * math.cos(yaw), y - command * math.sin(yaw))
        return ManeuverTarget(TaskFrame.toward((x, y), behind), (0.0, float(command)), None, (0.0, float(command)))
    if kind == "stop":
        return ManeuverTarget(TaskFrame((x, y), float(yaw)), (0.0, float(command)), None, (0.0, float(command)))
    raise ValueError(f"unknown maneuver {kind!r}; expected one of {', '.join(MANEUVERS)}")


@dataclass(frozen=True)
class ManeuverDistribution:
    """A family of episodes for one maneuver; ``sample(rng)`` draws one ``EpisodeLayout``.

    The car starts on a corridor's axis region facing +y within ``yaw_jitter``, moving forward at a
    speed from ``start_speed``; the command is drawn from ``command`` and, with ``mirror``, its sign
    from a coin. Walls as in ``envs.world_distribution`` (the corridor's axis is world +y through
    x = 0): side walls ``half_width`` out, a back wall ``back_gap`` behind the start and a front wall
    ``front_gap`` ahead, each standing with its probability.
    """

    name: str
    description: str
    maneuver: str
    command: Range
    """the goal: radians of heading change (turn), metres behind (reverse), metres ahead (stop)"""
    mirror: bool = False
    """draw the command's sign from a coin (turn: left or right)"""
    start_speed: Range = (0.0, 0.0)
    """m/s forward along the nose at the start"""
    half_width: Range = (1.6, 3.0)
    side_walls: float = 0.5
    back_wall: float = 0.0
    back_gap: Range = (1.0, 3.0)
    front_wall: float = 0.5
    front_gap: Range = (1.5, 4.0)
    start_lateral: Range = (-0.3, 0.3)
    yaw_jitter: float = 0.3
    lidar_noise_std: Range = (0.0, 0.03)
    lidar_dropout: Range = (0.0, 0.05)
    wheel_friction: Range = (0.6, 1.4)
    tags: tuple[str, ...] = field(default=("train",))

    def __post_init__(self) -> None:
        owner = f"maneuver distribution {self.name!r}"
        if self.maneuver not in MANEUVERS:
            raise ValueError(f"{owner}: maneuver {self.maneuver!r} is not one of {', '.join(MANEUVERS)}")
        _check_range(owner, "command", self.command, 0.0)
        _check_range(owner, "start_speed", self.start_speed, 0.0, 1.0)
        _check_range(owner, "half_width", self.half_width, 0.4)
        _check_range(owner, "back_gap", self.back_gap, 0.3)
        _check_range(owner, "front_gap", self.front_gap, 0.3)
        _check_range(owner, "start_lateral", self.start_lateral, -math.inf)
        _check_range(owner, "lidar_noise_std", self.lidar_noise_std, 0.0)
        _check_range(owner, "lidar_dropout", self.lidar_dropout, 0.0, 1.0)
        _check_range(owner, "wheel_friction", self.wheel_friction, 0.05)
        for name in ("side_walls", "back_wall", "front_wall"):
            _check_probability(owner, name, getattr(self, name))
        if not (math.isfinite(self.yaw_jitter) and 0.0 <= self.yaw_jitter < math.pi / 2):
            raise ValueError(f"{owner}: yaw_jitter must be in [0, pi/2) radians, got {self.yaw_jitter}")

    def with_overrides(self, **overrides) -> ManeuverDistribution:
        """A copy with some fields replaced; unknown names are refused with the known ones."""
        return replace_fields(self, "maneuver distribution", overrides)

    def sample(self, rng: np.random.Generator) -> EpisodeLayout:
        """One episode's layout, drawn from ``rng`` (always 14 draws, in the same order)."""
        u = rng.uniform(size=14)

        def pick(r: Range, v: float) -> float:
            return r[0] + (r[1] - r[0]) * float(v)

        half_width = pick(self.half_width, u[0])
        side_walls = bool(u[1] < self.side_walls)
        back_wall = bool(u[2] < self.back_wall)
        front_wall = pick(self.front_gap, u[4]) if u[3] < self.front_wall else None
        command = pick(self.command, u[5])
        if self.mirror and u[6] < 0.5:
            command = -command
        return EpisodeLayout(
            half_width=half_width, side_walls=side_walls, back_wall=back_wall, front_wall=front_wall,
            start=(pick(self.start_lateral, u[7]), 0.0), yaw=math.pi / 2 + (2.0 * float(u[8]) - 1.0) * self.yaw_jitter,
            goal=(0.0, 0.0), lidar_noise_std=pick(self.lidar_noise_std, u[9]),
            lidar_dropout=pick(self.lidar_dropout, u[10]), wheel_friction=pick(self.wheel_friction, u[11]),
            back_gap=pick(self.back_gap, u[12]), maneuver=self.maneuver, command=command,
            start_speed=pick(self.start_speed, u[13]),
        )


__all__ = ["MANEUVERS", "TURN_LEAD", "TURN_RADIUS", "ManeuverDistribution", "ManeuverTarget", "maneuver_target"]
