"""The turn primitive: change heading by a commanded angle along an arc and leave it straight."""

from primitives.turn.controller import TurnController
from primitives.turn.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, register_gym_ids
from primitives.turn.objective import TurnObjective
from primitives.turn.spec import SPEC

register_gym_ids()

__all__ = [
    "GYM_IDS", "MAX_EPISODE_STEPS", "SPEC", "TurnController", "TurnObjective", "make_env", "register_gym_ids",
]
