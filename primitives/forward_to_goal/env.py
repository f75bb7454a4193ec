"""The forward-to-goal worlds as gymnasium ids: the simulator with this primitive's objective."""

from __future__ import annotations

import inspect

import gymnasium as gym

from envs import DiffDriveEnv, DiffDriveVectorEnv, World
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


def make_env(world: str | World = "training", **kwargs) -> DiffDriveEnv:
    """A ``DiffDriveEnv`` in ``world`` (a name, ``World`` or ``WorldDistribution``), no time limit.

    ``kwargs`` are ``make_objective``'s (the reward and its settings) and ``DiffDriveEnv``'s.
    """
    objective_kwargs, env_kwargs = _split(kwargs, DiffDriveEnv)
    return DiffDriveEnv(world, make_objective(**objective_kwargs, goal_radius=env_kwargs.get("goal_radius", 0.5)),
                        **env_kwargs)


def make_vector_env(num_envs: int, world: str | World = "training", **kwargs) -> DiffDriveVectorEnv:
    """``num_envs`` cars of ``make_env(world, **kwargs)`` in one PyBullet world (``envs.DiffDriveVectorEnv``).

    ``kwargs`` may also hold ``max_episode_steps`` (default 400) and ``autoreset_mode``; this is the ids'
    ``vector_entry_point``: ``gymnasium.make_vec("DiffDrive/ForwardToGoal-v1", num_envs=16,
    vectorization_mode="vector_entry_point")``.
    """
    objective_kwargs, env_kwargs = _split(kwargs, DiffDriveVectorEnv)
    objective = make_objective(**objective_kwargs, goal_radius=env_kwargs.get("goal_radius", 0.5))
    return DiffDriveVectorEnv(num_envs, world, objective, **env_kwargs)


def make_objective(
    *,
    terminate_on_collision: bool = True,
    terminate_on_goal: bool = False,
    angular_threshold: float = ANGULAR_THRESHOLD,
    reward: str = "thesis",
    arrival_bonus: float = 1.0,
    arrival_precision: float = 1.0,
    effort_weight: float = 0.0,
    steering_cost: float = 0.0,
    yaw_rate_scale: float = 1.0,
    tilt_rate_scale: float = 0.0,
    collision_penalty: float = 0.0,
    stop_clearance: float = 0.0,
    angular_term: str = "yaw-ramp",
    goal_radius: float = 0.5,
) -> ForwardToGoalObjective | ArriveObjective:
    """The forward-to-goal objective ``reward`` names, with its settings.

    ``"thesis"``: equations 1-5 (``ForwardToGoalObjective``). ``"arrive"``: ``ArriveObjective``, the tuned
    preset's, with its ``arrival_bonus``, ``arrival_precision``, ``effort_weight``, ``steering_cost``,
    ``yaw_rate_scale``, ``tilt_rate_scale``, ``collision_penalty``, ``stop_clearance`` and ``angular_term``,
    whose ``"thesis"`` uses ``angular_threshold`` as equation 4 does; it never ends an episode at the goal.
    """
    if reward == "thesis":
        return ForwardToGoalObjective(terminate_on_collision, terminate_on_goal, angular_threshold)
    if reward == "arrive":
        return ArriveObjective(
            terminate_on_collision, arrival_bonus, arrival_precision, effort_weight=effort_weight,
            steering_cost=steering_cost, yaw_rate_scale=yaw_rate_scale, tilt_rate_scale=tilt_rate_scale,
            goal_radius=goal_radius, collision_penalty=collision_penalty, stop_clearance=stop_clearance,
            angular_term=angular_term, angular_threshold=angular_threshold,
        )
    raise ValueError(f"unknown forward-to-goal reward {reward!r}; expected one of {', '.join(REWARDS)}")


def _split(kwargs: dict, env_class: type) -> tuple[dict, dict]:
    """``kwargs`` as (``make_objective``'s, ``env_class``'s); an unknown name raises, listing every known one."""
    own = [name for name in inspect.signature(make_objective).parameters if name != "goal_radius"]
    known = [name for name in inspect.signature(env_class).parameters if name not in ("num_envs", "world", "objective")]
    unknown = sorted(set(kwargs) - set(own) - set(known))
    if unknown:
        raise ValueError(f"unknown env argument(s) {unknown}; known: {', '.join(own + known)}")
    return {k: v for k, v in kwargs.items() if k in own}, {k: v for k, v in kwargs.items() if k not in own}


def register_gym_ids() -> None:
    """Register every world's id (idempotent)."""
    for world, env_id in GYM_IDS.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="primitives.forward_to_goal.env:make_env",
                vector_entry_point="primitives.forward_to_goal.env:make_vector_env",
                kwargs={"world": world},
                max_episode_steps=MAX_EPISODE_STEPS,
            )
