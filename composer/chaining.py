"""The static chaining check: whether each step can start where the one before it ends.

Before a task runs, every step's start conditions (its primitive's initiation conditions plus the
step's ``start_when``) are compared with the states the car can be in when that step starts:

- the first step: at rest at the episode frame's origin, nose along +y within the world's yaw jitter;
- after a step that ends at ``reached``: anywhere within the reached radius of that step's goal,
  nose along the leg it drove within ``HEADING_TOLERANCE``, at any speed up to the car's top speed,
  not collided (a collision would have ended the step as a failure);
- after a step that ends only by ``timeout``: anywhere, at any speed up to the top speed;
- after a step that ends by its primitive's finish rule (``until.finished``): within ``FINISH_RADIUS``
  of where it nominally finishes (a goal point, a turn's arc end), heading where it leaves (a turn's
  new heading) within ``HEADING_TOLERANCE``, at the speeds its spec's ``finish_speed`` declares.

Each quantity gets the range of values over those states (positions and headings are sampled on the
radius disc, world goals at the ends and middle of the world's goal range). A condition is
``holds`` when the whole range satisfies it, ``fails`` when none of it does (the steps cannot chain,
and ``compose`` refuses to run), and ``run time`` otherwise: the composer then checks it at the
hand-off (and waits, braking, for speed conditions; see ``composer.switch``). A speed limit that the
previous step cannot end within therefore only holds at run time by that braking wait: with the
task's ``switch.max_wait = 0`` there is none, and the check fails (put a ``stop`` step before it).
Only the success path is modelled: after a failed step with ``on_failure = "continue"`` the state is
whatever it was.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from composer.frames import wrap_angle
from composer.task import PlannedManeuver, RouteCursor, Task
from envs import TOP_SPEED
from primitives import Condition, get_spec

HEADING_TOLERANCE = 0.25
"""rad: how far the nose may point off the leg it drove when a step ends at ``reached``."""

FINISH_RADIUS = 0.3
"""m: how far from its nominal end a maneuver may finish (a turn's arc varies with speed and grip)."""

_WIDE = {"heading_error": (0.0, math.pi), "yaw_rate": (0.0, 1.5), "overrun": (0.0, math.inf)}
"""Ranges of the quantities the check does not model: a condition on them is checked at run time."""

_RING = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)


@dataclass(frozen=True)
class HandOff:
    """One start condition of one step against the range of states the step can start in."""

    step: int
    step_name: str
    condition: Condition
    source: str
    verdict: str
    low: float
    high: float

    def describe(self) -> str:
        """One line, e.g. ``"step 2 'leg-2': goal_bearing <= 0.8 (initiation) fails: 1.40..1.75"``."""
        c = self.condition
        return (
            f"step {self.step + 1} {self.step_name!r}: {c.quantity} {c.op} {c.value:g} ({self.source}) "
            f"{self.verdict}: it can start with {c.quantity} in [{self.low:.2f}, {self.high:.2f}]"
        )


@dataclass(frozen=True)
class ChainReport:
    """Every hand-off's verdict; ``broken`` lists those that cannot hold."""

    handoffs: tuple[HandOff, ...]

    @property
    def broken(self) -> tuple[HandOff, ...]:
        """The hand-offs whose condition fails for every possible start state."""
        return tuple(h for h in self.handoffs if h.verdict == "fails")

    @property
    def at_run_time(self) -> tuple[HandOff, ...]:
        """The hand-offs that depend on how the run goes (checked when the step starts)."""
        return tuple(h for h in self.handoffs if h.verdict == "run time")

    def summary(self) -> str:
        """One line: how many hold, fail, wait for the run."""
        n = len(self.handoffs)
        return f"chaining: {n - len(self.broken) - len(self.at_run_time)} of {n} start conditions hold, " \
               f"{len(self.at_run_time)} checked at run time, {len(self.broken)} cannot hold"

    def raise_if_broken(self, task: Task) -> None:
        """ValueError naming the steps that cannot chain."""
        if self.broken:
            lines = "; ".join(h.describe() for h in self.broken)
            raise ValueError(f"task {task.name!r} cannot chain: {lines}; change the goals or the start conditions")


def _verdict(condition: Condition, low: float, high: float, max_wait: int = 0) -> str:
    verdict = _range_verdict(condition, low, high)
    if verdict == "fails" and condition.quantity == "speed" and condition.op == "<=" and max_wait > 0:
        return "run time"  # the composer brakes at the hand-off until it holds
    return verdict


def _range_verdict(condition: Condition, low: float, high: float) -> str:
    eps = 1e-9
    v = condition.value
    if condition.op == "<=":
        return "holds" if high <= v + eps else "fails" if low > v + eps else "run time"
    if condition.op == ">=":
        return "holds" if low >= v - eps else "fails" if high < v - eps else "run time"
    if condition.op == "==":
        return "holds" if abs(low - v) <= eps and abs(high - v) <= eps else "fails" if v < low - eps or v > high + eps \
            else "run time"
    raise ValueError(f"condition on {condition.quantity!r} has operator {condition.op!r}; expected '<=', '>=' or '=='")


