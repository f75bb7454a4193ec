"""The forward-to-goal primitive: drive along +y to a goal ahead (the thesis's primitive)."""

from primitives.forward_to_goal.clearance_features import (
    GoalClearanceEncoder,
    GoalLineClearanceEncoder,
    NearClearanceEncoder,
)
from primitives.forward_to_goal.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, register_gym_ids
from primitives.forward_to_goal.features import (
    DropoutProofEncoder,
    GoalBearingEncoder,
    GoalBearingFadeEncoder,
    GoalFrameEncoder,
    SteadyGoalBearingEncoder,
)
from primitives.forward_to_goal.objective import ForwardToGoalObjective
from primitives.forward_to_goal.shield import FrontClearanceShield
from primitives.forward_to_goal.spec import SPEC
from primitives.learners.encoders import register_encoder
from primitives.learners.shields import register_shield

register_gym_ids()
register_encoder("goal-frame", GoalFrameEncoder)
register_encoder("goal-bearing", GoalBearingEncoder)
register_encoder("goal-bearing-fade", GoalBearingFadeEncoder)
register_encoder("goal-bearing-steady", SteadyGoalBearingEncoder)
register_encoder("goal-bearing-dropout-proof", DropoutProofEncoder)
register_encoder("goal-clearance", GoalClearanceEncoder)
register_encoder("goal-clearance-near", NearClearanceEncoder)
register_encoder("goal-clearance-line", GoalLineClearanceEncoder)
register_shield("front-clearance", FrontClearanceShield)

__all__ = [
    "GYM_IDS",
    "MAX_EPISODE_STEPS",
    "SPEC",
    "DropoutProofEncoder",
    "ForwardToGoalObjective",
    "FrontClearanceShield",
    "GoalBearingEncoder",
    "GoalBearingFadeEncoder",
    "GoalClearanceEncoder",
    "GoalFrameEncoder",
    "GoalLineClearanceEncoder",
    "NearClearanceEncoder",
    "SteadyGoalBearingEncoder",
    "make_env",
    "register_gym_ids",
]
