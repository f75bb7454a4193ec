"""Transfer tests: primitives on worlds they never saw, reported in the thesis's table 5 layout.

Every (world, skill) pair runs ``episodes`` episodes of one task step toward the world's goal, ended
by a collision or after ``episode_steps`` env steps (400 in the thesis). Episode ``k`` is reset with
seed ``seed + k`` in every world and for every skill, so all skills face the same starts. The table
has table 5's columns (environment, agent, episode steps, episodes, average reward) and beside them:

- reward std: sample standard deviation of the episode rewards (0 for a single episode);
- success rate: share of episodes in which the skill's success condition held at some step
  (forward-to-goal: the base within 0.5 m of the goal);
- collision rate: share of episodes in which the car touched a wall;
- mean steps to goal: mean env steps until the success condition first held, over the successful
  episodes ("-" when none succeeded).

The safety guard is off by default, so the primitives are measured alone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from composer.events import NullObserver, RunObserver
from composer.guard import GuardConfig
from composer.report import format_table, markdown_table
from composer.results import EpisodeResult
from composer.runner import TaskRunner, make_task_env
from composer.skill import Skill
from composer.task import Goal, Task, TaskStep, Until
from envs import get_world
from primitives.atomic import atomic_write_json, atomic_write_text

TRANSFER_WORLDS = ("dynamic-goal", "boundary-free", "continuous-path")
"""The thesis's three unseen worlds (section 5.2)."""
HEADERS = (
    "Environment", "RL Agent", "Primitive", "Episode Steps", "Episodes", "Average Reward", "Reward Std",
    "Success Rate", "Collision Rate", "Mean Steps to Goal",
)
"""Columns of the table: table 5's five (with the primitive's reference) and the extra figures."""


@dataclass(frozen=True)
class TransferConfig:
    """What a transfer test runs; saved beside its results."""

    worlds: tuple[str, ...] = TRANSFER_WORLDS
    """Worlds to test in, by name."""
    episodes: int = 50
    """Episodes per world and skill (the thesis: 50)."""
    seed: int = 0
    """Episode ``k`` is reset with ``seed + k``."""
    episode_steps: int = 400
    """Env steps per episode unless a collision ends it first (the thesis: 400)."""
    guard: bool = False
    """Whether the safety guard may brake (off: the primitives alone)."""
    record_episodes: int = 1
    """Episodes per world and skill written to the recording in full (the rest only count)."""

    def __post_init__(self) -> None:
        if self.episodes < 1 or self.episode_steps < 1:
            raise ValueError(f"episodes and episode_steps must be >= 1, got {self.episodes} and {self.episode_steps}")
        if not self.worlds:
            raise ValueError("no worlds to test in; expected names such as " + ", ".join(TRANSFER_WORLDS))
        for name in self.worlds:
            get_world(name)


@dataclass(frozen=True)
class TransferRow:
    """One row of the table: one skill in one world."""

    world: str
    agent: str
    primitive: str
    episode_steps: int
    episodes: int
    average_reward: float
    reward_std: float
    success_rate: float
    collision_rate: float
    mean_steps_to_goal: float | None
    mean_goals_reached: float

    def cells(self) -> list[str]:
        """The row as the printed and Markdown tables show it."""
        steps = "-" if self.mean_steps_to_goal is None else f"{self.mean_steps_to_goal:.1f}"
        return [
            self.world, self.agent, self.primitive, str(self.episode_steps), str(self.episodes),
            f"{self.average_reward:.2f}", f"{self.reward_std:.2f}", f"{100 * self.success_rate:.1f}%",
            f"{100 * self.collision_rate:.1f}%", steps,
        ]


