"""The reverse primitive's spec and its registration."""

from __future__ import annotations

from envs.world_distribution import register_world_distribution
from primitives.maneuver_presets import maneuver_presets, maneuver_training
from primitives.outcome import REST_SPEED
from primitives.registry import register_primitive
from primitives.reverse.controller import ReverseController
from primitives.reverse.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, make_objective, make_vector_env
from primitives.reverse.worlds import WORLDS
from primitives.spec import Condition, GoalParameter, PrimitiveSpec, racecar_fields

for _world in WORLDS:
    register_world_distribution(_world)

SPEC = register_primitive(
    PrimitiveSpec(
        **racecar_fields(),
        name="reverse",
        description="Back out a commanded distance (0.5-3 m) without turning round, and stop there.",
        make_env=make_env,
        make_vector_env=make_vector_env,
        train_world="reverse-varied",
        transfer_worlds=("reverse-open", "reverse-dead-end"),
        gym_ids=GYM_IDS,
        objective="ReverseObjective: distance, velocity and heading costs, a bonus at rest on the goal; the episode "
        "ends there",
        frame="task frame: origin at the start of the step, +y toward the goal behind the car (nose along -y)",
        max_episode_steps=MAX_EPISODE_STEPS,
        success=(
            Condition("goal_distance", "<=", 0.3, "base within 0.3 m of the goal"),
            Condition("speed", "<=", REST_SPEED, "at rest there (m/s)"),
        ),
        termination=(Condition("collided", "==", 1.0, "touched a wall"),),
        initiation=(Condition("speed", "<=", 0.1, "trained from rest: it cannot back while rolling forward"),),
        presets=maneuver_presets("maneuver-distance"),
        training=maneuver_training("reverse-varied"),
        baseline=ReverseController,
        measure=make_objective,
        goal=GoalParameter("distance", "reverse", "m", 0.5, 3.0, description="metres to back out"),
        finish_speed=(0.0, REST_SPEED),
    )
)

__all__ = ["SPEC"]
