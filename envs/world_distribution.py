"""Worlds drawn per episode: a distribution of corridors, goals, sensors and grip, declared as data.

A ``WorldDistribution`` is to training what a ``World`` is to a test: the arena, except that every
reset draws a new one from the reset's seed. It covers the family the thesis's four worlds belong to
(a corridor with or without side, back and front walls, a goal ahead) and widens every parameter,
so a primitive cannot learn one world's cues (where the front wall stops it) instead of the goal.

Walls are four long boxes made once per env (left, right, back, front), three more where a distribution opens
side branches, and moved into place at each reset; an absent wall is parked far outside the lidar's range.
Every draw comes from the env's ``np_random`` in a fixed order, so an episode depends only on its reset seed
and actions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

Range = tuple[float, float]


def _check_range(owner: str, name: str, value: Range, low: float, high: float = math.inf) -> None:
    lo, hi = value
    if not (math.isfinite(lo) and math.isfinite(hi) and low <= lo <= hi <= high):
        raise ValueError(f"{owner}: {name} must be a range {low} <= low <= high <= {high}, got {value}")


def _check_probability(owner: str, name: str, value: float) -> None:
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise ValueError(f"{owner}: {name} must be a probability in [0, 1], got {value}")


def replace_fields(instance, kind: str, overrides: dict):
    """A copy of the dataclass ``instance`` with ``overrides``; a number given for a range means (v, v).

    An unknown field is refused, naming the ``kind`` and every known field; the copy is checked again.
    """
    known = {f.name for f in fields(instance)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f"{kind} {instance.name!r} has no field(s) {unknown}; known: {sorted(known)}")
    values = {f.name: getattr(instance, f.name) for f in fields(instance)}
    for key, value in overrides.items():
        if isinstance(values[key], tuple) and isinstance(value, int | float):
            value = (float(value), float(value))
        values[key] = tuple(value) if isinstance(value, list) else value
    return type(instance)(**values)


@dataclass(frozen=True)
class EpisodeLayout:
    """One episode's draw: the corridor, the start, the goal, the sensor and the grip.

    Attributes:
        half_width: corridor half width (m); the corridor's axis is world +y through x = 0.
        side_walls, back_wall: whether those walls stand.
        front_wall: world y of the front wall's inner face (m), or None.
        start: (x, y) world start position; the start heading is ``yaw`` (radians, world).
        goal: (x, y) world goal position.
        lidar_noise_std, lidar_dropout: the lidar's range noise (m) and dropout probability.
        wheel_friction: multiplier of the URDF wheels' lateral friction.
        back_gap: metres from the start to the back wall's face.
        maneuver: for a maneuver's episode (``envs.maneuver``), its kind; None: the goal is ``goal``.
        command: the maneuver's goal (radians of heading change, or metres).
        start_speed: m/s forward along the nose at the start.
        start_yaw_rate: rad/s the base turns at the start (counter-clockwise positive).
        opening: ``(side, near, far)``: one side wall (side -1 left, +1 right) opens from world y ``near`` to
            ``far`` into a branch corridor as wide, walled on both sides; None: no opening.
    """

    half_width: float
    side_walls: bool
    back_wall: bool
    front_wall: float | None
    start: tuple[float, float]
    yaw: float
    goal: tuple[float, float]
    lidar_noise_std: float
    lidar_dropout: float
    wheel_friction: float
    back_gap: float = 1.0
    maneuver: str | None = None
    command: float = 0.0
    start_speed: float = 0.0
    start_yaw_rate: float = 0.0
    opening: tuple[int, float, float] | None = None

    @property
    def blocked(self) -> bool:
        """A front wall stands between the start and the goal: no car can arrive (a maneuver never is)."""
        return self.maneuver is None and self.front_wall is not None and self.front_wall < self.goal[1]


@dataclass(frozen=True)
class WorldDistribution:
    """A family of corridor worlds; ``sample(rng)`` draws one episode's ``EpisodeLayout``.

    Every range is drawn uniformly; every probability decides one wall. The goal lies
    ``goal_distance`` ahead along the corridor from the start, shifted ``goal_lateral`` sideways (but
    kept ``CLEARANCE`` from the side walls); the start sits ``start_lateral`` from the corridor's axis
    (kept as clear) and faces the goal within ``yaw_jitter`` radians.
    """

    name: str
    description: str
    goal_distance: Range = (1.0, 10.0)
    """metres from the start to the goal along the corridor"""
    goal_lateral: Range = (-0.5, 0.5)
    """metres the goal sits beside the corridor's axis"""
    half_width: Range = (0.6, 2.5)
    """corridor half width (m)"""
    side_walls: float = 0.75
    """probability that both side walls stand"""
    back_wall: float = 0.75
    """probability that the back wall stands (1 m behind the start)"""
    front_wall: float = 0.5
    """probability that a front wall stands past the goal"""
    front_gap: Range = (0.6, 4.0)
    """metres from the goal to the front wall's face, when it stands"""
    blocked: float = 0.0
    """probability that the front wall stands between the start and the goal instead, ``front_gap`` short
    of the goal but at least ``BLOCK_MIN`` ahead of the start: the goal cannot be reached, and the skill is
    to stop before the wall"""
    start_lateral: Range = (-0.4, 0.4)
    """metres the start sits beside the corridor's axis"""
    yaw_jitter: float = 0.45
    """radians: the start heading is the goal's direction plus a uniform offset within this"""
    lidar_noise_std: Range = (0.0, 0.03)
    """the episode's lidar range noise std (m)"""
    lidar_dropout: Range = (0.0, 0.05)
    """the episode's probability that a ray reports no hit"""
    wheel_friction: Range = (0.6, 1.4)
    """the episode's wheel friction multiplier (1 = the URDF's)"""
    rolling_start: float = 0.0
    """probability that the car starts rolling (``start_speed``, ``start_yaw_rate``) instead of at rest: a
    composed task hands over to forward-to-goal at up to its initiation's 0.6 m/s, turning"""
    start_speed: Range = (0.1, 0.6)
    """m/s forward along the nose at a rolling start"""
    start_yaw_rate: Range = (-0.3, 0.3)
    """rad/s the base turns at a rolling start"""
    side_opening: float = 0.0
    """probability that, where the side walls stand, one of them (left or right, even odds) opens into a side
    branch, as at a junction of the compound tasks (``opening_near``, ``opening_width``)"""
    opening_near: Range = (0.5, 6.0)
    """metres from the start to the opening's near edge, along the corridor"""
    opening_width: Range = (1.2, 3.0)
    """metres the opening spans along the corridor (the branch's width)"""
    tags: tuple[str, ...] = field(default=("train",))

    CLEARANCE = 0.35
    """metres kept between the side walls and the start or the goal (the car is 0.46 x 0.32 m)"""
    BLOCK_MIN = 1.0
    """metres from the start to the nearest face of a front wall that blocks the goal"""

    def __post_init__(self) -> None:
        owner = f"world distribution {self.name!r}"
        _check_range(owner, "goal_distance", self.goal_distance, 0.1)
        _check_range(owner, "goal_lateral", self.goal_lateral, -math.inf)
        _check_range(owner, "half_width", self.half_width, self.CLEARANCE + 0.05)
        _check_range(owner, "front_gap", self.front_gap, 0.3)
        _check_range(owner, "start_lateral", self.start_lateral, -math.inf)
        _check_range(owner, "lidar_noise_std", self.lidar_noise_std, 0.0)
        _check_range(owner, "lidar_dropout", self.lidar_dropout, 0.0, 1.0)
        _check_range(owner, "wheel_friction", self.wheel_friction, 0.05)
        _check_range(owner, "start_speed", self.start_speed, 0.0, 1.0)
        _check_range(owner, "start_yaw_rate", self.start_yaw_rate, -1.0, 1.0)
        _check_range(owner, "opening_near", self.opening_near, 0.0)
        _check_range(owner, "opening_width", self.opening_width, 0.5)
        for name in ("side_walls", "back_wall", "front_wall", "blocked", "rolling_start", "side_opening"):
            _check_probability(owner, name, getattr(self, name))
        if not (math.isfinite(self.yaw_jitter) and 0.0 <= self.yaw_jitter < math.pi / 2):
            raise ValueError(f"{owner}: yaw_jitter must be in [0, pi/2) radians, got {self.yaw_jitter}")

    def with_overrides(self, **overrides) -> WorldDistribution:
        """A copy with some fields replaced; unknown names are refused with the known ones."""
        return replace_fields(self, "world distribution", overrides)

    @property
    def side_openings(self) -> bool:
        """Whether a layout may open a side wall (its arena then needs the branch's walls)."""
        return self.side_opening > 0.0

    def sample(self, rng: np.random.Generator) -> EpisodeLayout:
        """One episode's layout, drawn from ``rng`` (a fixed number of draws per distribution, in the same order).

        A distribution with rolling starts draws three more numbers after the 13 of one without, and one with
        side openings four more after those, so that the streams of distributions without them stay as they were.
        """
        u = rng.uniform(size=13)  # the 13th, ``blocked``'s, came last so that earlier runs' streams stay as they were

        def pick(r: Range, v: float) -> float:
            return r[0] + (r[1] - r[0]) * float(v)

        half_width = pick(self.half_width, u[0])
        side_walls = bool(u[1] < self.side_walls)
        back_wall = bool(u[2] < self.back_wall)
        front = bool(u[3] < self.front_wall)
        free = half_width - self.CLEARANCE if side_walls else math.inf
        start_x = float(np.clip(pick(self.start_lateral, u[4]), -free, free))
        goal_x = float(np.clip(pick(self.goal_lateral, u[5]), -free, free))
        ahead = pick(self.goal_distance, u[6])
        goal = (goal_x, ahead)
        front_wall = ahead + pick(self.front_gap, u[7]) if front else None
        if u[12] < self.blocked:
            front_wall = max(self.BLOCK_MIN, ahead - pick(self.front_gap, u[7]))
        heading = math.atan2(ahead, goal_x)
        yaw = heading + (2.0 * float(u[8]) - 1.0) * self.yaw_jitter
        speed = yaw_rate = 0.0
        if self.rolling_start > 0.0:
            rolling, v, w = rng.uniform(size=3)
            if rolling < self.rolling_start:
                speed, yaw_rate = pick(self.start_speed, v), pick(self.start_yaw_rate, w)
        opening = None
        if self.side_openings:
            opens, side, near, width = rng.uniform(size=4)
            if side_walls and opens < self.side_opening:
                y = pick(self.opening_near, near)
                opening = (-1 if side < 0.5 else 1, y, y + pick(self.opening_width, width))
        return EpisodeLayout(
            half_width=half_width, side_walls=side_walls, back_wall=back_wall, front_wall=front_wall,
            start=(start_x, 0.0), yaw=yaw, goal=goal,
            lidar_noise_std=pick(self.lidar_noise_std, u[9]), lidar_dropout=pick(self.lidar_dropout, u[10]),
            wheel_friction=pick(self.wheel_friction, u[11]), start_speed=speed, start_yaw_rate=yaw_rate,
            opening=opening,
        )


