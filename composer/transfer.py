"""Transfer tests: primitives on worlds they never saw, reported in the thesis's table 5 layout.

Every (world, skill) pair runs ``episodes`` episodes of one task step toward the world's goal, ended
by a collision or after ``episode_steps`` env steps (400 in the thesis). Episode ``k`` is reset with
seed ``seed + k`` in every world and for every skill, so all skills face the same starts. The table
has table 5's columns (environment, agent, episode steps, episodes, average reward) and beside them:

- reward std: sample standard deviation of the episode rewards (0 for a single episode);
- arrive rate: share of episodes that came to rest within the goal radius and were still within
  it when the episode ended (``primitives.outcome``); passing through the goal is not arriving;
- pass-through rate: share that entered the goal radius but did not arrive;
- collision rate: share of episodes in which the car touched a wall;
- goals reached: mean goals reached per episode (the dynamic-goal world moves its goal 3 m on each
  time the car comes within the radius: there it is the measure, not arriving);
- final distance: median distance to the goal when the episode ended (m);
- steps to arrive: mean env steps until the final stay at the goal began, over arrived episodes.

The reward is the thesis's (equations 1 to 5), whatever the primitive was trained on. The safety
guard is off by default, so the primitives are measured alone. ``variations`` change every world
and its env (``composer.variations``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from composer.events import NullObserver, RunObserver
from composer.guard import GuardConfig
from composer.results import EpisodeResult
from composer.runner import TaskRunner, make_task_env
from composer.skill import Skill
from composer.task import Goal, Task, TaskStep, Until
from composer.variations import apply_variations, check_variations
from envs import get_world
from primitives import get_spec
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.tables import format_table, markdown_table

TRANSFER_WORLDS = get_spec("forward-to-goal").transfer_worlds
"""The thesis's three unseen worlds (section 5.2), as forward-to-goal's spec names them."""
HEADERS = (
    "Environment", "RL Agent", "Primitive", "Episode Steps", "Episodes", "Average Reward", "Reward Std",
    "Arrive Rate", "Pass-through Rate", "Collision Rate", "Goals Reached", "Final Distance (m)", "Steps to Arrive",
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
    variations: Mapping[str, Any] = field(default_factory=dict)
    """World and env changes applied to every world (``composer.variations``)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "variations", check_variations(self.variations))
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
    arrive_rate: float
    pass_through_rate: float
    collision_rate: float
    mean_goals_reached: float
    median_final_distance: float
    mean_steps_to_arrive: float | None
    moving_goal: bool = False

    def cells(self) -> list[str]:
        """The row as the printed and Markdown tables show it (no arrive figures for a moving goal)."""
        steps = "-" if self.mean_steps_to_arrive is None else f"{self.mean_steps_to_arrive:.1f}"
        arrive, passed = f"{100 * self.arrive_rate:.1f}%", f"{100 * self.pass_through_rate:.1f}%"
        if self.moving_goal:
            arrive, passed = "-", "-"
        return [
            self.world, self.agent, self.primitive, str(self.episode_steps), str(self.episodes),
            f"{self.average_reward:.2f}", f"{self.reward_std:.2f}", arrive, passed, f"{100 * self.collision_rate:.1f}%",
            f"{self.mean_goals_reached:.2f}", f"{self.median_final_distance:.2f}", steps,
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
        varied = f" Variations: {', '.join(f'{k}={v}' for k, v in c.variations.items())}." if c.variations else ""
        return (
            "# Transfer tests (thesis table 5 layout)\n\n"
            f"Worlds: {', '.join(c.worlds)}; {c.episodes} episodes of at most {c.episode_steps} steps per world and "
            f"agent; seeds {c.seed} to {c.seed + c.episodes - 1}; safety guard {'on' if c.guard else 'off'}."
            f"{varied} Average reward: the thesis's equations 1-5.\n\n"
            + markdown_table(HEADERS, [r.cells() for r in self.rows]) + "\n"
        )

    def to_dict(self) -> dict:
        """A JSON-ready form: columns, rows (raw numbers), config and episodes."""
        config = {**asdict(self.config), "variations": dict(self.config.variations)}
        return {"columns": list(HEADERS), "rows": [asdict(r) for r in self.rows], "config": config,
                "episodes": list(self.episodes)}

    def write(self, out_dir: str | Path) -> tuple[Path, Path]:
        """Write ``transfer.json`` and ``transfer.md`` into ``out_dir``; returns their paths."""
        out = Path(out_dir)
        json_path, md_path = out / "transfer.json", out / "transfer.md"
        atomic_write_json(json_path, self.to_dict())
        atomic_write_text(md_path, self.markdown())
        return json_path, md_path


def transfer_task(
    world: str,
    primitive: str = "forward-to-goal",
    episode_steps: int = 400,
    guard: bool = False,
    variations: Mapping[str, Any] | None = None,
) -> Task:
    """The one-step task of a transfer test: drive to the world's goal for ``episode_steps`` steps."""
    step = TaskStep("drive", primitive, Goal("world"), Until(timeout=episode_steps, collision=True))
    varied, env_options = apply_variations(world, variations or {})
    return Task(world, varied, (step,), f"transfer test in {world}", env_options=env_options,
                guard=GuardConfig(enabled=guard))


def summarize(
    world: str, skill: Skill, results: Sequence[EpisodeResult], episode_steps: int, moving_goal: bool = False
) -> TransferRow:
    """The table row for one skill's episodes in one world."""
    rewards = np.array([r.reward for r in results])
    steps = [r.steps[0] for r in results if r.steps]
    arrived = [s.arrived_at for s in steps if s.arrival == "arrived"]
    n = len(results)
    return TransferRow(
        world=world, agent=skill.algorithm, primitive=skill.ref, episode_steps=episode_steps, episodes=n,
        average_reward=float(rewards.mean()), reward_std=float(rewards.std(ddof=1)) if n > 1 else 0.0,
        arrive_rate=len(arrived) / n, pass_through_rate=sum(s.arrival == "passed-through" for s in steps) / n,
        collision_rate=sum(r.collided for r in results) / n,
        mean_goals_reached=float(np.mean([r.goals_reached for r in results])),
        median_final_distance=float(np.median([s.final_distance for s in steps])) if steps else float("nan"),
        mean_steps_to_arrive=float(np.mean(arrived)) if arrived else None, moving_goal=moving_goal,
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
        task = transfer_task(world, skills[0].primitive, config.episode_steps, config.guard, config.variations)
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
                row = summarize(world, skill, results, config.episode_steps, task.world.goal_advance is not None)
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
            "steps": r.total_steps, "collided": r.collided, "arrival": step.arrival,
            "steps_to_arrive": step.arrived_at, "final_distance": step.final_distance,
            "goals_reached": r.goals_reached, "reward_components": step.reward_components}


__all__ = ["HEADERS", "TRANSFER_WORLDS", "TransferConfig", "TransferReport", "TransferRow", "evaluate", "summarize",
           "transfer_task"]
