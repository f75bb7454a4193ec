"""Outcomes of task steps and episodes, and their printed summaries."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

from primitives.tables import format_table

OUTCOMES = ("reached", "finished", "timeout", "collided", "not-started", "terminated")
"""How a step can end: its goal reached (``until.reached``), its skill arrived (``until.finished``), its
timeout, a collision, its start conditions never held, or the env ended the episode."""


@dataclass(frozen=True)
class StepOutcome:
    """How one task step went.

    Attributes:
        index: its position in the task (0-based).
        name: its name.
        skill_ref: ``primitive@version`` that ran.
        outcome: one of ``OUTCOMES``.
        success: whether it ended the way the task counts as success (see ``composer.task.Until``).
        steps: env steps the primitive acted.
        wait_steps: env steps spent braking for its start conditions.
        reward: sum of its env steps' rewards (task frame of the step).
        reward_components: sums of the reward's named terms.
        goal_reached_at: first step (counted from the step's start, 1-based) at which the skill's
            success conditions held, or None.
        guard_brakes: env steps on which the guard braked.
        failed_conditions: the start conditions that never held (for ``not-started``).
        arrival: how the step went by the arrive rule (``primitives.outcome``): ``"arrived"`` (at rest
            within the goal radius and still there when the step ended), ``"passed-through"``,
            ``"collided"`` or ``"short"``.
        arrived_at: the step (1-based) at which the final stay at the goal began, or None.
        final_distance: distance to the step's goal when it ended (m).
    """

    index: int
    name: str
    skill_ref: str
    outcome: str
    success: bool
    steps: int
    wait_steps: int
    reward: float
    reward_components: dict[str, float]
    goal_reached_at: int | None
    guard_brakes: int
    failed_conditions: tuple[str, ...] = ()
    arrival: str = "short"
    arrived_at: int | None = None
    final_distance: float = float("nan")


@dataclass(frozen=True)
class EpisodeResult:
    """How one episode of a task went; ``success`` needs every step to succeed."""

    episode: int
    seed: int
    steps: tuple[StepOutcome, ...]
    total_steps: int
    reward: float
    success: bool
    collided: bool
    goals_reached: int

    def to_dict(self) -> dict:
        """A JSON-ready form."""
        return asdict(self)


def episode_table(result: EpisodeResult) -> str:
    """The per-step lines of one episode as an aligned table."""
    headers = ["step", "name", "primitive", "outcome", "steps", "waited", "reward", "guard brakes"]
    rows = [
        [str(s.index + 1), s.name, s.skill_ref, s.outcome, str(s.steps), str(s.wait_steps), f"{s.reward:.2f}",
         str(s.guard_brakes)]
        for s in result.steps
    ]
    return format_table(headers, rows)


def episode_line(result: EpisodeResult) -> str:
    """One line per episode, e.g. ``"episode 0 (seed 0): success, 412 steps, reward 260.31"``."""
    verdict = "success" if result.success else "failed"
    extra = ", collided" if result.collided else ""
    return f"episode {result.episode} (seed {result.seed}): {verdict}{extra}, {result.total_steps} steps, " \
           f"reward {result.reward:.2f}"


def summary_line(results: Sequence[EpisodeResult]) -> str:
    """The task over all episodes: success, collisions, mean reward and steps."""
    n = len(results)
    ok = sum(r.success for r in results)
    crashed = sum(r.collided for r in results)
    reward = sum(r.reward for r in results) / max(n, 1)
    steps = sum(r.total_steps for r in results) / max(n, 1)
    return f"task: {ok}/{n} episodes succeeded, {crashed} collided, mean reward {reward:.2f}, mean steps {steps:.1f}"


__all__ = ["OUTCOMES", "EpisodeResult", "StepOutcome", "episode_line", "episode_table", "summary_line"]
