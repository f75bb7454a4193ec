"""The reverse primitive: back out a commanded distance, keeping the heading, and stop."""

from primitives.reverse.controller import ReverseController
from primitives.reverse.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, register_gym_ids
from primitives.reverse.objective import ReverseObjective
from primitives.reverse.spec import SPEC

register_gym_ids()

__all__ = [
    "GYM_IDS", "MAX_EPISODE_STEPS", "SPEC", "ReverseController", "ReverseObjective", "make_env", "register_gym_ids",
]
