"""Arenas as data: the thesis's training world and its three unseen test worlds (sections 4.2, 5.2).

World coordinates put the nominal start at the origin with the path running along +y, so a world's
own frame is also the task frame of an episode that starts at its nominal pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace


@dataclass(frozen=True)
class Wall:
    """A static box: centre ``(x, y)`` and half extents ``(hx, hy)`` in metres, standing on the ground."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    height: float = 0.5


@dataclass(frozen=True)
class World:
    """One arena: its walls, how an episode starts and how its goal behaves.

    The start pose is the nominal ``start`` (x, y) plus a uniform offset within ``start_jitter``
    (x, y in metres) and a heading of +y plus a uniform offset within ``yaw_jitter`` (radians). The
    goal lies straight up the path from the start, ``goal_distance`` metres ahead, drawn uniformly
    from the range. When ``goal_advance`` is set, the goal moves that far forward every time the car
    comes within the goal radius (the thesis's dynamic goal).
    """

    name: str
    description: str
    walls: tuple[Wall, ...] = ()
    start: tuple[float, float] = (0.0, 0.0)
    start_jitter: tuple[float, float] = (0.25, 0.1)
    yaw_jitter: float = 0.06
    goal_distance: tuple[float, float] = (4.0, 5.0)
    goal_advance: float | None = None
    tags: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        low, high = self.goal_distance
        if not 0.0 < low <= high:
            raise ValueError(
                f"world {self.name!r}: goal_distance must be a range 0 < low <= high, got {self.goal_distance}"
            )
        if self.goal_advance is not None and self.goal_advance <= 0.0:
            raise ValueError(f"world {self.name!r}: goal_advance must be positive or None, got {self.goal_advance}")

    def with_overrides(self, **overrides) -> World:
        """A copy with some fields replaced, e.g. ``goal_distance=(6.0, 6.0)``; unknown names are refused."""
        known = set(self.__dataclass_fields__)
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ValueError(f"world {self.name!r} has no field(s) {unknown}; known fields: {sorted(known)}")
        if "goal_distance" in overrides and isinstance(overrides["goal_distance"], int | float):
            overrides["goal_distance"] = (float(overrides["goal_distance"]),) * 2
        return replace(self, **overrides)


HALF_WIDTH = 1.0
"""Half the width of the walled path (m): the path is 2 m wide."""

WALL_THICKNESS = 0.1


def corridor(back: float, front: float | None) -> tuple[Wall, ...]:
    """Side walls from ``back`` to the end of the path, a back wall, and a front wall unless ``front`` is None."""
    end = front if front is not None else back + 40.0
    length = end - back
    t = WALL_THICKNESS / 2
    walls = [
        Wall((-HALF_WIDTH - t, back + length / 2), (t, length / 2 + 2 * t)),
        Wall((HALF_WIDTH + t, back + length / 2), (t, length / 2 + 2 * t)),
        Wall((0.0, back - t), (HALF_WIDTH + 2 * t, t)),
    ]
    if front is not None:
        walls.append(Wall((0.0, front + t), (HALF_WIDTH + 2 * t, t)))
    return tuple(walls)


TRAINING = World(
    name="training",
    description="A forward path walled on all four sides; the goal ahead of the start, near the front wall.",
    walls=corridor(back=-1.0, front=5.75),
    tags=("train",),
)

DYNAMIC_GOAL = World(
    name="dynamic-goal",
    description="A long walled path; the goal moves 3 m forward each time the car comes within the goal radius.",
    walls=corridor(back=-1.0, front=None),
    goal_advance=3.0,
    tags=("transfer",),
)

BOUNDARY_FREE = World(
    name="boundary-free",
    description="No walls at all: the lidar sees nothing; the goal ahead as in training.",
    walls=(),
    tags=("transfer",),
)

CONTINUOUS_PATH = World(
    name="continuous-path",
    description="The training path with its front wall removed: the path goes on past the goal.",
    walls=corridor(back=-1.0, front=None),
    tags=("transfer",),
)

WORLDS: dict[str, World] = {w.name: w for w in (TRAINING, DYNAMIC_GOAL, BOUNDARY_FREE, CONTINUOUS_PATH)}
"""Every world by name."""


def get_world(name: str) -> World:
    """The world called ``name``, or a ValueError listing the known ones."""
    try:
        return WORLDS[name]
    except KeyError:
        raise ValueError(f"unknown world {name!r}; known worlds: {', '.join(WORLDS)}") from None
