"""The turn primitive's spec and its registration."""

from __future__ import annotations

from envs.world_distribution import register_world_distribution
from primitives.maneuver_presets import maneuver_presets, maneuver_training
from primitives.registry import register_primitive
from primitives.spec import Condition, GoalParameter, PrimitiveSpec, racecar_fields
from primitives.turn.controller import TurnController
from primitives.turn.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, make_objective, make_vector_env
from primitives.turn.worlds import WORLDS

for _world in WORLDS:
    register_world_distribution(_world)

SPEC = register_primitive(
    PrimitiveSpec(
        **racecar_fields(),
        name="turn",
        description="Drive an arc that changes the heading by a commanded angle (30-120 degrees), then go straight.",
        make_env=make_env,
        make_vector_env=make_vector_env,
        train_world="turn-varied",
        transfer_worlds=("turn-open", "turn-corner"),
        gym_ids=GYM_IDS,
        objective="TurnObjective: heading, turn-rate and speed costs, a bonus on finishing; the episode ends there",
        frame="task frame: origin at the start of the step, +y along the car's nose there",
        max_episode_steps=MAX_EPISODE_STEPS,
        success=(
            Condition("heading_error", "<=", 0.1, "nose within 0.1 rad of the commanded heading"),
            Condition("yaw_rate", "<=", 0.2, "no longer turning (rad/s): it leaves the arc straight"),
        ),
        termination=(Condition("collided", "==", 1.0, "touched a wall"),),
        initiation=(Condition("speed", "<=", 0.6, "trained from rest and rolling up to 0.5 m/s"),),
        presets=maneuver_presets("maneuver-heading"),
        training=maneuver_training("turn-varied"),
        baseline=TurnController,
        measure=make_objective,
        goal=GoalParameter("heading", "turn", "deg", 30.0, 120.0, signed=True, scale=3.141592653589793 / 180.0,
                           description="heading change, positive turns left"),
        finish_speed=(0.2, 0.6),
    )
)

__all__ = ["SPEC"]
