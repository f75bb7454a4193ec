"""A task: a world and an ordered list of steps, each running one primitive toward one goal.

Task files are TOML (see ``composer/tasks/*.toml`` and ``composer.task_parser`` for the format);
this module holds the parsed form and the route geometry shared by the runner and the chaining check.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from composer.guard import GuardConfig
from composer.switch import SwitchConfig
from envs import World
from envs.maneuver import ManeuverTarget, maneuver_target
from primitives import Condition

TASKS_DIR = Path(__file__).parent / "tasks"
"""Where the shipped example tasks live; ``load_task("route")`` finds ``route.toml`` there."""

ON_FAILURE = ("stop", "continue")
"""What may follow a failed step: end the episode, or go on with the next step."""


@dataclass(frozen=True)
class Goal:
    """Where a step drives to, in the episode frame (origin at the episode's start, +y along the path).

    ``kind`` is one of:
    - ``"world"``: the world's own goal (moving with it in the dynamic-goal world);
    - ``"ahead"``: ``ahead`` metres past the previous step's goal, continuing the previous leg's
      direction (the first step: from the start along +y);
    - ``"point"``: the fixed ``point`` (x, y);
    - ``"maneuver"``: a maneuver primitive's goal relative to the car's pose when the step starts
      (``envs.maneuver``): ``key`` as the task file names it (``heading``, ``distance``, ``within``), the
      value as written (``written``) and the maneuver's ``command`` (radians or metres).
    """

    kind: str
    ahead: float | None = None
    point: tuple[float, float] | None = None
    maneuver: str | None = None
    key: str | None = None
    written: float | None = None
    command: float | None = None

    def describe(self) -> str:
        """One line, e.g. ``"3.0 m ahead"`` or ``"turn heading = 90"``."""
        if self.kind == "maneuver":
            return f"{self.maneuver} {self.key} = {self.written:g}"
        if self.kind == "ahead":
            return f"{self.ahead:g} m ahead"
        if self.kind == "point":
            return f"point ({self.point[0]:g}, {self.point[1]:g})"
        return "the world's goal"


@dataclass(frozen=True)
class Until:
    """When a step ends: its goal within ``reached`` metres, ``timeout`` env steps, or a collision.

    A step with a ``reached`` radius succeeds only by reaching its goal; one with ``finished`` only
    when its primitive's finish rule holds (``envs.Objective``: forward-to-goal at rest within the goal
    radius, a turn's heading within its tolerance and no longer turning, ...); one with neither succeeds
    when its timeout passes without a collision ending it (the transfer tests' 400-step episodes).
    """

    timeout: int
    reached: float | None = None
    collision: bool = True
    finished: bool = False


@dataclass(frozen=True)
class TaskStep:
    """One step of a task.

    Attributes:
        name: its label in outputs and recordings.
        primitive: registered primitive name.
        version: exported version to load (None: the latest; ``"scripted"``: the controller).
        goal: where it drives to.
        until: when it ends.
        on_failure: ``"stop"`` (end the episode) or ``"continue"`` (start the next step anyway).
        start_when: extra start conditions, checked with the primitive's own at the hand-off.
        line: the line of its ``[[step]]`` header in the task file (0 when built in code).
    """

    name: str
    primitive: str
    goal: Goal
    until: Until
    version: str | None = None
    on_failure: str = "stop"
    start_when: tuple[Condition, ...] = ()
    line: int = 0

    @property
    def ref(self) -> str:
        """``primitive[@version]`` as written in the task."""
        return self.primitive if self.version is None else f"{self.primitive}@{self.version}"


@dataclass(frozen=True)
class Task:
    """A parsed task: the world (overrides applied), env options, steps and run settings.

    Attributes:
        name: label of the task (the file's ``name`` or stem).
        world: the arena with the task's overrides.
        steps: what runs, in order.
        description: one line.
        env_options: keyword arguments for the env (``goal_radius``, ``lidar_noise_std``, ...).
        guard: the safety guard's settings.
        switch: the hand-off settings.
        source: the file it came from.
    """

    name: str
    world: World
    steps: tuple[TaskStep, ...]
    description: str = ""
    env_options: Mapping[str, float] = field(default_factory=dict)
    guard: GuardConfig = field(default_factory=GuardConfig)
    switch: SwitchConfig = field(default_factory=SwitchConfig)
    source: str = "<task>"

    @property
    def max_steps(self) -> int:
        """The most env steps an episode can take: every step's timeout and hand-off wait."""
        return sum(s.until.timeout + self.switch.max_wait for s in self.steps)


@dataclass(frozen=True)
class PlannedManeuver:
    """A maneuver step planned from a pose.

    Attributes:
        target: its ``envs.maneuver.ManeuverTarget``.
        goal_episode: (2,) its goal in episode coordinates.
        heading_out: the episode-frame heading the route goes on along after it (a turn's new heading;
            the nose's for the others).
    """

    target: ManeuverTarget
    goal_episode: np.ndarray
    heading_out: float

    @property
    def end_episode(self) -> np.ndarray:
        """(2,) where the car nominally finishes, in episode coordinates."""
        return self.target.frame.points_to_world(np.array([*self.target.end, 0.0]))[:2]


class RouteCursor:
    """Follows a route's anchor (the previous step's goal) and direction (the previous leg's).

    Starts at the episode frame's origin pointing along +y.
    """

    def __init__(self) -> None:
        self.anchor = np.zeros(2)
        self.direction = np.array([0.0, 1.0])

    def goal_for(self, goal: Goal, world_goal: np.ndarray) -> np.ndarray:
        """(2,) the episode-frame position of ``goal`` from here; ``world_goal`` (2,) is the world's.

        A maneuver's goal is planned from the anchor, heading along the direction (the runner replans
        it from where the car is when the step starts).
        """
        if goal.kind == "maneuver":
            return self.maneuver_for(goal).goal_episode
        if goal.kind == "world":
            return np.asarray(world_goal, dtype=np.float64).copy()
        if goal.kind == "ahead":
            return self.anchor + goal.ahead * self.direction
        return np.array(goal.point, dtype=np.float64)

    def maneuver_for(self, goal: Goal, position=None, yaw: float | None = None) -> PlannedManeuver:
        """A maneuver ``goal`` started at ``position`` with the nose at ``yaw``, in episode coordinates.

        By default it starts at the anchor, heading along the direction.
        """
        position = self.anchor if position is None else np.asarray(position, dtype=np.float64)[:2]
        yaw = math.atan2(self.direction[1], self.direction[0]) if yaw is None else float(yaw)
        target = maneuver_target(goal.maneuver, (float(position[0]), float(position[1])), yaw, goal.command)
        goal_episode = target.frame.points_to_world(np.array([*target.goal, 0.0]))[:2]
        if target.target_heading is not None:
            out = target.frame.heading + target.target_heading - math.pi / 2
        else:
            out = yaw
        return PlannedManeuver(target, goal_episode, out)

    def advance_maneuver(self, end: np.ndarray, heading: float) -> None:
        """The route moves on from a maneuver that ended at ``end`` (2,), going on along ``heading`` (rad)."""
        self.anchor = np.asarray(end, dtype=np.float64)[:2].copy()
        self.direction = np.array([math.cos(heading), math.sin(heading)])

    def advance(self, goal_xy: np.ndarray) -> None:
        """The route moves on to ``goal_xy`` (2,): it becomes the anchor, the leg to it the direction."""
        leg = np.asarray(goal_xy, dtype=np.float64) - self.anchor
        length = math.hypot(*leg)
        if length > 1e-9:
            self.direction = leg / length
        self.anchor = np.asarray(goal_xy, dtype=np.float64).copy()


def shipped_tasks() -> list[str]:
    """Names of the example tasks that ship with the package."""
    return sorted(p.stem for p in TASKS_DIR.glob("*.toml"))


def task_path(name_or_path: str | Path) -> Path:
    """A task file's path: an existing file, or the name of a shipped task (``"route"``)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = TASKS_DIR / f"{path.stem if path.suffix == '.toml' else path.name}.toml"
    if shipped.is_file() and path.parent == Path("."):
        return shipped
    raise FileNotFoundError(
        f"task file {str(name_or_path)!r} does not exist; expected a TOML file or a shipped task: "
        f"{', '.join(shipped_tasks())}"
    )


__all__ = [
    "ON_FAILURE", "TASKS_DIR", "Goal", "PlannedManeuver", "RouteCursor", "Task", "TaskStep", "Until", "shipped_tasks",
    "task_path",
]
