"""N copies of a primitive's world as rsl-rl-lib's ``VecEnv``, stepped by one gymnasium vector env.

The worlds underneath (``VECTOR_KINDS``): N single-car envs in gymnasium's ``SyncVectorEnv``
("sync") or ``AsyncVectorEnv`` ("async", one subprocess per world), or N cars in ONE PyBullet world,
the primitive's ``DiffDriveVectorEnv`` ("fleet", ``PrimitiveSpec.make_vector``). All three meet the
same contract below; world i starts from seed ``seed + i`` in each, so their first observations agree
(to 1e-9: arena i of the fleet stands 200 m x i out, which changes floating-point rounding; world 0 is
bit-identical), and their trajectories agree in distribution (``envs.vector_env``: contacts amplify
the rounding).

rsl-rl-lib's contract (``rsl_rl.env.VecEnv``) and how this adapter meets it:

| rsl-rl-lib expects                          | here                                                         |
|---------------------------------------------|--------------------------------------------------------------|
| ``get_observations() -> TensorDict``        | ``{"policy": (num_envs, obs_dim) float32}``, batch ``[num_envs]`` |
| ``step(actions (num_envs, num_actions))``   | actions clipped to the action space, one step of every world  |
| finished envs are reset inside ``step``     | gymnasium's ``AutoresetMode.SAME_STEP``: the returned obs of a  |
|                                             | finished world is already its next episode's first obs        |
| ``rewards (num_envs,) float32``             | the worlds' rewards                                           |
| ``dones (num_envs,) long``                  | terminated or truncated                                       |
| ``extras["time_outs"] (num_envs,) bool``    | truncated (time limit) and not terminated: PPO bootstraps these |
| ``extras["episode"]``                       | per finished episode: return, length, success (goal reached), |
|                                             | collision and the sum of every ``reward_<name>`` component   |
|                                             | (rsl-rl logs each as ``Episode/<key>``, the mean over the      |
|                                             | iteration's episodes)                                         |
| ``episode_length_buf (num_envs,) long``     | steps into the current episode of each world (read-only: the  |
|                                             | time limit belongs to the env, so ``init_at_random_ep_len``   |
|                                             | is refused)                                                   |
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv, VectorEnv
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from primitives.registry import get_spec

OBS_GROUP = "policy"
"""The one observation group: actor and critic both read it (``obs_groups`` in the runner config)."""
VECTOR_KINDS = ("sync", "async", "fleet")
"""How ``make_world_vec_env`` steps the worlds: single envs in this process, single envs one subprocess
each, or every car in one PyBullet world (``DiffDriveVectorEnv``)."""


@dataclass(frozen=True)
class FinishedEpisode:
    """One episode that ended during a step: which world, how long, its return and how it ended."""

    world: int
    length: int
    reward: float
    terminated: bool
    truncated: bool
    goal_reached: bool
    collided: bool


StepListener = Callable[[np.ndarray, list[FinishedEpisode]], None]
"""Called after every step with the worlds' rewards ``(num_envs,) float64`` and the episodes that just ended."""


@dataclass(frozen=True)
class WorldFactory:
    """A picklable ``() -> gym.Env``: ``primitive``'s env in ``world`` with a time limit of ``max_episode_steps``.

    Picklable so that subprocess workers can build their world under any multiprocessing start method.
    """

    primitive: str
    world: str
    max_episode_steps: int
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __call__(self) -> gym.Env:
        """Build the env (the spec's ``make``: its ``make_env`` in a ``TimeLimit``)."""
        return get_spec(self.primitive).make(self.world, self.max_episode_steps, **dict(self.env_kwargs))


