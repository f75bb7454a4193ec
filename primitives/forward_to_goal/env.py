"""The forward-to-goal worlds as gymnasium ids: the simulator with this primitive's objective."""

from __future__ import annotations

import gymnasium as gym

from envs import DiffDriveEnv, World
from primitives.forward_to_goal.objective import ANGULAR_THRESHOLD, ForwardToGoalObjective

MAX_EPISODE_STEPS = 400
"""Episodes are truncated at 400 steps, as in the thesis's tests."""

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
    **env_kwargs,
) -> DiffDriveEnv:
    """A ``DiffDriveEnv`` in ``world`` rewarded by the forward-to-goal objective (no time limit)."""
    objective = ForwardToGoalObjective(terminate_on_collision, terminate_on_goal, angular_threshold)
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
