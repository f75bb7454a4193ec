"""The reverse worlds as gymnasium ids: the simulator with the reverse's objective."""

from __future__ import annotations

from primitives.env_factory import env_makers
from primitives.env_factory import register_gym_ids as register_ids
from primitives.reverse.objective import ReverseObjective

MAX_EPISODE_STEPS = 300
"""12 s: the scripted controller backs 3 m in about 8 s, slowing onto the goal."""

GYM_IDS = {"reverse-varied": "DiffDrive/Reverse-v1", "reverse-open": "DiffDrive/ReverseOpen-v1",
           "reverse-dead-end": "DiffDrive/ReverseDeadEnd-v1"}


def make_objective(*, finish_tolerance: float = 0.3, approach_time: float = 0.8, finish_bonus: float = 10.0,
                   collision_penalty: float = 10.0, terminate_on_collision: bool = True) -> ReverseObjective:
    """The reverse's objective with its settings (``ReverseObjective``)."""
    return ReverseObjective(finish_tolerance=finish_tolerance, approach_time=approach_time, finish_bonus=finish_bonus,
                            collision_penalty=collision_penalty, terminate_on_collision=terminate_on_collision)


make_env, make_vector_env = env_makers(make_objective, "reverse-varied")


def register_gym_ids() -> None:
    """Register every reverse world's id (idempotent)."""
    register_ids(GYM_IDS, __name__, MAX_EPISODE_STEPS)
