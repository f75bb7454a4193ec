"""A safety brake outside the learned policies: time to collision and clearance from the lidar.

Rule (checked before every env step, on the observation the primitive is about to act on):

1. The car's footprint is a disc of ``radius`` metres centred ``center_offset`` metres along the
   nose from the base (the racecar is about 0.46 m x 0.32 m with its base near the front axle, so
   the defaults cover it with a few centimetres to spare).
2. The disc moves in a straight line: along the base's planar velocity, or along the nose when the
   car is slower than ``min_speed`` (a car at rest can only set off that way). Every lidar hit
   (hit fraction < 1) the disc would sweep over has a gap: how far the disc travels before its
   edge touches it. The smallest gap is the clearance; clearance / speed is the time to
   collision (TTC; infinite below ``min_speed``). Hits the disc would pass, or behind it, count not.
3. The guard brakes when the TTC is below ``time_to_collision`` seconds or the clearance is below
   ``clearance`` metres: the throttle is cut to at most 0 (0 makes the wheel motors hold the
   wheels, which stops the car from 1 m/s in about 0.4 s and 0.2 m; a primitive asking to reverse
   may still back away), steering as the primitive asked. The decision records the TTC, the
   clearance, the ray and why.

The clearance rule keeps a car that keeps asking for throttle from creeping up to a wall it has
stopped at: it stays ``clearance`` metres away, where the wall is still beyond the lidar's 0.25 m
minimum range. Limits: the lidar sees a 270 degree fan, so nothing straight behind the car is seen,
and the straight-line prediction ignores turning. Switch it off (``enabled=False``, ``--no-guard``)
to measure the primitives alone; the decision is still computed and recorded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from composer.frames import yaw_of
from envs import OBS_LAYOUT


@dataclass(frozen=True)
class GuardConfig:
    """Settings of the safety brake (see the module docstring for the rule)."""

    enabled: bool = True
    """Whether the guard may override the primitive at all."""
    time_to_collision: float = 0.6
    """Seconds: brake when the predicted time to touch a lidar hit is below this."""
    clearance: float = 0.15
    """Metres: brake when the footprint's edge is nearer than this to a hit in its path."""
    radius: float = 0.30
    """Metres: radius of the disc that stands for the car's footprint."""
    center_offset: float = -0.08
    """Metres along the nose from the base to the disc's centre (negative: behind the base)."""
    min_speed: float = 0.05
    """m/s: below this planar speed the car counts as standing, heading along its nose."""

    def __post_init__(self) -> None:
        for name in ("time_to_collision", "clearance", "radius", "min_speed"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"guard {name} must be positive, got {getattr(self, name)}")


@dataclass(frozen=True)
class GuardDecision:
    """What the guard concluded for one env step.

    Attributes:
        brake: whether it cuts the throttle.
        time_to_collision: predicted seconds until the footprint touches a lidar hit (``inf``: none).
        clearance: metres the footprint can travel before touching one (``inf``: none in its path).
        ray: index of the ray of that hit, or None.
        reason: one line for the recording, e.g. ``"time to collision 0.41 s < 0.60 s ..."``.
    """

    brake: bool
    time_to_collision: float
    clearance: float = math.inf
    ray: int | None = None
    reason: str = ""


CLEAR = GuardDecision(False, math.inf, reason="no lidar hit in the car's path")


def sweep(obs: np.ndarray, config: GuardConfig) -> tuple[float, float, int | None]:
    """(TTC s, clearance m, ray) for one observation ``(414,)``, in any frame (see the module docstring)."""
    hit = np.asarray(obs[OBS_LAYOUT["lidar_hit_fraction"]]) < 1.0
    if not hit.any():
        return math.inf, math.inf, None
    velocity = np.asarray(obs[OBS_LAYOUT["linear_velocity"]], dtype=np.float64)[:2]
    speed = float(np.hypot(*velocity))
    yaw = yaw_of(obs[OBS_LAYOUT["orientation"]])
    nose = np.array([math.cos(yaw), math.sin(yaw)])
    direction = velocity / speed if speed >= config.min_speed else nose
    base = np.asarray(obs[OBS_LAYOUT["position"]], dtype=np.float64)[:2]
    rel = np.asarray(obs[OBS_LAYOUT["lidar_hit_point"]], dtype=np.float64).reshape(-1, 3)[:, :2]
    rel = rel - (base + config.center_offset * nose)
    along = rel @ direction
    perp_sq = np.einsum("ij,ij->i", rel, rel) - along * along
    r_sq = config.radius * config.radius
    in_path = hit & (along > 0.0) & (perp_sq < r_sq)
    if not in_path.any():
        return math.inf, math.inf, None
    gaps = np.where(in_path, np.clip(along - np.sqrt(np.clip(r_sq - perp_sq, 0.0, None)), 0.0, None), np.inf)
    ray = int(np.argmin(gaps))
    gap = float(gaps[ray])
    return (gap / speed if speed >= config.min_speed else math.inf), gap, ray


class SafetyGuard:
    """Applies the time-to-collision brake to a primitive's actions (see the module docstring)."""

    def __init__(self, config: GuardConfig) -> None:
        self.config = config

    def check(self, obs: np.ndarray) -> GuardDecision:
        """The decision for the observation ``(414,)`` (any frame) the next action is for."""
        ttc, gap, ray = sweep(obs, self.config)
        if ray is None:
            return CLEAR
        c = self.config
        if ttc < c.time_to_collision:
            why = f"time to collision {ttc:.2f} s < {c.time_to_collision:.2f} s"
        elif gap < c.clearance:
            why = f"clearance {gap:.2f} m < {c.clearance:.2f} m"
        else:
            return GuardDecision(False, ttc, gap, ray, f"clear: time to collision {ttc:.2f} s, clearance {gap:.2f} m")
        verdict = "braking" if c.enabled else "guard off, not braking"
        return GuardDecision(c.enabled, ttc, gap, ray, f"{why} (lidar ray {ray}), {verdict}")

    @staticmethod
    def apply(action: np.ndarray, decision: GuardDecision) -> np.ndarray:
        """``action`` (2,) with the throttle cut to at most 0 when ``decision`` brakes, else unchanged."""
        if not decision.brake:
            return action
        return np.array([min(float(action[0]), 0.0), float(action[1])])


__all__ = ["CLEAR", "GuardConfig", "GuardDecision", "SafetyGuard", "sweep"]
