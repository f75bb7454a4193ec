"""A primitive's env makers from its objective: the simulator's env and its vectorised world, arguments checked."""

from __future__ import annotations

import inspect
from collections.abc import Callable

import gymnasium as gym

from envs import DiffDriveEnv, DiffDriveVectorEnv, Objective


def env_makers(make_objective: Callable[..., Objective], default_world: str):
    """``(make_env, make_vector_env)`` for a primitive whose objective ``make_objective(**settings)`` builds.

    Both take the objective's keyword arguments beside the env's and refuse an unknown one, listing
    every known name. ``make_objective`` gets the env's ``goal_radius`` when it has that parameter.
    """

    def make_env(world=default_world, **kwargs) -> DiffDriveEnv:
        """A ``DiffDriveEnv`` in ``world`` (a name, ``World`` or distribution) with this objective, no time limit."""
        objective_kwargs, env_kwargs = split_env_kwargs(make_objective, kwargs, DiffDriveEnv)
        return DiffDriveEnv(world, _objective(make_objective, objective_kwargs, env_kwargs), **env_kwargs)

    def make_vector_env(num_envs: int, world=default_world, **kwargs) -> DiffDriveVectorEnv:
        """``num_envs`` cars of ``make_env(world, **kwargs)`` in one PyBullet world (``envs.DiffDriveVectorEnv``)."""
        objective_kwargs, env_kwargs = split_env_kwargs(make_objective, kwargs, DiffDriveVectorEnv)
        return DiffDriveVectorEnv(num_envs, world, _objective(make_objective, objective_kwargs, env_kwargs),
                                  **env_kwargs)

    return make_env, make_vector_env


def _objective(make_objective, objective_kwargs: dict, env_kwargs: dict) -> Objective:
    if "goal_radius" in inspect.signature(make_objective).parameters:
        objective_kwargs = {**objective_kwargs, "goal_radius": env_kwargs.get("goal_radius", 0.5)}
    return make_objective(**objective_kwargs)


def split_env_kwargs(make_objective, kwargs: dict, env_class: type) -> tuple[dict, dict]:
    """``kwargs`` as (``make_objective``'s, ``env_class``'s); an unknown name raises, listing every known one."""
    own = [name for name in inspect.signature(make_objective).parameters if name != "goal_radius"]
    known = [name for name in inspect.signature(env_class).parameters if name not in ("num_envs", "world", "objective")]
    unknown = sorted(set(kwargs) - set(own) - set(known))
    if unknown:
        raise ValueError(f"unknown env argument(s) {unknown}; known: {', '.join(own + known)}")
    return {k: v for k, v in kwargs.items() if k in own}, {k: v for k, v in kwargs.items() if k not in own}


def register_gym_ids(gym_ids: dict[str, str], module: str, max_episode_steps: int) -> None:
    """Register each world's id with ``module``'s ``make_env`` and ``make_vector_env`` (idempotent)."""
    for world, env_id in gym_ids.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point=f"{module}:make_env",
                vector_entry_point=f"{module}:make_vector_env",
                kwargs={"world": world},
                max_episode_steps=max_episode_steps,
            )


__all__ = ["env_makers", "register_gym_ids", "split_env_kwargs"]