BACK_GAP = 1.0
"""metres from the start to the back wall's face."""
_THICK = 0.05  # half thickness of a wall (m)
_SIDE_HALF_LENGTH = 30.0
_CROSS_HALF_WIDTH = 6.0
_HEIGHT = 0.5
_PARKED = 500.0  # an absent wall stands this far away, beyond the lidar's 8 m


class MovableWalls:
    """Static boxes placed anew at each reset to realise a layout.

    Left, right, back and front walls, and with ``openings`` three more for a layout's ``opening``: the
    opened side wall's part past the opening and the branch's two walls.
    """

    def __init__(self, client, origin: tuple[float, float] = (0.0, 0.0), openings: bool = False) -> None:
        self._p = client
        self._origin = origin
        """World (x, y) of the arena's own origin: every position below is relative to it."""
        ox, oy = origin
        color = [0.55, 0.55, 0.6, 1]
        side = [_THICK, _SIDE_HALF_LENGTH, _HEIGHT / 2]
        cross = [_CROSS_HALF_WIDTH, _THICK, _HEIGHT / 2]
        shapes = (side, side, cross, cross) + ((side, cross, cross) if openings else ())
        self.bodies = tuple(
            client.createMultiBody(
                0,
                client.createCollisionShape(client.GEOM_BOX, halfExtents=half),
                client.createVisualShape(client.GEOM_BOX, halfExtents=half, rgbaColor=color),
                [ox + _PARKED + 20.0 * i, oy + _PARKED, _HEIGHT / 2],
            )
            for i, half in enumerate(shapes)
        )

    def place(self, layout: EpisodeLayout) -> None:
        """Move the walls to ``layout``'s corridor (absent ones far away)."""
        w, z = layout.half_width + _THICK, _HEIGHT / 2
        side_y = -BACK_GAP + _SIDE_HALF_LENGTH - 2 * _THICK
        where = [
            (-w, side_y) if layout.side_walls else None,
            (w, side_y) if layout.side_walls else None,
            (0.0, -layout.back_gap - _THICK) if layout.back_wall else None,
            (0.0, layout.front_wall + _THICK) if layout.front_wall is not None else None,
        ]
        if layout.opening is not None:
            if len(self.bodies) < 7:
                raise ValueError("this layout opens a side wall; the arena's walls were made without openings "
                                 "(MovableWalls(openings=True))")
            side, near, far = layout.opening
            branch_x = side * (layout.half_width + _CROSS_HALF_WIDTH)
            where[0 if side < 0 else 1] = (side * w, near - _SIDE_HALF_LENGTH)  # the wall up to the opening
            where += [(side * w, far + _SIDE_HALF_LENGTH), (branch_x, near - _THICK), (branch_x, far + _THICK)]
        ox, oy = self._origin
        for i, body in enumerate(self.bodies):
            xy = where[i] if i < len(where) else None
            x, y = xy if xy is not None else (_PARKED + 20.0 * i, _PARKED)
            self._p.resetBasePositionAndOrientation(body, [ox + x, oy + y, z], [0, 0, 0, 1])


