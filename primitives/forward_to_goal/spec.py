"""The forward-to-goal primitive's spec and its registration."""

from __future__ import annotations

from envs import OBS_LAYOUT, OBS_SIZE, TIME_STEP
from envs.lidar import SENSOR as LIDAR_SENSOR
from primitives.forward_to_goal.controller import GoalSeekingController
from primitives.forward_to_goal.env import GYM_IDS, MAX_EPISODE_STEPS, make_env, make_vector_env
from primitives.forward_to_goal.objective import ForwardToGoalObjective
from primitives.forward_to_goal.presets import PRESETS, TRAINING
from primitives.outcome import REST_SPEED
from primitives.registry import register_primitive
from primitives.spec import Condition, PrimitiveSpec

GOAL_CONE = 0.8
"""rad: the goal must lie within this angle of the car's nose for the primitive to start (about 46°).

Until forward-to-goal@5 it was 0.35 rad; the tuned actors and the scripted controller arrive in 100% of
the episodes of continuous-path and boundary-free with start headings up to 1.0 rad off (20 each),
and in a 1.1 m corridor up to 0.8 rad off (the scripted controller in 95%)."""

SPEC = register_primitive(
    PrimitiveSpec(
        name="forward-to-goal",
        description="Drive forward along the task frame's +y to a goal ahead without touching a wall.",
        make_env=make_env,
        make_vector_env=make_vector_env,
        train_world="training",
        transfer_worlds=("dynamic-goal", "boundary-free", "continuous-path"),
        gym_ids=GYM_IDS,
        objective="thesis equations 1-5: (collision + closeness + linear velocity + angular velocity) / 5",
        obs_layout=OBS_LAYOUT,
        obs_size=OBS_SIZE,
        action_low=(-1.0, -1.0),
        action_high=(1.0, 1.0),
        action_names=("throttle", "steering"),
        frame="task frame: origin at the start of the step, +y toward the goal",
        control_rate_hz=1.0 / (4 * TIME_STEP),
        max_episode_steps=MAX_EPISODE_STEPS,
        success=(
            Condition("goal_distance", "<=", 0.5, "base within the goal radius"),
            Condition("speed", "<=", REST_SPEED, "at rest there (m/s); success needs it to stay in the radius"),
        ),
        termination=(Condition("collided", "==", 1.0, "touched a wall"),),
        initiation=(
            Condition("speed", "<=", 0.6, "trained from rest; starts at moderate speed at most (m/s)"),
            Condition("goal_bearing", "<=", GOAL_CONE, "goal ahead within the cone it was measured in (rad)"),
        ),
        presets=PRESETS,
        training=TRAINING,
        baseline=GoalSeekingController,
        measure=ForwardToGoalObjective,
        extra_worlds=("varied", "varied-blocked", "varied-blocked-35", "varied-blocked-cone", "blocked-close",
                      "varied-blocked-close", "varied-blocked-wide", "varied-blocked-rolling",
                      "varied-blocked-junction", "open-ground", "varied-blocked-open",
                      "varied-junction-open"),
        sensor=LIDAR_SENSOR,
    )
)

__all__ = ["GOAL_CONE", "SPEC"]
