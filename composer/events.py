"""What the runner tells an observer (the Rerun recorder) while a task runs, in world coordinates."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from composer.guard import GuardDecision
from envs import World
from envs.car_parts import CarPart

if TYPE_CHECKING:
    from composer.results import EpisodeResult, StepOutcome


@dataclass(frozen=True)
class EpisodeStart:
    """An episode begins.

    ``start`` is the world (x, y) of the episode frame's origin; ``car_parts`` are the car's drawn links
    (``envs.car_parts``), given to observers that ask for them (``wants_car_parts``).
    """

    episode: int
    seed: int
    world: World
    task_name: str
    start: tuple[float, float]
    car_parts: tuple[CarPart, ...] = ()


@dataclass(frozen=True)
class StepStart:
    """A task step begins: which skill, toward which goal (world x, y), at which episode step."""

    index: int
    name: str
    skill_ref: str
    algorithm: str
    goal: np.ndarray
    reached_radius: float | None
    episode_step: int


@dataclass(frozen=True)
class Tick:
    """One env step, as the recorder needs it; positions are world coordinates.

    Attributes:
        episode_step: index of this env step in the episode (0-based).
        step_index: index of the task step it belongs to.
        phase: ``"run"`` (the primitive acts) or ``"wait"`` (braking for the start conditions).
        car_position: (3,) base position after the step, m.
        car_orientation: (4,) base orientation (x, y, z, w) after the step.
        lidar_origin: (3,) the lidar's position, m.
        lidar_points: (100, 3) ray end points (hit points, or the 8 m end for a miss), m.
        lidar_hit: (100,) bool, which rays hit something.
        goal: (2,) the step's goal, m.
        reward: the step's reward in the step's task frame.
        reward_components: its named terms (``collision``, ``closeness``, ...).
        policy_action: (2,) what the primitive asked for (zeros while waiting).
        action: (2,) what was applied after the switch and the guard.
        guard: the guard's decision for this step.
        collided: whether the car touched a wall during the step.
        goal_distance: m from the base to the goal after the step.
        car_part_poses: ``(len(car_parts), 7)`` each drawn link's position and quaternion in the base frame,
            for observers that ask for them (``wants_car_parts``); None otherwise.
    """

    episode_step: int
    step_index: int
    phase: str
    car_position: np.ndarray
    car_orientation: np.ndarray
    lidar_origin: np.ndarray
    lidar_points: np.ndarray
    lidar_hit: np.ndarray
    goal: np.ndarray
    reward: float
    reward_components: dict[str, float]
    policy_action: np.ndarray
    action: np.ndarray
    guard: GuardDecision
    collided: bool
    goal_distance: float
    car_part_poses: np.ndarray | None = None


class RunObserver(ABC):
    """Receives a run as it happens; the runner calls these in order for every episode.

    ``wants_car_parts``: whether episodes and ticks should carry the car's links and their poses (they cost
    a few hundred microseconds a step, so only a recorder asks).
    """

    wants_car_parts: bool = False

    @abstractmethod
    def episode_started(self, event: EpisodeStart) -> None:
        """Before the first env step of an episode."""

    @abstractmethod
    def step_started(self, event: StepStart) -> None:
        """When a task step takes over."""

    @abstractmethod
    def ticked(self, tick: Tick) -> None:
        """After every env step."""

    @abstractmethod
    def step_ended(self, outcome: StepOutcome) -> None:
        """When a task step ends (or could not start)."""

    @abstractmethod
    def episode_ended(self, result: EpisodeResult) -> None:
        """After the episode's last task step."""


class NullObserver(RunObserver):
    """Ignores everything (runs without a recording)."""

    def episode_started(self, event: EpisodeStart) -> None:
        """Nothing."""

    def step_started(self, event: StepStart) -> None:
        """Nothing."""

    def ticked(self, tick: Tick) -> None:
        """Nothing."""

    def step_ended(self, outcome: StepOutcome) -> None:
        """Nothing."""

    def episode_ended(self, result: EpisodeResult) -> None:
        """Nothing."""


__all__ = ["EpisodeStart", "NullObserver", "RunObserver", "StepStart", "Tick"]
