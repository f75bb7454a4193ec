"""What a primitive is: the one description the learners, the exporter and the composer share."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym


@dataclass(frozen=True)
class Condition:
    """A condition the composer can evaluate on a step's state, e.g. ``speed <= 0.3`` m/s.

    ``quantity`` names a scalar the composer computes from the task-frame state:
    ``speed`` (m/s), ``goal_distance`` (m), ``goal_bearing`` (|angle| between the car's nose and the
    goal, radians), ``collided`` (0/1), ``steps`` (steps in the current step of a task).
    ``op`` is one of ``<=``, ``>=``, ``==``.
    """

    quantity: str
    op: str
    value: float
    description: str = ""

    def holds(self, value: float) -> bool:
        """Whether the condition holds for a measured ``value``."""
        if self.op == "<=":
            return value <= self.value
        if self.op == ">=":
            return value >= self.value
        if self.op == "==":
            return value == self.value
        raise ValueError(f"condition on {self.quantity!r} has operator {self.op!r}; expected '<=', '>=' or '=='")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready form (the manifest's)."""
        return {"quantity": self.quantity, "op": self.op, "value": self.value, "description": self.description}


@dataclass(frozen=True)
class GoalParameter:
    """A maneuver primitive's goal as a task file writes it, e.g. ``goal = { heading = 90 }``.

    The value's magnitude must lie in [``low``, ``high``] (``unit``), and it may be negative only when
    ``signed`` (a right turn). ``scale`` converts it to the maneuver's command (``envs.maneuver``):
    degrees to radians for ``turn``, 1 for metres.
    """

    key: str
    maneuver: str
    unit: str
    low: float
    high: float
    signed: bool = False
    scale: float = 1.0
    description: str = ""

    def parse(self, value: Any) -> float:
        """The command for a task file's ``value``; ValueError saying what is allowed."""
        allowed = self.describe()
        if isinstance(value, bool) or not isinstance(value, int | float) or value != value:
            raise ValueError(f"{self.key} must be a number: {allowed}; got {value!r}")
        magnitude = abs(float(value))
        if (value < 0 and not self.signed) or not self.low <= magnitude <= self.high:
            raise ValueError(f"{self.key} = {value!r} is out of range: {allowed}")
        return float(value) * self.scale

    def describe(self) -> str:
        """One line, e.g. ``"heading = ±30 to ±120 deg (positive turns left)"``."""
        sign = "±" if self.signed else ""
        extra = f" ({self.description})" if self.description else ""
        return f"{self.key} = {sign}{self.low:g} to {sign}{self.high:g} {self.unit}{extra}"

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready form (the manifest's)."""
        return {"key": self.key, "maneuver": self.maneuver, "unit": self.unit, "low": self.low, "high": self.high,
                "signed": self.signed, "scale": self.scale, "description": self.description}


@dataclass(frozen=True)
class TrainingSetup:
    """Where a preset trains and on what reward: a world (or world distribution) and env arguments.

    Attributes:
        world: a world or world-distribution name (``envs.world_distribution.resolve_world``).
        env_kwargs: keyword arguments of the primitive's ``make_env``, e.g. ``{"reward": "arrive"}``.
    """

    world: str
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class PrimitiveSpec:
    """One primitive: its world, objective, spaces, conditions and training presets.

    Attributes:
        name: registry key, e.g. ``"forward-to-goal"``.
        description: one line for ``primitives list``.
        make_env: ``make_env(world, **kwargs) -> gym.Env`` without a time limit (the spec's
            ``max_episode_steps`` is applied by ``make``).
        train_world: world the primitive trains in.
        transfer_worlds: unseen worlds of its transfer tests.
        gym_ids: world name -> registered gymnasium id.
        objective: one line on the reward and its components.
        obs_layout: named slices of the observation, and ``obs_size``.
        action_low, action_high: action bounds.
        action_names: what each action component means.
        frame: what frame the observation is in.
        control_rate_hz: env steps per second.
        max_episode_steps: time limit of an episode.
        success: when an episode (or a task step) counts as a success.
        termination: conditions that end an episode.
        initiation: conditions under which the primitive may start (checked by the composer).
        presets: preset name -> algorithm -> learner config (resolved by the learners).
        sensor: the lidar's beams, field of view and range, for the manifest.
        training: preset name -> ``TrainingSetup``; a preset without one trains in ``train_world``.
        baseline: builds the primitive's scripted controller (``act(obs) -> action``), the floor a
            learned version must beat and the warm-up policy of ``warmup="scripted"``; None if none.
        measure: builds the objective (``envs.Objective``) that scores this primitive's steps of a
            composed task, whatever reward its version trained on; None: the task env's own.
        extra_worlds: more worlds (or world distributions) it may train in (``train --world``), beyond
            its training, preset and transfer worlds.
        make_vector_env: ``make_vector_env(num_envs, world, max_episode_steps=..., autoreset_mode=..., **kwargs)
            -> gymnasium.vector.VectorEnv``: ``num_envs`` of its env in one simulator (``make_vector``); None
            if it has none.
        goal: a maneuver's goal parameter (``GoalParameter``: ``turn``'s heading, ``reverse``'s distance);
            None: a goal point (``goal = { ahead = M }``, ``{ point = [X, Y] }`` or ``"world"``).
        finish_speed: (low, high) m/s the car may move at when the primitive finishes by its rule, for the
            composer's chaining check.
    """

    name: str
    description: str
    make_env: Callable[..., gym.Env]
    train_world: str
    transfer_worlds: tuple[str, ...]
    gym_ids: Mapping[str, str]
    objective: str
    obs_layout: Mapping[str, slice]
    obs_size: int
    action_low: tuple[float, ...]
    action_high: tuple[float, ...]
    action_names: tuple[str, ...]
    frame: str
    control_rate_hz: float
    max_episode_steps: int
    success: tuple[Condition, ...]
    termination: tuple[Condition, ...]
    initiation: tuple[Condition, ...]
    presets: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    sensor: Mapping[str, Any] = field(default_factory=dict)
    training: Mapping[str, TrainingSetup] = field(default_factory=dict)
    baseline: Callable[[], Any] | None = None
    measure: Callable[[], Any] | None = None
    extra_worlds: tuple[str, ...] = ()
    make_vector_env: Callable[..., gym.vector.VectorEnv] | None = None
    goal: GoalParameter | None = None
    finish_speed: tuple[float, float] = (0.0, 0.05)

    def run_setup(
        self,
        preset: str,
        world: str | None = None,
        env_kwargs: Mapping[str, Any] | None = None,
        max_episode_steps: int | None = None,
    ) -> tuple[str, dict[str, Any], int]:
        """A run's (world, env kwargs, episode limit): the preset's setup with explicit choices on top.

        An unknown world is refused with the known ones (a registered world tagged ``"task"``, a compound
        task's arena, is known to every primitive); ``env_kwargs`` add to (and override) the preset's.
        """
        from envs import WORLDS

        setup = self.training.get(preset, TrainingSetup(self.train_world))
        world = world or setup.world
        known = list(dict.fromkeys([self.train_world, *(t.world for t in self.training.values()),
                                    *self.transfer_worlds, *self.extra_worlds,
                                    *(w.name for w in WORLDS.values() if "task" in w.tags)]))
        if world not in known:
            raise ValueError(f"primitive {self.name!r} has no world {world!r}; expected one of {', '.join(known)}")
        steps = self.max_episode_steps if max_episode_steps is None else int(max_episode_steps)
        if steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {steps}")
        return world, {**setup.env_kwargs, **dict(env_kwargs or {})}, steps

    def make(self, world: str | None = None, max_episode_steps: int | None = None, **kwargs) -> gym.Env:
        """The primitive's env in ``world`` (default: its training world) with a time limit (default: its own)."""
        env = self.make_env(world or self.train_world, **kwargs)
        steps = self.max_episode_steps if max_episode_steps is None else int(max_episode_steps)
        return gym.wrappers.TimeLimit(env, max_episode_steps=steps)

    def make_vector(self, num_envs: int, world: str | None = None, max_episode_steps: int | None = None,
                    autoreset_mode: str = "NextStep", **kwargs) -> gym.vector.VectorEnv:
        """``num_envs`` of the primitive's env in ``world`` in one simulator (``envs.DiffDriveVectorEnv``).

        Car k of ``reset(seed=s)`` is ``make(world)`` reset with seed ``s + k``; ``autoreset_mode`` is one of
        gymnasium's ``AutoresetMode`` values. A primitive without ``make_vector_env`` raises ValueError.
        """
        if self.make_vector_env is None:
            raise ValueError(f"primitive {self.name!r} has no vectorised env; use make() per world")
        steps = self.max_episode_steps if max_episode_steps is None else int(max_episode_steps)
        return self.make_vector_env(num_envs, world or self.train_world, max_episode_steps=steps,
                                    autoreset_mode=autoreset_mode, **kwargs)


def racecar_fields() -> dict[str, Any]:
    """The fields every primitive of this racecar shares, as ``PrimitiveSpec`` keyword arguments.

    The thesis's 414-value observation, throttle and steering in [-1, 1] at 25 Hz and the lidar:
    ``PrimitiveSpec(**racecar_fields(), name=..., ...)``.
    """
    from envs import OBS_LAYOUT, OBS_SIZE, TIME_STEP
    from envs.lidar import SENSOR

    return {"obs_layout": OBS_LAYOUT, "obs_size": OBS_SIZE, "action_low": (-1.0, -1.0), "action_high": (1.0, 1.0),
            "action_names": ("throttle", "steering"), "control_rate_hz": 1.0 / (4 * TIME_STEP), "sensor": SENSOR}