class WorldVecEnv(VecEnv):
    """``num_envs`` copies of one world presented as rsl-rl-lib's ``VecEnv`` (see the module docstring).

    Attributes:
        num_envs: copies of the world.
        num_actions: action size (2: throttle, steering).
        max_episode_length: the worlds' time limit in steps.
        device: where the returned tensors live.
        cfg: what the worlds are, for rsl-rl-lib's logger (``{"primitive", "world", "num_envs", ...}``).
        vector: the gymnasium vector env underneath.
        listener: called after every step (``StepListener``), e.g. to write a trainer's metrics.

    The worlds are either ``env_fns``, one factory per world, stepped by gymnasium's ``SyncVectorEnv``
    (or ``AsyncVectorEnv`` with ``subprocesses``), or ``vector``, a vector env already built in
    ``AutoresetMode.SAME_STEP`` (e.g. ``DiffDriveVectorEnv``); the adapter takes ownership of it.
    """

    def __init__(
        self,
        env_fns: Sequence[Callable[[], gym.Env]] | None = None,
        *,
        max_episode_length: int,
        vector: VectorEnv | None = None,
        seed: int = 0,
        subprocesses: bool = False,
        cfg: dict | None = None,
        device: str = "cpu",
        listener: StepListener | None = None,
    ) -> None:
        if (env_fns is None) == (vector is None):
            raise ValueError("WorldVecEnv needs either env_fns (one factory per world) or a built vector env, "
                             "not both and not neither")
        if env_fns is not None and len(env_fns) < 1:
            raise ValueError("WorldVecEnv needs at least one env factory, got none")
        if vector is not None and subprocesses:
            raise ValueError("subprocesses applies to env_fns; a built vector env steps as it was built")
        if vector is not None and vector.metadata.get("autoreset_mode") != AutoresetMode.SAME_STEP:
            mode = vector.metadata.get("autoreset_mode")
            raise ValueError(f"WorldVecEnv needs a vector env in AutoresetMode.SAME_STEP, got {mode}")
        if max_episode_length < 1:
            raise ValueError(f"max_episode_length must be >= 1 step, got {max_episode_length}")
        if vector is None:
            vector_class = AsyncVectorEnv if subprocesses else SyncVectorEnv
            vector = vector_class(list(env_fns), autoreset_mode=AutoresetMode.SAME_STEP, copy=False)
        self.vector = vector
        action_space, obs_space = self.vector.single_action_space, self.vector.single_observation_space
        if not isinstance(action_space, gym.spaces.Box) or len(action_space.shape) != 1:
            self.vector.close()
            raise ValueError(f"WorldVecEnv needs a 1-D Box action space, the worlds have {action_space}")
        if not isinstance(obs_space, gym.spaces.Box) or len(obs_space.shape) != 1:
            self.vector.close()
            raise ValueError(f"WorldVecEnv needs a 1-D Box observation space, the worlds have {obs_space}")
        self.num_envs = int(self.vector.num_envs)
        self.num_actions = int(action_space.shape[0])
        self.obs_dim = int(obs_space.shape[0])
        self.max_episode_length = int(max_episode_length)
        self.device = device
        self.listener = listener
        self.cfg = dict(cfg or {}, num_envs=self.num_envs, subprocesses=subprocesses, seed=seed,
                        vector=type(self.vector).__name__)
        self._low, self._high = action_space.low, action_space.high
        self._lengths = torch.zeros(self.num_envs, dtype=torch.long)
        self._returns = np.zeros(self.num_envs)
        self._collided = np.zeros(self.num_envs, dtype=bool)
        self._reached = np.zeros(self.num_envs, dtype=bool)
        self._components: dict[str, np.ndarray] = {}
        obs, _ = self.vector.reset(seed=seed)
        self._obs = self._wrap(obs)

    # -- VecEnv ------------------------------------------------------------------------------------
    @property
    def episode_length_buf(self) -> torch.Tensor:
        """``(num_envs,) long``: steps into each world's current episode (a copy)."""
        return self._lengths.clone()

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        raise ValueError(
            "WorldVecEnv cannot start episodes part-way: the time limit belongs to each world's gymnasium "
            "TimeLimit; call OnPolicyRunner.learn with init_at_random_ep_len=False"
        )

    def get_observations(self) -> TensorDict:
        """The current observations ``{"policy": (num_envs, obs_dim) float32}`` (no reset)."""
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """One step of every world; finished worlds restart at once (see the module docstring)."""
        if tuple(actions.shape) != (self.num_envs, self.num_actions):
            raise ValueError(
                f"actions have shape {tuple(actions.shape)}, expected (num_envs, num_actions) = "
                f"({self.num_envs}, {self.num_actions})"
            )
        action = np.clip(actions.detach().to("cpu", torch.float32).numpy(), self._low, self._high)
        obs, reward, terminated, truncated, info = self.vector.step(action)
        done = np.logical_or(terminated, truncated)
        self._obs = self._wrap(obs)
        self._returns += reward
        self._lengths += 1
        self._collided |= _step_field(info, "collided", done).astype(bool)
        self._reached |= _step_field(info, "goal_reached", done).astype(bool)
        for key in _component_keys(info):
            self._components.setdefault(key, np.zeros(self.num_envs))
            self._components[key] += _step_field(info, key, done)
        time_outs = np.logical_and(truncated, ~terminated)
        finished = [
            FinishedEpisode(int(i), int(self._lengths[i]), float(self._returns[i]), bool(terminated[i]),
                            bool(time_outs[i]), bool(self._reached[i]), bool(self._collided[i]))
            for i in np.flatnonzero(done)
        ]
        extras = {"time_outs": torch.from_numpy(time_outs).to(self.device), "episode": self._finish_episodes(done)}
        if self.listener is not None:
            self.listener(np.asarray(reward, dtype=np.float64), finished)
        rewards = torch.as_tensor(reward, dtype=torch.float32, device=self.device)
        dones = torch.from_numpy(done).to(self.device, torch.long)
        return self._obs, rewards, dones, extras

    def close(self) -> None:
        """Close every world (and the subprocesses, if any)."""
        self.vector.close()

    # -- internals ---------------------------------------------------------------------------------
    def _wrap(self, obs: np.ndarray) -> TensorDict:
        # a copy: the vector env reuses its buffer, and rsl-rl keeps the previous step's observations
        tensor = torch.tensor(obs, dtype=torch.float32, device=self.device)
        return TensorDict({OBS_GROUP: tensor}, batch_size=[self.num_envs], device=self.device)

    def _finish_episodes(self, done: np.ndarray) -> dict[str, torch.Tensor]:
        if not done.any():
            return {}
        ids = np.flatnonzero(done)
        episode = {
            "return": self._returns[ids],
            "length": self._lengths.numpy()[ids].astype(np.float64),
            "success": self._reached[ids].astype(np.float64),
            "collision": self._collided[ids].astype(np.float64),
            **{key: sums[ids] for key, sums in self._components.items()},
        }
        self._returns[ids] = 0.0
        self._lengths[torch.from_numpy(ids)] = 0
        self._collided[ids] = False
        self._reached[ids] = False
        for sums in self._components.values():
            sums[ids] = 0.0
        return {key: torch.as_tensor(value, dtype=torch.float32, device=self.device) for key, value in episode.items()}


