"""The many-car training world, stepped in this process or in a child process while the updates run.

As ``primitives.learners.env_worker`` does for one car: ``step_async`` starts a step of every car,
the loop runs its updates, ``step_wait`` collects it. ``LocalFleet`` steps inside ``step_wait``;
``SubprocessFleet`` hands the actions to a child process at once, so the physics runs on another core
during the updates. Both give the same transitions.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding

from primitives.learners.config import RunConfig
from primitives.learners.env_worker import ChildWorker
from primitives.registry import get_spec

FleetStep = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""``(obs, rewards, terminated, truncated, goal_reached, collided)``, each over the cars."""


class LocalFleet:
    """The run's ``num_envs`` cars in one ``DiffDriveVectorEnv`` in this process (resets by the loop)."""

    def __init__(self, config: RunConfig) -> None:
        self.env = get_spec(config.primitive).make_vector(
            config.hyperparameters.num_envs, config.world, config.max_episode_steps, autoreset_mode="Disabled",
            **config.env_kwargs)
        self._actions: np.ndarray | None = None

    def reset(self, cars: np.ndarray, seeds: list[int] | None = None,
              states: dict[int, dict[str, Any]] | None = None) -> tuple[np.ndarray, dict[int, dict[str, Any]]]:
        """Start new episodes for the ``cars`` mask; every car's observation and the masked cars' start states.

        Car k's episode is drawn from a generator seeded with ``seeds[k]``, or set to ``states[k]``, or (neither)
        where its generator stands; the second value holds those generator states, before the draw.
        """
        rngs = self.env.rngs
        for k in np.flatnonzero(cars):
            if seeds is not None:
                rngs[k], _ = seeding.np_random(seeds[k])
            elif states is not None:
                rngs[k].bit_generator.state = states[int(k)]
        starts = {int(k): rngs[k].bit_generator.state for k in np.flatnonzero(cars)}
        obs, _ = self.env.reset(options={"reset_mask": cars})
        return obs, starts

    def step_async(self, actions: np.ndarray) -> None:
        """Begin a step of every car."""
        self._actions = actions

    def step_wait(self) -> FleetStep:
        """Finish the step begun by ``step_async``."""
        obs, rewards, terminated, truncated, info = self.env.step(self._actions)
        return obs, rewards, terminated, truncated, info["goal_reached"], info["collided"]

    def rng_states(self) -> list[dict[str, Any]]:
        """Every car's generator state."""
        return [rng.bit_generator.state for rng in self.env.rngs]

    def set_rng_states(self, states: list[dict[str, Any]]) -> None:
        """Put back ``rng_states``'s."""
        for rng, state in zip(self.env.rngs, states, strict=True):
            rng.bit_generator.state = state

    def close(self) -> None:
        """Release the world."""
        self.env.close()


class SubprocessFleet(ChildWorker):
    """The run's cars in a forked child process (it builds its own world; it runs no torch)."""

    def __init__(self, config: RunConfig) -> None:
        super().__init__(LocalFleet, config)

    def reset(self, cars: np.ndarray, seeds: list[int] | None = None,
              states: dict[int, dict[str, Any]] | None = None) -> tuple[np.ndarray, dict[int, dict[str, Any]]]:
        """``LocalFleet.reset``, in the child."""
        return self._call("reset", cars, seeds, states)

    def rng_states(self) -> list[dict[str, Any]]:
        """Every car's generator state."""
        return self._call("rng_states")

    def set_rng_states(self, states: list[dict[str, Any]]) -> None:
        """Put back ``rng_states``'s."""
        self._call("set_rng_states", states)
