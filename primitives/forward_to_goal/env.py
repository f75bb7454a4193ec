"""The forward-to-goal worlds as gymnasium ids: the simulator with this primitive's objective."""

from __future__ import annotations

from primitives.env_factory import env_makers
from primitives.env_factory import register_gym_ids as register_ids
from primitives.forward_to_goal.objective import ANGULAR_THRESHOLD, ArriveObjective, ForwardToGoalObjective

MAX_EPISODE_STEPS = 400
"""Episodes are truncated at 400 steps, as in the thesis's tests."""

REWARDS = ("thesis", "arrive")
"""The objectives ``make_env(reward=...)`` knows: the thesis's equations 1-5, or ``ArriveObjective``."""

GYM_IDS: dict[str, str] = {
    "training": "DiffDrive/ForwardToGoal-v1",
    "dynamic-goal": "DiffDrive/DynamicGoal-v1",
    "boundary-free": "DiffDrive/BoundaryFree-v1",
    "continuous-path": "DiffDrive/ContinuousPath-v1",
}
"""World name -> gymnasium id."""


def make_objective(
    *,
    terminate_on_collision: bool = True,
    terminate_on_goal: bool = False,
    angular_threshold: float = ANGULAR_THRESHOLD,
    reward: str = "thesis",
    arrival_bonus: float = 1.0,
    arrival_precision: float = 1.0,
    approach_time: float = 0.6,
    effort_weight: float = 0.0,
    steering_cost: float = 0.0,
    yaw_rate_scale: float = 1.0,
    tilt_rate_scale: float = 0.0,
    collision_penalty: float = 0.0,
    stop_clearance: float = 0.0,
    wall_approach_time: float | None = None,
    approach_deceleration: float | None = None,
    wall_creep_charge: float = 0.0,
    speed_tolerance: float = 0.0,
    angular_term: str = "yaw-ramp",
    goal_radius: float = 0.5,
) -> ForwardToGoalObjective | ArriveObjective:
    """The forward-to-goal objective ``reward`` names, with its settings.

    ``"thesis"``: equations 1-5 (``ForwardToGoalObjective``). ``"arrive"``: ``ArriveObjective``, the tuned
    preset's, with its ``arrival_bonus``, ``arrival_precision``, ``approach_time``, ``effort_weight``,
    ``steering_cost``, ``yaw_rate_scale``, ``tilt_rate_scale``, ``collision_penalty``, ``stop_clearance``,
    ``wall_approach_time``, ``approach_deceleration``, ``wall_creep_charge``, ``speed_tolerance`` and
    ``angular_term``, whose ``"thesis"`` uses ``angular_threshold`` as equation 4 does; it never ends an episode
    at the goal.
    """
    if reward == "thesis":
        return ForwardToGoalObjective(terminate_on_collision, terminate_on_goal, angular_threshold)
    if reward == "arrive":
        return ArriveObjective(
            terminate_on_collision, arrival_bonus, arrival_precision, approach_time, effort_weight=effort_weight,
            steering_cost=steering_cost, yaw_rate_scale=yaw_rate_scale, tilt_rate_scale=tilt_rate_scale,
            goal_radius=goal_radius, collision_penalty=collision_penalty, stop_clearance=stop_clearance,
            wall_approach_time=wall_approach_time, approach_deceleration=approach_deceleration,
            wall_creep_charge=wall_creep_charge,
            speed_tolerance=speed_tolerance, angular_term=angular_term, angular_threshold=angular_threshold,
        )
    raise ValueError(f"unknown forward-to-goal reward {reward!r}; expected one of {', '.join(REWARDS)}")


def register_gym_ids() -> None:
    """Register every world's id (idempotent)."""
    register_ids(GYM_IDS, __name__, MAX_EPISODE_STEPS)


make_env, make_vector_env = env_makers(make_objective, "training")
make_env.__doc__ = """A forward-to-goal ``DiffDriveEnv`` in ``world`` (a name, ``World`` or distribution).

No time limit; ``kwargs`` are ``make_objective``'s (the reward and its settings) and ``DiffDriveEnv``'s."""
make_vector_env.__doc__ = """``num_envs`` cars of ``make_env(world, **kwargs)`` in one PyBullet world.

``kwargs`` may also hold ``max_episode_steps`` (default 400) and ``autoreset_mode``; this is the ids'
``vector_entry_point``: ``gymnasium.make_vec("DiffDrive/ForwardToGoal-v1", num_envs=16,
vectorization_mode="vector_entry_point")``."""
