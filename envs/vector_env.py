"""Many racecars, one PyBullet world: the thesis's env as a gymnasium ``VectorEnv``."""

from __future__ import annotations

import math

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs.episode import EpisodeStart, draw_episode, episode_source
from envs.fleet import Fleet
from envs.frame import FrameBatch, TaskFrame
from envs.layout import ACTION_SIZE, OBS_LAYOUT, OBS_SIZE
from envs.objective import Objective, Situation
from envs.racecar import TOP_SPEED, friction_range
from envs.spaces import action_space, observation_space
from envs.world_distribution import WorldDistribution
from envs.worlds import World

MAX_EPISODE_STEPS = 400
"""Steps before an episode is truncated (the single-car ids' time limit)."""


class DiffDriveVectorEnv(VectorEnv):
    """``num_envs`` racecars of ``DiffDriveEnv``, each in its own copy of the arena, stepped together.

    ## Description
    Car k is ``DiffDriveEnv`` in every respect an agent sees: the same world (or world distribution),
    objective, observation, action, reward, ``info`` keys and time limit. All cars live in one PyBullet
    world (``envs.fleet.Fleet``): one ``stepSimulation`` moves every car, one ``rayTestBatch`` casts every
    car's lidar, and observations are assembled with numpy for all cars at once. Each car has its own
    reset seed and random generator; ``reset(seed=s)`` seeds car k with ``s + k``.

    ## Spaces
    ``single_observation_space`` and ``single_action_space`` are ``DiffDriveEnv``'s (414 values,
    ``Box(-1, 1, (2,))``); ``observation_space`` is ``(num_envs, 414)`` and ``action_space`` ``(num_envs, 2)``.
    A NaN or infinite action raises ``ValueError`` naming the row, before any car moves.

    ## Autoreset (``metadata["autoreset_mode"]``, set by ``autoreset_mode``)
    - ``NEXT_STEP`` (default, gymnasium's): the step that ends car k's episode returns its last
      observation; the next ``step`` resets car k instead of moving it (its action is ignored) and
      returns the new episode's first observation, reward 0, neither terminated nor truncated.
    - ``SAME_STEP``: a car whose episode ends is reset in the same step; its last observation and
      ``info`` are in ``info["final_obs"]`` and ``info["final_info"]`` (masked by ``info["_final_obs"]``).
    - ``DISABLED``: cars are reset only by ``reset(options={"reset_mask": mask})``.

    ## Info
    Arrays over cars, each with its ``_<key>`` mask: ``collided``, ``goal_reached``, ``goal_distance``,
    ``speed``, ``goals_reached``, ``goal`` ``(n, 2)``, ``finish_error``, ``settled`` and every
    ``reward_<component>`` of the objective.

    ## Equivalence with ``DiffDriveEnv``
    Car k draws its episode from its seed exactly as ``DiffDriveEnv`` does (``envs.episode.draw_episode``):
    same start, goal, frame, walls, lidar noise and grip, and a reset puts its base and joints where
    ``DiffDriveEnv``'s restored world has them.
    - Car 0, whose arena stands at the world origin, follows ``DiffDriveEnv`` bit for bit under the same
      seed and actions, autoresets included.
    - Car k > 0 starts within 1e-14 m of it (arena k stands ``envs.fleet.ARENA_SPACING`` x k metres out,
      which changes the rounding of every contact), and this contact-rich simulation grows that into
      centimetres over an episode: with the scripted controller, 2-11 cm apart after 400 steps, the same
      outcome, final distances to the goal within 0.01 m. Neither bit for bit nor within 1e-6.
    - Exact, for every car: an episode depends only on its car's seed (or generator state) and actions,
      not on what the car did before nor on what the other cars do; a car's reset leaves every other
      car's trajectory unchanged.

    ## Arguments
    | Parameter          | Default      | Description                                          |
    |--------------------|--------------|------------------------------------------------------|
    | ``num_envs``       | required     | how many cars                                        |
    | ``world``          | "training"   | as ``DiffDriveEnv``, and so are ``goal_radius``, ``goal_distance``, |
    |                    |              | ``lidar_noise_std``, ``lidar_dropout``, ``wheel_friction``,   |
    |                    |              | ``physics_substeps``                                   |
    | ``objective``      | required     | one for all cars: it must hold no per-episode state (the library's do not) |
    | ``max_episode_steps`` | 400       | truncation per car                                   |
    | ``autoreset_mode`` | ``NEXT_STEP``| see above                                            |

    ## Version History
    - v1: initial version (``DiffDriveEnv`` v1's episodes: car 0's bit for bit, the others' as above).
    """

    def __init__(
        self,
        num_envs: int,
        world: str | World | WorldDistribution = "training",
        objective: Objective | None = None,
        *,
        goal_radius: float = 0.5,
        goal_distance: float | tuple[float, float] | None = None,
        lidar_noise_std: float = 0.0,
        lidar_dropout: float = 0.0,
        wheel_friction: float | tuple[float, float] = 1.0,
        physics_substeps: int = 4,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ) -> None:
        if objective is None:
            raise TypeError("DiffDriveVectorEnv needs an objective (e.g. primitives' ForwardToGoalObjective)")
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if goal_radius <= 0.0 or not math.isfinite(goal_radius):
            raise ValueError(f"goal_radius must be a positive number (m), got {goal_radius}")
        if physics_substeps < 1 or max_episode_steps < 1:
            raise ValueError(f"physics_substeps and max_episode_steps must be >= 1, got {physics_substeps}, "
                             f"{max_episode_steps}")
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {"autoreset_mode": self.autoreset_mode}
        self.num_envs = num_envs
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

        self._friction_range = friction_range(wheel_friction)
        self.world, self.distribution = episode_source(world, goal_distance)
        self.objective = objective
        self.goal_radius = goal_radius
        self.physics_substeps = physics_substeps
        self.max_episode_steps = max_episode_steps

        self.fleet = Fleet(num_envs, self.world.walls, movable_walls=self.distribution is not None,
                           side_openings=getattr(self.distribution, "side_openings", False))
        """The PyBullet world of all cars."""
        for lidar in self.fleet.lidars:
            lidar.noise_std, lidar.dropout = lidar_noise_std, lidar_dropout
        self.rngs = [seeding.np_random()[0] for _ in range(num_envs)]
        """Each car's random generator (its reset draws and its lidar noise)."""
        self._frames = FrameBatch([TaskFrame()] * num_envs)
        self._goals = np.zeros((num_envs, 2))
        self._start_goal_distances = np.ones(num_envs)
        self._target_headings = np.full(num_envs, np.nan)
        self._goals_reached = np.zeros(num_envs, dtype=np.int64)
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._obs = np.zeros((num_envs, OBS_SIZE), dtype=np.float32)
        self.starts: list[EpisodeStart | None] = [None] * num_envs
        """Each car's current episode draw (its layout, when the world is a distribution)."""

    # -- gymnasium API ------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every car (or those in ``options["reset_mask"]``); car k gets seed ``seed + k``.

        ``options`` may also set ``goal_distance`` (m) for the new episodes.
        """
        options = dict(options or {})
        mask = np.asarray(options.pop("reset_mask", np.ones(self.num_envs, dtype=bool)), dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"reset_mask has shape {mask.shape}, expected ({self.num_envs},)")
        seeds = self._seeds(seed)
        cars = np.flatnonzero(mask)
        for k in cars:
            if seeds[k] is not None:
                self.rngs[k], _ = seeding.np_random(seeds[k])
            self._reset_car(int(k), options)
        self._autoreset &= ~mask
        obs, info, _ = self._observe(cars, np.zeros(len(cars), dtype=bool), np.zeros((len(cars), ACTION_SIZE)))
        self._obs[cars] = obs
        return self._obs.copy(), self._spread(info, cars)

    def step(self, actions):
        """Move every car by its row of ``actions`` ``(num_envs, 2)``; reset the ones that ended (see Autoreset)."""
        actions = self._validate(actions)
        resetting = self._autoreset.copy()
        collided = self.fleet.step(actions, self.physics_substeps)
        for k in np.flatnonzero(resetting):
            self._reset_car(int(k), {})
        collided &= ~resetting
        everyone = np.arange(self.num_envs)
        obs, info, situations = self._observe(everyone, collided, actions)
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        components: dict[str, np.ndarray] = {}
        for k, s in enumerate(situations):
            if resetting[k]:
                continue
            reward, parts = self.objective.reward(s)
            rewards[k] = reward
            for name, value in parts.items():
                components.setdefault(f"reward_{name}", np.zeros(self.num_envs))[k] = value
            terminated[k] = self.objective.terminated(s)
            if s.goal_reached and self.world.goal_advance is not None:
                self._goals_reached[k] += 1
                self.set_goal(k, (float(s.goal[0]), float(s.goal[1]) + self.world.goal_advance))
            elif s.goal_reached:
                self._goals_reached[k] = max(self._goals_reached[k], 1)
        self._elapsed += ~resetting
        truncated = (self._elapsed >= self.max_episode_steps) & ~resetting  # as TimeLimit: with terminated too
        info["goals_reached"] = self._goals_reached.copy()
        for name, values in components.items():
            info[name] = values
        info = self._spread(info, everyone)
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset = done
        elif self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            obs, info = self._reset_same_step(obs, info, done)
        self._obs = obs
        return obs.copy(), rewards, terminated, truncated, info

    def set_goal(self, k: int, goal_xy: tuple[float, float]) -> None:
        """Move car ``k``'s goal to ``goal_xy`` in its episode's task frame."""
        self._goals[k] = goal_xy

    @property
    def goals(self) -> np.ndarray:
        """``(num_envs, 2)`` each car's goal in its task frame."""
        return self._goals.copy()

    def close_extras(self, **kwargs) -> None:
        """Disconnect the PyBullet world."""
        if getattr(self, "fleet", None) is not None:
            self.fleet.close()
            self.fleet = None

    # -- internals ----------------------------------------------------------------------------
    def _seeds(self, seed) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, int | np.integer):
            return [int(seed) + k for k in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"got {len(seeds)} seeds for {self.num_envs} cars; give one int or one seed per car")
        return seeds

    def _validate(self, actions) -> np.ndarray:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, ACTION_SIZE):
            raise ValueError(f"actions have shape {a.shape}, expected ({self.num_envs}, {ACTION_SIZE}): "
                             "one [throttle, steering] row per car")
        bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
        if bad.size:
            raise ValueError(f"action row {int(bad[0])} is {a[bad[0]].tolist()}: not finite; expected two finite "
                             f"values in [-1, 1] per car (rows not finite: {bad.tolist()})")
        return np.minimum(np.maximum(a, -1.0), 1.0)

    def _reset_car(self, k: int, options: dict) -> None:
        start = draw_episode(self.world, self.distribution, self._friction_range, self.rngs[k], options)
        self.starts[k] = start
        self.fleet.reset_car(k, start)
        self._frames.set(k, start.frame)
        self._goals_reached[k] = 0
        self._elapsed[k] = 0
        self._start_goal_distances[k] = start.goal_distance
        self._target_headings[k] = start.target_heading
        self.set_goal(k, start.task_goal)

    def _reset_same_step(self, obs: np.ndarray, info: dict, done: np.ndarray) -> tuple[np.ndarray, dict]:
        cars = np.flatnonzero(done)
        for k in cars:
            self._reset_car(int(k), {})
        fresh_obs, fresh, _ = self._observe(cars, np.zeros(len(cars), dtype=bool), np.zeros((len(cars), ACTION_SIZE)))
        out_obs = obs.copy()
        out_obs[cars] = fresh_obs
        out = {}
        for key, value in info.items():
            if key.startswith("_"):
                continue
            if key in fresh:
                out[key] = value.copy()
                out[key][cars] = fresh[key]
                out[f"_{key}"] = info[f"_{key}"]
            else:  # reward components: the new episodes have none yet
                out[key], out[f"_{key}"] = value, ~done
        final_info = {key: (done.copy() if key.startswith("_") else value) for key, value in info.items()}
        out.update({"final_obs": obs, "_final_obs": done.copy(), "final_info": final_info,
                    "_final_info": done.copy()})
        return out_obs, out

    def _observe(self, cars: np.ndarray, collided: np.ndarray, actions: np.ndarray
                 ) -> tuple[np.ndarray, dict, list[Situation]]:
        """Observations, ``info`` arrays and situations of ``cars`` (indices), in that order."""
        fleet, frames, m = self.fleet, self._frames, len(cars)
        position, orientation, linear, angular = fleet.base_states(cars)
        position = frames.points_to_frame(position, cars)
        orientation = frames.quaternion_to_frame(orientation, cars)
        linear = frames.vectors_to_frame(linear, cars)
        angular = frames.vectors_to_frame(angular, cars)
        fraction, hits, clearance = fleet.scan(cars, self.rngs)
        goals = self._goals[cars]
        planar = np.hypot(goals[:, 0] - position[:, 0], goals[:, 1] - position[:, 1])
        reached = planar <= self.goal_radius
        situations = [
            Situation(position=position[i], orientation=orientation[i], linear_velocity=linear[i],
                      angular_velocity=angular[i], goal=goals[i],
                      start_goal_distance=float(self._start_goal_distances[k]),
                      top_speed=TOP_SPEED, collided=bool(collided[i]), goal_reached=bool(reached[i]),
                      action=actions[i], clearance_ahead=float(clearance[i]),
                      target_heading=float(self._target_headings[k]))
            for i, k in enumerate(cars)
        ]
        obs = np.empty((m, OBS_SIZE), dtype=np.float32)
        obs[:, 0:3] = position
        obs[:, 3:7] = orientation
        obs[:, 7] = [self.objective.goal_feature(s) for s in situations]
        obs[:, 8:11] = linear
        obs[:, 11:14] = angular
        obs[:, OBS_LAYOUT["lidar_hit_fraction"]] = fraction
        obs[:, OBS_LAYOUT["lidar_hit_point"]] = frames.points_to_frame(hits, cars).reshape(m, -1)
        info = {
            "collided": np.asarray(collided, dtype=bool).copy(),
            "goal_reached": reached,
            "goal_distance": planar,
            "speed": np.hypot(linear[:, 0], linear[:, 1]),
            "goal": goals,
            "goals_reached": self._goals_reached[cars].copy(),
            "finish_error": np.array([self.objective.finish_error(s) for s in situations], dtype=np.float64),
            "settled": np.array([self.objective.settled(s) for s in situations], dtype=bool),
        }
        return obs, info, situations

    def _spread(self, info: dict, cars: np.ndarray) -> dict:
        """``info`` of ``cars`` as gymnasium's vector info: arrays over all cars, each with its ``_key`` mask."""
        out = {}
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[cars] = True
        for key, value in info.items():
            value = np.asarray(value)
            if len(cars) == self.num_envs:
                full = value
            else:
                full = np.zeros((self.num_envs, *value.shape[1:]), dtype=value.dtype)
                full[cars] = value
            out[key], out[f"_{key}"] = full, mask.copy()
        return out
