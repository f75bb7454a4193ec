"""The stop primitive: come to rest from speed, straight, within a commanded distance."""

from primitives.stop.controller import StopController
from primitives.stop.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, register_gym_ids
from primitives.stop.objective import StopObjective
from primitives.stop.spec import SPEC

register_gym_ids()

__all__ = [
    "GYM_IDS", "MAX_EPISODE_STEPS", "SPEC", "StopController", "StopObjective", "make_env", "register_gym_ids",
]