VARIED = WorldDistribution(
    name="varied",
    description="Corridors 1.2-5 m wide or no walls, a goal 1-10 m ahead, front wall near, far or absent, "
    "lidar noise and dropout, wheel grip 0.6-1.4x: forward-to-goal's training distribution.",
)

VARIED_BLOCKED = replace(
    VARIED, name="varied-blocked", blocked=0.15,
    description=VARIED.description + " In 15% of the episodes a wall stands between the start and the goal "
    "(at least 1 m ahead): there the skill is to stop before it.",
)

VARIED_BLOCKED_35 = replace(
    VARIED_BLOCKED, name="varied-blocked-35", blocked=0.35,
    description=VARIED.description + " In 35% of the episodes a wall stands between the start and the goal "
    "(at least 1 m ahead): there the skill is to stop before it.",
)


@dataclass(frozen=True)
class MixedDistribution:
    """World distributions mixed by weight: each episode draws which one, then its layout from it.

    For a corner of a wider family that a primitive must master but that the family draws rarely
    (``parts`` = the family and the corner, the corner's weight being how often it is trained on).
    """

    name: str
    description: str
    parts: tuple[tuple[WorldDistribution, float], ...]
    """(distribution, weight) pairs; the weights are relative (they need not sum to 1)"""
    tags: tuple[str, ...] = field(default=("train",))

    def __post_init__(self) -> None:
        weights = [weight for _, weight in self.parts]
        if not self.parts or not all(math.isfinite(w) and w > 0.0 for w in weights):
            raise ValueError(f"mixed distribution {self.name!r}: parts must be (distribution, weight > 0) pairs, "
                             f"got weights {weights}")

    @property
    def side_openings(self) -> bool:
        """Whether any part may open a side wall."""
        return any(getattr(part, "side_openings", False) for part, _ in self.parts)

    def with_overrides(self, **overrides) -> MixedDistribution:
        """A copy with the same fields replaced in every part (each part refuses names it does not know)."""
        parts = tuple((part.with_overrides(**overrides), weight) for part, weight in self.parts)
        return replace(self, parts=parts)

    def sample(self, rng: np.random.Generator) -> EpisodeLayout:
        """One episode's layout: one draw picks the part, the part then draws its own (a fixed count per part)."""
        weights = np.array([weight for _, weight in self.parts])
        index = int(np.searchsorted(np.cumsum(weights) / weights.sum(), rng.uniform(), side="right"))
        return self.parts[min(index, len(self.parts) - 1)][0].sample(rng)