@dataclass(frozen=True)
class TransferReport:
    """The table's rows, the config that made them, and every episode's figures."""

    rows: tuple[TransferRow, ...]
    config: TransferConfig
    episodes: tuple[dict, ...] = field(default=())

    def text(self) -> str:
        """The aligned plain-text table."""
        return format_table(HEADERS, [r.cells() for r in self.rows])

    def markdown(self) -> str:
        """A Markdown document: a heading, the settings, the table."""
        c = self.config
        return (
            "# Transfer tests (thesis table 5 layout)\n\n"
            f"Worlds: {', '.join(c.worlds)}; {c.episodes} episodes of at most {c.episode_steps} steps per world and "
            f"agent; seeds {c.seed} to {c.seed + c.episodes - 1}; safety guard {'on' if c.guard else 'off'}.\n\n"
            + markdown_table(HEADERS, [r.cells() for r in self.rows]) + "\n"
        )

    def to_dict(self) -> dict:
        """A JSON-ready form: columns, rows (raw numbers), config and episodes."""
        return {"columns": list(HEADERS), "rows": [asdict(r) for r in self.rows], "config": asdict(self.config),
                "episodes": list(self.episodes)}

    def write(self, out_dir: str | Path) -> tuple[Path, Path]:
        """Write ``transfer.json`` and ``transfer.md`` into ``out_dir``; returns their paths."""
        out = Path(out_dir)
        json_path, md_path = out / "transfer.json", out / "transfer.md"
        atomic_write_json(json_path, self.to_dict())
        atomic_write_text(md_path, self.markdown())
        return json_path, md_path


def transfer_task(
    world: str, primitive: str = "forward-to-goal", episode_steps: int = 400, guard: bool = False
) -> Task:
    """The one-step task of a transfer test: drive to the world's goal for ``episode_steps`` steps."""
    step = TaskStep("drive", primitive, Goal("world"), Until(timeout=episode_steps, collision=True))
    return Task(world, get_world(world), (step,), f"transfer test in {world}", guard=GuardConfig(enabled=guard))


def summarize(world: str, skill: Skill, results: Sequence[EpisodeResult], episode_steps: int) -> TransferRow:
    """The table row for one skill's episodes in one world."""
    rewards = np.array([r.reward for r in results])
    reached = [r.steps[0].goal_reached_at for r in results if r.steps and r.steps[0].goal_reached_at is not None]
    n = len(results)
    return TransferRow(
        world=world, agent=skill.algorithm, primitive=skill.ref, episode_steps=episode_steps, episodes=n,
        average_reward=float(rewards.mean()), reward_std=float(rewards.std(ddof=1)) if n > 1 else 0.0,
        success_rate=len(reached) / n, collision_rate=sum(r.collided for r in results) / n,
        mean_steps_to_goal=float(np.mean(reached)) if reached else None,
        mean_goals_reached=float(np.mean([r.goals_reached for r in results])),
    )


def evaluate(
    skills: Sequence[Skill],
    config: TransferConfig,
    recorder: RunObserver | None = None,
    progress: Callable[[str], None] | None = None,
) -> TransferReport:
    """Run the transfer tests for every skill in every world; rows are grouped by world as in table 5.

    ``recorder`` (a ``RunRecorder``) gets the first ``config.record_episodes`` episodes of each pair
    in full, each world in its own scene. ``progress`` receives one line per finished pair.
    """
    rows, episodes = [], []
    for world in config.worlds:
        task = transfer_task(world, skills[0].primitive, config.episode_steps, config.guard)
        env = make_task_env(task)
        try:
            for skill in skills:
                if recorder is not None:
                    recorder.scene(world, label=f"{world} {skill.ref}")
                recorded = TaskRunner(task, [skill], observer=recorder or NullObserver(), env=env)
                quiet = TaskRunner(task, [skill], env=env)
                results = [
                    (recorded if k < config.record_episodes else quiet).run_episode(k, config.seed + k)
                    for k in range(config.episodes)
                ]
                row = summarize(world, skill, results, config.episode_steps)
                rows.append(row)
                episodes += [_episode_entry(world, skill, r) for r in results]
                if progress is not None:
                    progress(f"{world}: {skill.ref} average reward {row.average_reward:.2f} "
                             f"over {row.episodes} episodes")
        finally:
            env.close()
    return TransferReport(tuple(rows), config, tuple(episodes))


def _episode_entry(world: str, skill: Skill, r: EpisodeResult) -> dict:
    step = r.steps[0]
    return {"world": world, "primitive": skill.ref, "episode": r.episode, "seed": r.seed, "reward": r.reward,
            "steps": r.total_steps, "collided": r.collided, "steps_to_goal": step.goal_reached_at,
            "goals_reached": r.goals_reached, "reward_components": step.reward_components}


__all__ = ["HEADERS", "TRANSFER_WORLDS", "TransferConfig", "TransferReport", "TransferRow", "evaluate", "summarize",
           "transfer_task"]
