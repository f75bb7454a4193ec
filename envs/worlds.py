"""Arenas as data: the thesis's training world and its three unseen test worlds (sections 4.2, 5.2).

World coordinates put the nominal start at the origin with the path running along +y, so a world's
own frame is also the task frame of an episode that starts at its nominal pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace


@dataclass(frozen=True)
class Wall:
    """A static box: centre ``(x, y)`` and half extents ``(hx, hy)`` in metres, standing on the ground."""

    center: tuple[float, float]
    half_extents: tuple[float, float]
    height: float = 0.5


@dataclass(frozen=True)
class Corridor:
    """A straight walled path along +y, as data.

    Side walls stand ``half_width`` from its axis (x = 0), a back wall at y = ``back`` and a front
    wall at y = ``front`` (their inner faces; None: that wall is absent). Without ``sides`` only the
    back and front walls stand.
    """

    half_width: float = 1.0
    back: float | None = -1.0
    front: float | None = None
    sides: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.half_width) and self.half_width > 0.3):
            raise ValueError(f"corridor half_width must be a number > 0.3 m (the car is 0.32 m wide), "
                             f"got {self.half_width}")
        for name in ("back", "front"):
            value = getattr(self, name)
            if value is not None and not math.isfinite(value):
                raise ValueError(f"corridor {name} must be a finite y (m) or None, got {value}")
        if self.back is not None and self.front is not None and self.front <= self.back:
            raise ValueError(f"corridor front wall ({self.front}) must lie ahead of its back wall ({self.back})")

    def walls(self) -> tuple[Wall, ...]:
        """The corridor's walls (side walls run 40 m past the back wall when there is no front wall)."""
        back = self.back if self.back is not None else -1.0
        return corridor(back, self.front, self.half_width, sides=self.sides, back_wall=self.back is not None)


@dataclass(frozen=True)
class World:
    """One arena: its walls, how an episode starts and how its goal behaves.

    The start pose is the nominal ``start`` (x, y) plus a uniform offset within ``start_jitter``
    (x, y in metres) and a heading of +y plus a uniform offset within ``yaw_jitter`` (radians). The
    goal lies straight up the path from the start, ``goal_distance`` metres ahead, drawn uniformly
    from the range, unless ``goal_point`` fixes it (x, y): then the task frame points from the start at
    it. When ``goal_advance`` is set, the goal moves that far forward every time the car comes within
    the goal radius (the thesis's dynamic goal). The car starts at rest, or rolling ``start_speed`` m/s
    forward (a composed task's hand-off).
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
    corridor: Corridor | None = None
    """when set, ``walls`` are this corridor's (``vary_world`` changes its width and walls)"""
    goal_point: tuple[float, float] | None = None
    """when set, the goal stands here (world x, y) instead of ``goal_distance`` straight ahead"""
    start_speed: float = 0.0
    """m/s forward along the nose at the start (no draw: every episode the same)"""

    def __post_init__(self) -> None:
        if self.corridor is not None:
            object.__setattr__(self, "walls", self.corridor.walls())
        low, high = self.goal_distance
        if not 0.0 < low <= high:
            raise ValueError(
                f"world {self.name!r}: goal_distance must be a range 0 < low <= high, got {self.goal_distance}"
            )
        if not (math.isfinite(self.start_speed) and 0.0 <= self.start_speed <= 1.0):
            raise ValueError(f"world {self.name!r}: start_speed must be in [0, 1] m/s, got {self.start_speed}")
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

    def draw_start(self, rng) -> tuple[float, float, float, float]:
        """An episode's start ``(x, y, yaw)`` and goal distance from ``rng``, in this order of draws."""
        jx, jy = self.start_jitter
        x = self.start[0] + rng.uniform(-jx, jx)
        y = self.start[1] + rng.uniform(-jy, jy)
        yaw = math.pi / 2 + rng.uniform(-self.yaw_jitter, self.yaw_jitter)
        return float(x), float(y), float(yaw), float(rng.uniform(*self.goal_distance))


HALF_WIDTH = 1.0
"""Half the width of the walled path (m): the path is 2 m wide."""

WALL_THICKNESS = 0.1