VARIED_BLOCKED_CONE = replace(
    VARIED_BLOCKED_35, name="varied-blocked-cone", yaw_jitter=0.8,
    description=VARIED_BLOCKED_35.description + " The start up to 0.8 rad off the goal's direction (forward-to-goal's "
    "initiation cone) instead of 0.45.",
)

BLOCKED_CLOSE = replace(
    VARIED_BLOCKED_35, name="blocked-close", side_walls=1.0, half_width=(0.6, 1.0), blocked=1.0,
    goal_distance=(1.3, 4.0), front_gap=(0.3, 2.0), yaw_jitter=0.8,
    description="A 1.2-2 m corridor, a wall 1-3.7 m ahead standing 0.3-2 m before the goal, the start up to "
    "0.8 rad off: the skill is to stop before the wall and stay there, however near the goal behind it.",
)

VARIED_BLOCKED_WIDE = replace(
    VARIED_BLOCKED_35, name="varied-blocked-wide", goal_distance=(1.0, 12.0), half_width=(0.55, 3.0),
    yaw_jitter=0.8, lidar_noise_std=(0.0, 0.06), lidar_dropout=(0.0, 0.15), wheel_friction=(0.4, 1.6),
    description="Corridors 1.1-6 m wide or no walls, a goal 1-12 m ahead, the start up to 0.8 rad off, front wall "
    "near, far, absent or (35%) between the start and the goal, lidar noise up to 6 cm and dropout up to 15%, "
    "wheel grip 0.4-1.6x: every knob of ``varied-blocked-35`` widened past where a user is likely to turn it.",
)

