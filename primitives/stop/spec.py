"""The stop primitive's spec and its registration."""

from __future__ import annotations

from envs.world_distribution import register_world_distribution
from primitives.maneuver_presets import maneuver_presets, maneuver_training
from primitives.outcome import REST_SPEED
from primitives.registry import register_primitive
from primitives.spec import Condition, GoalParameter, PrimitiveSpec, racecar_fields
from primitives.stop.controller import StopController
from primitives.stop.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, make_objective, make_vector_env
from primitives.stop.worlds import WORLDS

for _world in WORLDS:
    register_world_distribution(_world)

SPEC = register_primitive(
    PrimitiveSpec(
        **racecar_fields(),
        name="stop",
        description="Come to rest from speed (up to 1 m/s), straight, within a commanded distance (0.4-1.5 m).",
        make_env=make_env,
        make_vector_env=make_vector_env,
        train_world="stop-varied",
        transfer_worlds=("stop-open", "stop-low-grip"),
        gym_ids=GYM_IDS,
        objective="StopObjective: speed, overrun and yaw-rate costs, a bonus at rest before the limit; the episode "
        "ends there",
        frame="task frame: origin at the start of the step, +y along the car's nose there",
        max_episode_steps=MAX_EPISODE_STEPS,
        success=(
            Condition("overrun", "<=", 0.05, "no more than 0.05 m past the commanded distance"),
            Condition("speed", "<=", REST_SPEED, "at rest (m/s)"),
        ),
        termination=(Condition("collided", "==", 1.0, "touched a wall"),),
        initiation=(),
        presets=maneuver_presets("maneuver-distance", 20_000),
        training=maneuver_training("stop-varied"),
        baseline=StopController,
        measure=make_objective,
        goal=GoalParameter("within", "stop", "m", 0.4, 1.5, description="metres ahead to be at rest within"),
        finish_speed=(0.0, REST_SPEED),
    )
)

__all__ = ["SPEC"]
