"""What a step's primitive sees: its task frame, its observation in that frame, and the hand-off quantities.

The env reports observations in the episode's frame (origin at the episode's start, +y along the
world's path). When a task step starts, the composer puts a new task frame at the car's position
with +y pointing at the step's goal, exactly the frame the primitive was trained in, and re-expresses
every observation of the step in it (``envs.reframe_observation``), with the goal distance
recomputed for the step's goal.
"""

from __future__ import annotations

import math

import numpy as np

from envs import OBS_LAYOUT, TaskFrame, reframe_observation
from envs.frame import yaw_of

QUANTITIES = ("speed", "goal_distance", "goal_bearing", "collided", "steps", "heading_error", "yaw_rate", "overrun")
"""The scalars conditions may name (see ``primitives.Condition``)."""


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def step_frame(obs: np.ndarray, goal: np.ndarray) -> TaskFrame:
    """The task frame of a step starting now: origin at the car, +y toward ``goal``.

    ``obs``: (414,) and ``goal``: (2,) are in the episode frame; the result is described in it.
    A goal on top of the car has no direction, so the frame then points along the car's nose.
    """
    position = np.asarray(obs[OBS_LAYOUT["position"]], dtype=np.float64)[:2]
    goal = np.asarray(goal, dtype=np.float64)
    if math.hypot(*(goal - position)) < 1e-9:
        return TaskFrame((float(position[0]), float(position[1])), yaw_of(obs[OBS_LAYOUT["orientation"]]))
    return TaskFrame.toward((float(position[0]), float(position[1])), (float(goal[0]), float(goal[1])))


def goal_in_frame(frame: TaskFrame, goal: np.ndarray) -> np.ndarray:
    """(2,) an episode-frame goal expressed in ``frame``."""
    return frame.points_to_frame(np.array([goal[0], goal[1], 0.0]))[:2]


GOAL_FEATURES = ("distance", "signed-distance", "heading-error")
"""What a skill's observation carries as its goal value (its manifest's ``goal_feature``)."""


def step_observation(
    obs: np.ndarray, frame: TaskFrame, goal: np.ndarray, goal_feature: str = "distance",
    target_heading: float | None = None,
) -> np.ndarray:
    """(414,) float32: an episode-frame observation re-expressed in the step's ``frame``.

    The goal-distance value becomes the planar distance from the car to ``goal`` (episode frame, (2,));
    with ``goal_feature="signed-distance"`` it is negative once the car is past the goal along the
    frame's +y (``ArriveObjective``'s goal feature); with ``"heading-error"`` it is the signed angle
    from the nose to ``target_heading`` (step-frame radians; ``turn``'s goal feature).
    The orientation comes back with w >= 0 (``TaskFrame.quaternion_to_frame``), the sign a learned
    actor saw in training, whichever side of the +-180 degree line the step's frame points.
    """
    if goal_feature not in GOAL_FEATURES:
        raise ValueError(f"goal_feature {goal_feature!r} is not one of {GOAL_FEATURES}")
    position = np.asarray(obs[OBS_LAYOUT["position"]], dtype=np.float64)
    distance = math.hypot(goal[0] - position[0], goal[1] - position[1])
    if goal_feature == "signed-distance":
        along = frame.vectors_to_frame(np.array([goal[0] - position[0], goal[1] - position[1], 0.0]))[1]
        distance = -distance if along < 0.0 else distance
    out = reframe_observation(obs, frame, goal_distance=distance)
    if goal_feature == "heading-error":
        if target_heading is None:
            raise ValueError("goal_feature 'heading-error' needs the step's target_heading")
        out[OBS_LAYOUT["goal_distance"]] = wrap_angle(target_heading - yaw_of(out[OBS_LAYOUT["orientation"]]))
    return out


def quantities(obs: np.ndarray, goal: np.ndarray, *, collided: bool, steps: int,
               target_heading: float | None = None) -> dict[str, float]:
    """The condition quantities for an observation ``(414,)`` and a goal ``(2,)`` in the same frame.

    | Quantity        | Meaning                                                        | Unit |
    |-----------------|----------------------------------------------------------------|------|
    | ``speed``       | planar speed of the base                                       | m/s  |
    | ``goal_distance``| planar distance from the base to the goal                     | m    |
    | ``goal_bearing``| absolute angle between the car's nose and the direction to the goal | rad |
    | ``collided``    | 1 if the last env step touched a wall, else 0                  | -    |
    | ``steps``       | env steps taken in the current task step, waiting included     | -    |
    | ``heading_error``| absolute angle from the nose to ``target_heading`` (a turn's); 0 without one | rad |
    | ``yaw_rate``    | absolute yaw rate                                              | rad/s |
    | ``overrun``     | how far the base is past the goal along the frame's +y (0 before it) | m |
    """
    position = np.asarray(obs[OBS_LAYOUT["position"]], dtype=np.float64)
    velocity = np.asarray(obs[OBS_LAYOUT["linear_velocity"]], dtype=np.float64)
    dx, dy = float(goal[0] - position[0]), float(goal[1] - position[1])
    distance = math.hypot(dx, dy)
    yaw = yaw_of(obs[OBS_LAYOUT["orientation"]])
    bearing = abs(wrap_angle(math.atan2(dy, dx) - yaw)) if distance > 0 else 0.0
    heading = 0.0 if target_heading is None else abs(wrap_angle(target_heading - yaw))
    return {
        "speed": math.hypot(velocity[0], velocity[1]),
        "goal_distance": distance,
        "goal_bearing": bearing,
        "collided": 1.0 if collided else 0.0,
        "steps": float(steps),
        "heading_error": heading,
        "yaw_rate": abs(float(obs[OBS_LAYOUT["angular_velocity"]][2])),
        "overrun": max(0.0, -dy),
    }


__all__ = [
    "GOAL_FEATURES", "QUANTITIES", "goal_in_frame", "quantities", "step_frame", "step_observation", "wrap_angle",
    "yaw_of",
]