VARIED_BLOCKED_ROLLING = replace(
    VARIED_BLOCKED_WIDE, name="varied-blocked-rolling", rolling_start=0.5,
    description=VARIED_BLOCKED_WIDE.description + " Half the episodes start rolling, 0.1-0.6 m/s forward and "
    "turning at up to 0.3 rad/s, as a composed task hands over to forward-to-goal after a turn or a stop.",
)

VARIED_BLOCKED_JUNCTION = replace(
    VARIED_BLOCKED_ROLLING, name="varied-blocked-junction", side_opening=0.3,
    description=VARIED_BLOCKED_ROLLING.description + " Where the side walls stand, 30% of the episodes open one of "
    "them into a side branch 1.2-3 m wide, 0.5-6 m ahead of the start, as at the compound tasks' junctions.",
)

VARIED_BLOCKED_CLOSE = MixedDistribution(
    name="varied-blocked-close", parts=((VARIED_BLOCKED_35, 0.85), (BLOCKED_CLOSE, 0.15)),
    description=VARIED_BLOCKED_35.description + " In another 15%, a narrow corridor, a heading up to 0.8 rad off "
    "and a wall close before a near goal (``blocked-close``), the corner where learned actors crept into the wall.",
)

OPEN_GROUND = replace(
    VARIED_BLOCKED_ROLLING, name="open-ground", side_walls=0.0, back_wall=0.0, front_wall=0.0, blocked=0.0,
    description="No walls at all, as in boundary-free: the lidar sees nothing; a goal 1-12 m ahead, the start up to "
    "0.8 rad off and half the episodes rolling, lidar noise and dropout, wheel grip 0.4-1.6x.",
)

VARIED_BLOCKED_OPEN = MixedDistribution(
    name="varied-blocked-open", parts=((VARIED_BLOCKED_ROLLING, 0.8), (OPEN_GROUND, 0.2)),
    description=VARIED_BLOCKED_ROLLING.description + " In another 20%, no walls at all (``open-ground``): the "
    "rolling distribution leaves every wall out in 2% of its episodes (no side walls 25%, no back wall 25%, "
    "nothing ahead 32.5%), too rarely for an actor to learn to stop where the lidar sees nothing.",
)

VARIED_JUNCTION_OPEN = MixedDistribution(
    name="varied-junction-open", parts=((VARIED_BLOCKED_JUNCTION, 0.8), (OPEN_GROUND, 0.2)),
    description=VARIED_BLOCKED_JUNCTION.description + " In another 20%, no walls at all (``open-ground``).",
)

WORLD_DISTRIBUTIONS: dict[str, WorldDistribution | MixedDistribution] = {
    d.name: d for d in (VARIED, VARIED_BLOCKED, VARIED_BLOCKED_35, VARIED_BLOCKED_CONE, BLOCKED_CLOSE,
                         VARIED_BLOCKED_CLOSE, VARIED_BLOCKED_WIDE, VARIED_BLOCKED_ROLLING, VARIED_BLOCKED_JUNCTION,
                         OPEN_GROUND, VARIED_BLOCKED_OPEN, VARIED_JUNCTION_OPEN)
}
"""Every world distribution by name (primitives add theirs with ``register_world_distribution``)."""


def register_world_distribution(distribution) -> None:
    """Make ``distribution`` (anything with ``name`` and ``sample(rng) -> EpisodeLayout``) a world name.

    Idempotent for the same object; another distribution under a taken name is refused.
    """
    from envs.worlds import WORLDS

    taken = WORLD_DISTRIBUTIONS.get(distribution.name)
    if taken is not None and taken != distribution or distribution.name in WORLDS:
        raise ValueError(f"a world named {distribution.name!r} is already registered")
    WORLD_DISTRIBUTIONS[distribution.name] = distribution


def resolve_world(world):
    """A ``World`` or ``WorldDistribution`` by name (or as given), or a ValueError listing every name."""
    from envs.worlds import WORLDS, World

    if isinstance(world, World) or hasattr(world, "sample"):
        return world
    if world in WORLDS:
        return WORLDS[world]
    if world in WORLD_DISTRIBUTIONS:
        return WORLD_DISTRIBUTIONS[world]
    known = ", ".join([*WORLDS, *WORLD_DISTRIBUTIONS])
    raise ValueError(f"unknown world {world!r}; known worlds: {known}")
