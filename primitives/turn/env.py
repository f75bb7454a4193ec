"""The turn worlds as gymnasium ids: the simulator with the turn's objective."""

from __future__ import annotations

from primitives.env_factory import env_makers
from primitives.env_factory import register_gym_ids as register_ids
from primitives.turn.objective import TurnObjective

MAX_EPISODE_STEPS = 200
"""8 s: a 120-degree turn at the cruise speed takes about 3.5 s."""

GYM_IDS = {"turn-varied": "DiffDrive/Turn-v1", "turn-open": "DiffDrive/TurnOpen-v1",
           "turn-corner": "DiffDrive/TurnCorner-v1"}


def make_objective(*, finish_tolerance: float = 0.1, settle_rate: float = 0.2, turn_time: float = 0.5,
                   finish_bonus: float = 10.0, collision_penalty: float = 10.0,
                   terminate_on_collision: bool = True) -> TurnObjective:
    """The turn's objective with its settings (``TurnObjective``)."""
    return TurnObjective(finish_tolerance=finish_tolerance, settle_rate=settle_rate, turn_time=turn_time,
                         finish_bonus=finish_bonus, collision_penalty=collision_penalty,
                         terminate_on_collision=terminate_on_collision)


make_env, make_vector_env = env_makers(make_objective, "turn-varied")


def register_gym_ids() -> None:
    """Register every turn world's id (idempotent)."""
    register_ids(GYM_IDS, __name__, MAX_EPISODE_STEPS)
