"""The stop worlds as gymnasium ids: the simulator with the stop's objective."""

from __future__ import annotations

from primitives.env_factory import env_makers
from primitives.env_factory import register_gym_ids as register_ids
from primitives.stop.objective import StopObjective

MAX_EPISODE_STEPS = 100
"""4 s: full braking stops the car from 1 m/s in about 0.2 s."""

GYM_IDS = {"stop-varied": "DiffDrive/Stop-v1", "stop-open": "DiffDrive/StopOpen-v1",
           "stop-low-grip": "DiffDrive/StopLowGrip-v1"}


def make_objective(*, finish_tolerance: float = 0.05, overrun_scale: float = 0.5, yaw_rate_scale: float = 0.5,
                   finish_bonus: float = 10.0, collision_penalty: float = 10.0,
                   terminate_on_collision: bool = True) -> StopObjective:
    """The stop's objective with its settings (``StopObjective``)."""
    return StopObjective(finish_tolerance=finish_tolerance, overrun_scale=overrun_scale, yaw_rate_scale=yaw_rate_scale,
                         finish_bonus=finish_bonus, collision_penalty=collision_penalty,
                         terminate_on_collision=terminate_on_collision)


make_env, make_vector_env = env_makers(make_objective, "stop-varied")


def register_gym_ids() -> None:
    """Register every stop world's id (idempotent)."""
    register_ids(GYM_IDS, __name__, MAX_EPISODE_STEPS)
