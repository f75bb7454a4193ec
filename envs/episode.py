"""What a reset draws for one car: its start pose, its goal, its task frame and its grip."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs.frame import TaskFrame
from envs.maneuver import maneuver_target
from envs.world_distribution import EpisodeLayout, WorldDistribution, resolve_world
from envs.worlds import World


@dataclass(frozen=True)
class EpisodeStart:
    """One episode's draw, in world coordinates of the car's own arena.

    Attributes:
        x, y, yaw: the start pose (m, m, radians of the nose).
        goal_distance: metres from the start to the goal along the task frame's +y.
        frame: the task frame (origin at the start, +y toward the goal).
        wheel_friction: multiplier of the URDF wheels' lateral friction.
        layout: a distribution's drawn corridor, sensor and grip (None for a fixed world).
        goal: (x, y) the goal in the task frame; None: ``(0, goal_distance)``, straight up +y.
        target_heading: task-frame angle the nose must end at (a ``turn``), else NaN.
        start_speed: m/s forward along the nose at the start.
        start_yaw_rate: rad/s the base turns at the start.
    """

    x: float
    y: float
    yaw: float
    goal_distance: float
    frame: TaskFrame
    wheel_friction: float
    layout: EpisodeLayout | None = None
    goal: tuple[float, float] | None = None
    target_heading: float = math.nan
    start_speed: float = 0.0
    start_yaw_rate: float = 0.0

    @property
    def task_goal(self) -> tuple[float, float]:
        """(x, y) the goal in the task frame."""
        return self.goal if self.goal is not None else (0.0, self.goal_distance)


def episode_source(world, goal_distance: float | tuple[float, float] | None = None
                   ) -> tuple[World, WorldDistribution | None]:
    """The fixed ``World`` and, for a world distribution, the ``WorldDistribution`` that ``world`` names.

    A distribution (``WorldDistribution`` or ``envs.maneuver.ManeuverDistribution``) stands behind a
    wall-less ``World`` of its name (its walls are drawn per episode); ``goal_distance`` overrides the
    goal distance of whichever it is.
    """
    resolved = resolve_world(world)
    if not isinstance(resolved, World):
        distribution = resolved if goal_distance is None else resolved.with_overrides(goal_distance=goal_distance)
        return World(name=resolved.name, description=resolved.description, tags=resolved.tags), distribution
    return (resolved if goal_distance is None else resolved.with_overrides(goal_distance=goal_distance)), None


def draw_episode(world: World, distribution: WorldDistribution | None, friction: tuple[float, float],
                 rng: np.random.Generator, options: dict | None = None) -> EpisodeStart:
    """Draw an episode from ``rng`` in a fixed order (an episode depends only on its reset seed).

    ``options`` may set ``goal_distance`` (m) for this episode only.
    """
    layout, task_goal, target_heading = None, None, math.nan
    if distribution is not None:
        layout = distribution.sample(rng)
        (x, y), yaw, goal = layout.start, layout.yaw, layout.goal
        wheel_friction = layout.wheel_friction
        if layout.maneuver is not None:
            target = maneuver_target(layout.maneuver, (x, y), yaw, layout.command)
            frame, task_goal = target.frame, target.goal
            target_heading = math.nan if target.target_heading is None else target.target_heading
            distance = math.hypot(*task_goal)
        else:
            frame = TaskFrame.toward((x, y), goal)
            distance = math.hypot(goal[0] - x, goal[1] - y)
    else:
        x, y, yaw, distance = world.draw_start(rng)
        low, high = friction
        wheel_friction = low if low == high else float(rng.uniform(low, high))
        frame = TaskFrame((x, y), math.pi / 2)
        if world.goal_point is not None:
            frame = TaskFrame.toward((x, y), world.goal_point)
            distance = math.hypot(world.goal_point[0] - x, world.goal_point[1] - y)
    if options and "goal_distance" in options:
        distance = float(options["goal_distance"])
        if not (math.isfinite(distance) and distance > 0.0):
            raise ValueError(f"options['goal_distance'] must be a positive number (m), got {distance}")
        if task_goal is not None:
            raise ValueError("options['goal_distance'] applies to goals straight ahead, not to a maneuver's goal")
    speed, yaw_rate = (world.start_speed, 0.0) if layout is None else (layout.start_speed, layout.start_yaw_rate)
    return EpisodeStart(x, y, yaw, distance, frame, wheel_friction, layout, task_goal, target_heading, speed,
                        yaw_rate)