def _route_variants(task: Task) -> list[list[tuple[np.ndarray, np.ndarray, PlannedManeuver | None]]]:
    """Per world-goal sample: each step's (goal, direction of the leg before it, its planned maneuver)."""
    low, high = task.world.goal_distance
    variants = []
    for distance in sorted({low, (low + high) / 2, high}):
        cursor, legs = RouteCursor(), []
        for step in task.steps:
            direction = cursor.direction.copy()
            if step.goal.kind == "maneuver":
                planned = cursor.maneuver_for(step.goal)
                legs.append((planned.goal_episode, direction, planned))
                cursor.advance_maneuver(planned.end_episode, planned.heading_out)
                continue
            goal = cursor.goal_for(step.goal, np.array([0.0, distance]))
            legs.append((goal, direction, None))
            cursor.advance(goal)
        variants.append(legs)
    return variants


def _start_ranges(task: Task, i: int, legs: list) -> dict[str, tuple[float, float]]:
    goal = legs[i][0]
    if legs[i][2] is not None:  # a maneuver's goal moves with the car: only the speed matters before it starts
        goal = None
    if i == 0:
        positions = np.zeros((1, 2))
        jitter = task.world.yaw_jitter
        headings = np.array([math.pi / 2 - jitter, math.pi / 2, math.pi / 2 + jitter])
        speed, collided = (0.0, 0.0), (0.0, 0.0)
    else:
        previous = task.steps[i - 1]
        planned = legs[i - 1][2]
        if previous.until.reached is None and not previous.until.finished:
            return {"speed": (0.0, TOP_SPEED), "goal_distance": (0.0, math.inf), "goal_bearing": (0.0, math.pi),
                    "collided": (0.0, 0.0 if previous.until.collision else 1.0),
                    "steps": (0.0, float(task.switch.max_wait)), **_WIDE}
        if planned is not None:
            r, end = FINISH_RADIUS, planned.end_episode
            yaw = planned.heading_out
        else:
            r = previous.until.reached or task.env_options.get("goal_radius", 0.5)
            end, direction = legs[i - 1][0], legs[i][1]
            yaw = math.atan2(direction[1], direction[0])
        ring = np.stack([np.cos(_RING), np.sin(_RING)], axis=1)
        positions = np.concatenate([end[None], end + r * ring, end + 0.5 * r * ring])
        headings = np.array([yaw - HEADING_TOLERANCE, yaw, yaw + HEADING_TOLERANCE])
        ends_at_rest = previous.until.finished and previous.until.reached is None
        speed = tuple(get_spec(previous.primitive).finish_speed) if ends_at_rest else (0.0, TOP_SPEED)
        collided = (0.0, 0.0)
    if goal is None:
        return {"speed": speed, "goal_distance": (0.0, math.inf), "goal_bearing": (0.0, math.pi),
                "collided": collided, "steps": (0.0, float(task.switch.max_wait)), **_WIDE}
    to_goal = goal - positions
    distances = np.hypot(to_goal[:, 0], to_goal[:, 1])
    directions = np.arctan2(to_goal[:, 1], to_goal[:, 0])
    bearings = [abs(wrap_angle(float(d - h))) for d in directions for h in headings]
    return {"speed": speed, "goal_distance": (float(distances.min()), float(distances.max())),
            "goal_bearing": (min(bearings), max(bearings)), "collided": collided,
            "steps": (0.0, float(task.switch.max_wait)), **_WIDE}  # a step may wait up to max_wait steps to start


def check_chaining(task: Task, initiation: Sequence[tuple[Condition, ...]] | None = None) -> ChainReport:
    """Check every step's start conditions against the states it can start in (see the module docstring).

    ``initiation`` gives each step's primitive conditions (from the loaded skills' manifests);
    by default they come from the primitives' specs.
    """
    if initiation is None:
        initiation = [get_spec(s.primitive).initiation for s in task.steps]
    variants = _route_variants(task)
    handoffs = []
    for i, step in enumerate(task.steps):
        ranges = [_start_ranges(task, i, legs) for legs in variants]
        tagged = [(c, f"{step.ref} initiation") for c in initiation[i]] + [(c, "start_when") for c in step.start_when]
        for condition, source in tagged:
            low = min(r[condition.quantity][0] for r in ranges)
            high = max(r[condition.quantity][1] for r in ranges)
            verdict = _verdict(condition, low, high, task.switch.max_wait)
            handoffs.append(HandOff(i, step.name, condition, source, verdict, low, high))
    return ChainReport(tuple(handoffs))


__all__ = ["FINISH_RADIUS", "HEADING_TOLERANCE", "ChainReport", "HandOff", "check_chaining"]
