"""What a reset draws for one car: its start pose, its goal, its task frame and its grip."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from envs.frame import TaskFrame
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
    """

    x: float
    y: float
    yaw: float
    goal_distance: float
    frame: TaskFrame
    wheel_friction: float
    layout: EpisodeLayout | None = None


def episode_source(world, goal_distance: float | tuple[float, float] | None = None
                   ) -> tuple[World, WorldDistribution | None]:
    """The fixed ``World`` and, for a world distribution, the ``WorldDistribution`` that ``world`` names.

    A distribution stands behind a wall-less ``World`` of its name (its walls are drawn per episode);
    ``goal_distance`` overrides the goal distance of whichever it is.
    """
    resolved = resolve_world(world)
    if isinstance(resolved, WorldDistribution):
        distribution = resolved if goal_distance is None else resolved.with_overrides(goal_distance=goal_distance)
        return World(name=resolved.name, description=resolved.description, tags=resolved.tags), distribution
    return (resolved if goal_distance is None else resolved.with_overrides(goal_distance=goal_distance)), None


def draw_episode(world: World, distribution: WorldDistribution | None, friction: tuple[float, float],
                 rng: np.random.Generator, options: dict | None = None) -> EpisodeStart:
    """Draw an episode from ``rng`` in a fixed order (an episode depends only on its reset seed).

    ``options`` may set ``goal_distance`` (m) for this episode only.
    """
    layout = None
    if distribution is not None:
        layout = distribution.sample(rng)
        (x, y), yaw, goal = layout.start, layout.yaw, layout.goal
        wheel_friction = layout.wheel_friction
        frame = TaskFrame.toward((x, y), goal)
        distance = math.hypot(goal[0] - x, goal[1] - y)
    else:
        x, y, yaw, distance = world.draw_start(rng)
        low, high = friction
        wheel_friction = low if low == high else float(rng.uniform(low, high))
        frame = TaskFrame((x, y), math.pi / 2)
    if options and "goal_distance" in options:
        distance = float(options["goal_distance"])
        if not (math.isfinite(distance) and distance > 0.0):
            raise ValueError(f"options['goal_distance'] must be a positive number (m), got {distance}")
    return EpisodeStart(x, y, yaw, distance, frame, wheel_friction, layout)