def corridor(
    back: float, front: float | None, half_width: float = HALF_WIDTH, *, sides: bool = True, back_wall: bool = True
) -> tuple[Wall, ...]:
    """Side walls from ``back`` to the end of the path, a back wall, and a front wall unless ``front`` is None."""
    end = front if front is not None else back + 40.0
    length = end - back
    t = WALL_THICKNESS / 2
    walls = []
    if sides:
        walls += [
            Wall((-half_width - t, back + length / 2), (t, length / 2 + 2 * t)),
            Wall((half_width + t, back + length / 2), (t, length / 2 + 2 * t)),
        ]
    if back_wall:
        walls.append(Wall((0.0, back - t), (half_width + 2 * t, t)))
    if front is not None:
        walls.append(Wall((0.0, front + t), (half_width + 2 * t, t)))
    return tuple(walls)


TRAINING = World(
    name="training",
    description="A forward path walled on all four sides; the goal ahead of the start, near the front wall.",
    corridor=Corridor(front=5.75),
    tags=("train",),
)

DYNAMIC_GOAL = World(
    name="dynamic-goal",
    description="A long walled path; the goal moves 3 m forward each time the car comes within the goal radius.",
    corridor=Corridor(),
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
    corridor=Corridor(),
    tags=("transfer",),
)

WORLDS: dict[str, World] = {w.name: w for w in (TRAINING, DYNAMIC_GOAL, BOUNDARY_FREE, CONTINUOUS_PATH)}
"""Every world by name."""


def register_world(world: World) -> None:
    """Make ``world`` known by its name (e.g. a compound task's arena, tagged ``"task"``).

    Idempotent for equal worlds; another world under a taken name is refused.
    """
    taken = WORLDS.get(world.name)
    if taken is not None and taken != world:
        raise ValueError(f"a different world named {world.name!r} is already registered")
    WORLDS[world.name] = world


def get_world(name: str) -> World:
    """The world called ``name``, or a ValueError listing the known ones."""
    try:
        return WORLDS[name]
    except KeyError:
        raise ValueError(f"unknown world {name!r}; known worlds: {', '.join(WORLDS)}") from None


WORLD_VARIATIONS = {
    "goal_distance": "metres ahead of the start: a number or [low, high]",
    "start_jitter": "[x, y] metres of uniform start offset",
    "yaw_jitter": "radians of uniform start heading offset",
    "start_speed": "m/s forward at the start (0: at rest)",
    "half_width": "corridor half width (m)",
    "front_wall": "y of the front wall's face (m from the nominal start), or none",
    "back_wall": "true or false: the wall 1 m behind the start",
    "side_walls": "true or false: the corridor's side walls",
}
"""What ``vary_world`` can change, with what each value means."""


def vary_world(world: World, **variations) -> World:
    """``world`` with some of ``WORLD_VARIATIONS`` changed (walls rebuilt); unknown keys are refused.

    The walls follow the world's ``Corridor``; a world without one (boundary-free) gets a corridor
    only when ``side_walls`` is true or a ``front_wall`` or ``back_wall`` is asked for.
    """
    unknown = sorted(set(variations) - set(WORLD_VARIATIONS))
    if unknown:
        raise ValueError(f"unknown world variation(s) {unknown}; known: {', '.join(WORLD_VARIATIONS)}")
    fields = {k: variations[k] for k in ("goal_distance", "start_jitter", "yaw_jitter", "start_speed")
              if k in variations}
    if "goal_distance" in fields:
        value = fields["goal_distance"]
        fields["goal_distance"] = (float(value),) * 2 if isinstance(value, int | float) else tuple(map(float, value))
    if "start_jitter" in fields:
        fields["start_jitter"] = tuple(map(float, fields["start_jitter"]))
    for key, value in fields.items():
        values = value if isinstance(value, tuple) else (value,)
        if not all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in values):
            raise ValueError(f"world variation {key} must be a finite number, got {value!r}")
    walls = {k: variations[k] for k in ("half_width", "front_wall", "back_wall", "side_walls") if k in variations}
    if walls:
        base = world.corridor
        if base is None:
            base = Corridor(back=None, front=None, sides=False)
        front = walls.get("front_wall", base.front)
        if isinstance(front, str):
            if front.lower() != "none":
                raise ValueError(f"front_wall must be a y in metres or 'none', got {front!r}")
            front = None
        back = base.back
        if "back_wall" in walls:
            back = -1.0 if _flag("back_wall", walls["back_wall"]) else None
        sides = _flag("side_walls", walls["side_walls"]) if "side_walls" in walls else base.sides
        half_width = float(walls.get("half_width", base.half_width))
        fields["corridor"] = Corridor(half_width, back, None if front is None else float(front), sides)
        fields["walls"] = ()
    return replace(world, **fields)


def _flag(name: str, value) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false"):
        return value.lower() == "true"
    raise ValueError(f"world variation {name} must be true or false, got {value!r}")
