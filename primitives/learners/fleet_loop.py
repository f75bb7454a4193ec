"""The off-policy loop with many cars collecting at once: one vectorised world, a ratio of updates to steps.

``FleetTrainer`` is ``OffPolicyTrainer`` (same warm-up, noise, prior data, evaluation, best actor,
metrics and run directory) with ``num_envs`` cars of ``envs.DiffDriveVectorEnv`` collecting. Each
loop iteration:

1. act for every car (the warm-up policy while fewer than ``learning_starts`` car-steps are stored,
   then the actor, one batched forward pass), each car with its own exploration noise process;
2. once ``learning_starts`` car-steps are stored, ``num_envs x updates_per_step`` updates (the
   fraction carried to the next iteration), each on a batch sampled before this step's transitions;
3. step every car and store its transition; reset the cars whose episodes ended.

``step`` counts car-steps, so ``total_steps``, ``learning_starts`` and ``eval_every`` mean what they
mean for one car; a run ends at the first iteration that reaches ``total_steps`` (up to
``num_envs - 1`` steps past it).

Exact resume without episode boundaries: cars rarely all finish at once, so checkpoints are taken
mid-episode. An episode in the vectorised world depends only on its car's generator state at the
episode's start and its actions, whatever the car did before and whatever the other cars do
(``tests/envs/test_vector_env.py``), so a checkpoint stores each car's start state and actions so far,
and a resumed run replays them (each car's replay ending on the same step) and checks that every car's
observation is the one checkpointed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from primitives.learners.config import RunConfig
from primitives.learners.fleet_worker import LocalFleet, SubprocessFleet
from primitives.learners.loop import OffPolicyTrainer, _EpisodeTally, _loss_values
from primitives.learners.noise import CorrelatedGaussianNoise


def needs_fleet(config: RunConfig) -> bool:
    """Whether ``config`` runs on ``FleetTrainer`` (more than one car, or updates per step other than 1)."""
    hp = config.hyperparameters
    return hp.num_envs > 1 or hp.updates_per_step != 1.0


class FleetTrainer(OffPolicyTrainer):
    """``OffPolicyTrainer`` with ``num_envs`` cars of one ``DiffDriveVectorEnv`` (see the module docstring).

    With ``async_env`` the cars step in a child process while the updates run (``SubprocessFleet``).
    """

    replays_episodes = True

    def __init__(self, config: RunConfig, run_dir: str | Path, *, async_env: bool = False) -> None:
        super().__init__(config, run_dir, async_env=async_env)
        hp, n = self.hp, config.hyperparameters.num_envs
        self.num_envs = n
        self.noises = [CorrelatedGaussianNoise(hp.exploration_noise, hp.noise_theta, self.action_dim, self.rng)
                       for _ in range(n)]
        self.update_credit = 0.0
        """Updates owed but not yet run (``updates_per_step`` x car-steps, less those run)."""
        self._tallies = [_EpisodeTally() for _ in range(n)]
        self._car_obs: list[list[np.ndarray]] = [[] for _ in range(n)]
        self._car_actions: list[list[np.ndarray]] = [[] for _ in range(n)]
        self._car_starts: dict[int, dict[str, Any]] = {}
        self._next_eval = hp.eval_every

    def _build_env(self, config: RunConfig, async_env: bool) -> LocalFleet | SubprocessFleet:
        return SubprocessFleet(config) if async_env else LocalFleet(config)

    # -- the loop ------------------------------------------------------------------------------
    def _evaluation_due(self) -> bool:
        if self.step < self._next_eval:
            return False
        self._next_eval = (self.step // self.hp.eval_every + 1) * self.hp.eval_every
        return True

    def _checkpoint_allowed(self) -> bool:
        return True

    def _train_step(self) -> None:
        hp, n = self.hp, self.num_envs
        if self._obs is None:
            seeds = None if self.seeded else [hp.seed + k for k in range(n)]
            self._obs = self._start_episodes(np.ones(n, dtype=bool), seeds)
            self.seeded = True
        obs = self._obs
        for k in range(n):
            self._car_obs[k].append(obs[k])
        actions = self._act_all(obs)
        shielded = self._shield(obs, actions)
        self.env.step_async(shielded)
        losses = None
        if self.step >= hp.learning_starts:
            self.update_credit += n * hp.updates_per_step
            while self.update_credit >= 1.0:
                losses = self._update()
                self.update_credit -= 1.0
        next_obs, rewards, terminated, truncated, reached, collided = self.env.step_wait()
        loss_values = _loss_values(losses)
        for k in range(n):
            self.buffer.add(obs[k], actions[k], float(rewards[k]), next_obs[k], bool(terminated[k]), bool(truncated[k]))
            self.step += 1
            self.metrics.log("steps", self.step, self.episode, float(rewards[k]), *loss_values)
            self._car_actions[k].append(shielded[k])
            self._tallies[k].add(float(rewards[k]), bool(reached[k]), bool(collided[k]))
        done = terminated | truncated
        for k in np.flatnonzero(done):
            self._end_episode(self._tallies[k], self._car_obs[k], bool(terminated[k]), bool(truncated[k]))
        if done.any():
            next_obs[done] = self._start_episodes(done)[done]
        self._obs = next_obs

    def _act_all(self, obs: np.ndarray) -> np.ndarray:
        if self.step < self.hp.learning_starts:
            if self.baseline is None:
                return self.rng.uniform(-1.0, 1.0, (self.num_envs, self.action_dim)).astype(np.float32)
            actions = np.asarray(self.baseline.act(obs), dtype=np.float64)
        else:
            with torch.no_grad():
                actions = self.algorithm.actor.unshielded(torch.from_numpy(obs)).numpy().astype(np.float64)
        noise = np.stack([noise() for noise in self.noises])
        return np.clip(actions + noise, -1.0, 1.0).astype(np.float32)

    def _start_episodes(self, cars: np.ndarray, seeds: list[int] | None = None,
                        states: dict[int, dict[str, Any]] | None = None) -> np.ndarray:
        """Reset ``cars`` (a mask), remembering each one's generator state at its episode's start."""
        obs, starts = self.env.reset(cars, seeds, states)
        self._car_starts.update(starts)
        for k in np.flatnonzero(cars):
            self._tallies[k], self._car_obs[k], self._car_actions[k] = _EpisodeTally(), [], []
            self.noises[k].reset()
        return obs

    # -- checkpoints ---------------------------------------------------------------------------
    def _env_rng_state(self) -> list[dict[str, Any]]:
        return self.env.rng_states()

    def _set_env_rng_state(self, state: list[dict[str, Any]]) -> None:
        self.env.set_rng_states(state)

    def _extra_loop_state(self) -> dict[str, Any]:
        def actions(k: int) -> torch.Tensor:
            return torch.from_numpy(np.asarray(self._car_actions[k], dtype=np.float32).reshape(-1, self.action_dim))

        cars = [{"start": self._car_starts.get(k), "actions": actions(k), "noise": self.noises[k]._value.tolist(),
                 "tally": vars(self._tallies[k]).copy(),
                 "obs": None if self._obs is None else torch.from_numpy(self._obs[k].copy())}
                for k in range(self.num_envs)]
        return {"fleet": {"update_credit": self.update_credit, "next_eval": self._next_eval, "cars": cars}}

    def _restore(self, blob: dict[str, Any]) -> None:
        super()._restore(blob)
        fleet = blob["loop"]["fleet"]
        self.update_credit, self._next_eval = float(fleet["update_credit"]), int(fleet["next_eval"])
        cars = fleet["cars"]
        if cars[0]["obs"] is None:
            self._obs = None
            return
        self._obs = self._replay(cars)
        self.rng.bit_generator.state = blob["rng"]["streams"]["loop"]  # the replay's resets drew noise from it
        for k, car in enumerate(cars):  # after the replay, whose resets restarted them
            self.noises[k]._value = np.asarray(car["noise"], dtype=np.float64)
            self._tallies[k] = _EpisodeTally(**car["tally"])

    def _replay(self, cars: list[dict[str, Any]]) -> np.ndarray:
        """Replay every car's episode in progress from its start state and actions; their current observations."""
        lengths = [len(car["actions"]) for car in cars]
        longest = max(lengths)
        first = [longest - length for length in lengths]  # the replays end together, on the checkpoint's step
        obs = None
        for i in range(longest + 1):
            starting = np.array([f == i for f in first])
            if starting.any():
                fresh = self._start_episodes(starting, states={k: cars[k]["start"] for k in np.flatnonzero(starting)})
                obs = fresh if obs is None else np.where(starting[:, None], fresh, obs)
            if i == longest:
                break
            moving = np.array([i >= f for f in first])
            actions = np.zeros((self.num_envs, self.action_dim), dtype=np.float32)
            for k in np.flatnonzero(moving):
                actions[k] = cars[k]["actions"][i - first[k]].numpy()
                self._car_obs[k].append(obs[k].copy())
                self._car_actions[k].append(actions[k])
            self.env.step_async(actions)
            stepped = self.env.step_wait()[0]
            obs = np.where(moving[:, None], stepped, obs)
        for k, car in enumerate(cars):
            expected = car["obs"].numpy()
            if not np.array_equal(obs[k], expected):
                raise ValueError(f"resuming: car {k}'s replayed episode does not end where the checkpoint's did "
                                 f"(max difference {np.abs(obs[k] - expected).max():.3g}); the simulator or the "
                                 "env changed since the run was checkpointed")
        return obs
