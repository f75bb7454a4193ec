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
    - ``"point"``: the fixed ``point`` (x, y).
    """

    kind: str
    ahead: float | None = None
    point: tuple[float, float] | None = None

    def describe(self) -> str:
        """One line, e.g. ``"3.0 m ahead"``."""
        if self.kind == "ahead":
            return f"{self.ahead:g} m ahead"
        if self.kind == "point":
            return f"point ({self.point[0]:g}, {self.point[1]:g})"
        return "the world's goal"


@dataclass(frozen=True)
class Until:
    """When a step ends: its goal within ``reached`` metres, ``timeout`` env steps, or a collision.

    A step with a ``reached`` radius succeeds only by reaching its goal; one without succeeds when
    its timeout passes without a collision ending it (the transfer tests' 400-step episodes).
    """

    timeout: int
    reached: float | None = None
    collision: bool = True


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


class RouteCursor:
    """Follows a route's anchor (the previous step's goal) and direction (the previous leg's).

    Starts at the episode frame's origin pointing along +y.
    """

    def __init__(self) -> None:
        self.anchor = np.zeros(2)
        self.direction = np.array([0.0, 1.0])

    def goal_for(self, goal: Goal, world_goal: np.ndarray) -> np.ndarray:
        """(2,) the episode-frame position of ``goal`` from here; ``world_goal`` (2,) is the world's."""
        if goal.kind == "world":
            return np.asarray(world_goal, dtype=np.float64).copy()
        if goal.kind == "ahead":
            return self.anchor + goal.ahead * self.direction
        return np.array(goal.point, dtype=np.float64)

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


__all__ = ["ON_FAILURE", "TASKS_DIR", "Goal", "RouteCursor", "Task", "TaskStep", "Until", "shipped_tasks", "task_path"]