def _step_field(info: dict, key: str, done: np.ndarray) -> np.ndarray:
    """``(num_envs,)`` the step's own ``info[key]``: a finished world's is in ``final_info`` (SAME_STEP)."""
    out = np.zeros(done.shape[0])
    if key in info:
        out[:] = np.where(info[f"_{key}"], info[key], 0.0)
    final = info.get("final_info")
    if final is not None and key in final:
        out[done] = np.asarray(final[key])[done]
    return out


def _component_keys(info: dict) -> list[str]:
    keys = [k for k in info if k.startswith("reward_")]
    return keys + [k for k in info.get("final_info", {}) if k.startswith("reward_") and k not in keys]


def make_world_vec_env(
    primitive: str,
    num_envs: int,
    *,
    world: str | None = None,
    max_episode_steps: int | None = None,
    seed: int = 0,
    vectorization: str = "sync",
    env_kwargs: Mapping[str, Any] | None = None,
    device: str = "cpu",
    listener: StepListener | None = None,
) -> WorldVecEnv:
    """``num_envs`` copies of ``primitive``'s ``world`` (default: its training world), world i seeded ``seed + i``.

    ``vectorization`` is one of ``VECTOR_KINDS``: "sync" (single envs in this process), "async" (one
    subprocess per world) or "fleet" (all worlds in one PyBullet world, ``PrimitiveSpec.make_vector``; a
    primitive without a vectorised env raises ValueError). ``max_episode_steps`` defaults to the spec's
    time limit.
    """
    if vectorization not in VECTOR_KINDS:
        raise ValueError(f"vectorization must be one of {VECTOR_KINDS}, got {vectorization!r}")
    spec = get_spec(primitive)
    world = world or spec.train_world
    limit = int(max_episode_steps or spec.max_episode_steps)
    kwargs = dict(env_kwargs or {})
    cfg = {"primitive": primitive, "world": world, "max_episode_steps": limit, "env_kwargs": dict(kwargs),
           "vectorization": vectorization}
    common = {"max_episode_length": limit, "seed": seed, "cfg": cfg, "device": device, "listener": listener}
    if vectorization == "fleet":
        fleet = spec.make_vector(num_envs, world, max_episode_steps=limit, autoreset_mode=AutoresetMode.SAME_STEP.value,
                                 **kwargs)
        return WorldVecEnv(vector=fleet, **common)
    factory = WorldFactory(primitive, world, limit, kwargs)
    return WorldVecEnv([factory] * num_envs, subprocesses=vectorization == "async", **common)
