"""The forward-to-goal primitive: drive along +y to a goal ahead (the thesis's primitive)."""

from primitives.forward_to_goal.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, register_gym_ids
from primitives.forward_to_goal.objective import ForwardToGoalObjective
from primitives.forward_to_goal.spec import SPEC

register_gym_ids()

__all__ = ["GYM_IDS", "MAX_EPISODE_STEPS", "SPEC", "ForwardToGoalObjective", "make_env", "register_gym_ids"]
