"""The forward-to-goal worlds as gymnasium ids: the simulator with this primitive's objective."""

from __future__ import annotations

import inspect

import gymnasium as gym

from envs import DiffDriveEnv, World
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


def make_env(
    world: str | World = "training",
    *,
    terminate_on_collision: bool = True,
    terminate_on_goal: bool = False,
    angular_threshold: float = ANGULAR_THRESHOLD,
    reward: str = "thesis",
    arrival_bonus: float = 1.0,
    arrival_precision: float = 1.0,
    effort_weight: float = 0.0,
    yaw_rate_scale: float = 1.0,
    tilt_rate_scale: float = 0.0,
    collision_penalty: float = 0.0,
    stop_clearance: float = 0.0,
    angular_term: str = "yaw-ramp",
    **env_kwargs,
) -> DiffDriveEnv:
    """A ``DiffDriveEnv`` in ``world`` (a name, ``World`` or ``WorldDistribution``), no time limit.

    ``reward`` picks the objective: ``"thesis"`` (equations 1-5, ``ForwardToGoalObjective``) or
    ``"arrive"`` (``ArriveObjective``, the tuned preset's, with its ``arrival_bonus``,
    ``arrival_precision``, ``effort_weight``, ``yaw_rate_scale``, ``tilt_rate_scale``,
    ``collision_penalty``, ``stop_clearance`` and ``angular_term``, whose ``"thesis"`` uses
    ``angular_threshold`` as equation 4 does; it never ends an episode at the goal).
    """
    known = [name for name in inspect.signature(DiffDriveEnv).parameters if name not in ("world", "objective")]
    unknown = sorted(set(env_kwargs) - set(known))
    if unknown:
        own = [name for name in inspect.signature(make_env).parameters if name not in ("world", "env_kwargs")]
        raise ValueError(f"unknown env argument(s) {unknown}; known: {', '.join(own + known)}")
    if reward == "thesis":
        objective = ForwardToGoalObjective(terminate_on_collision, terminate_on_goal, angular_threshold)
    elif reward == "arrive":
        objective = ArriveObjective(
            terminate_on_collision, arrival_bonus, arrival_precision, effort_weight=effort_weight,
            yaw_rate_scale=yaw_rate_scale, tilt_rate_scale=tilt_rate_scale,
            goal_radius=env_kwargs.get("goal_radius", 0.5), collision_penalty=collision_penalty,
            stop_clearance=stop_clearance, angular_term=angular_term, angular_threshold=angular_threshold,
        )
    else:
        raise ValueError(f"unknown forward-to-goal reward {reward!r}; expected one of {', '.join(REWARDS)}")
    return DiffDriveEnv(world, objective, **env_kwargs)


def register_gym_ids() -> None:
    """Register every world's id (idempotent)."""
    for world, env_id in GYM_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="primitives.forward_to_goal.env:make_env",
                kwargs={"world": world},
                max_episode_steps=MAX_EPISODE_STEPS,
            )
