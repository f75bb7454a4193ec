"""Gathering the study's runs: run directories, the archive of earlier reports, and their table 4 figures."""

from __future__ import annotations

import json
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from primitives import get_spec
from primitives.learners.loop import AVERAGE_WINDOW
from primitives.runs.metrics import read_metrics

RUN_NAME = re.compile(r"^(?:(?P<primitive>[a-z0-9-]+)-)??(?P<algo>td3|ddpg|ppo)-(?P<preset>[a-z0-9_]+)-s(?P<seed>\d+)$")
"""A run directory's name: ``ALGO-PRESET-sSEED`` (``benchmarks/learning_curve.py``) or the CLI's default
``PRIMITIVE-ALGO-PRESET-sSEED``."""
ALGOS = ("td3", "ddpg", "ppo")
"""The learners, in the tables' order."""
_THESIS = tomllib.loads((Path(__file__).with_name("thesis.toml")).read_text(encoding="utf-8"))


@dataclass(frozen=True)
class Study:
    """What a report of one primitive compares: its worlds, and the thesis's figures for it (``thesis.toml``).

    Attributes:
        primitive: the registered primitive's name.
        worlds: its training world first, then its transfer worlds (the spec's).
        table4: the thesis's table 4 by algorithm ({} for a primitive the thesis has no figures of).
        table5: the thesis's table 5 by (world, algorithm).
        variants: runs of a preset with some values overridden (``ALGO-PRESET_LABEL-sSEED``): what they changed.
    """

    primitive: str
    worlds: tuple[str, ...]
    table4: dict[str, dict[str, float]] = field(default_factory=dict)
    table5: dict[tuple[str, str], float] = field(default_factory=dict)
    variants: dict[str, str] = field(default_factory=dict)

    @classmethod
    def of(cls, primitive: str) -> Study:
        """The study of a registered ``primitive`` (an unknown name raises the registry's error)."""
        spec = get_spec(primitive)
        figures = _THESIS.get(primitive, {})
        table5 = {(world, algo): value
                  for world, row in figures.get("table5", {}).items() for algo, value in row.items()}
        return cls(primitive, (spec.train_world, *spec.transfer_worlds), figures.get("table4", {}), table5,
                   figures.get("variants", {}))

    @property
    def stem(self) -> str:
        """The report's file name stem: ``forward_to_goal`` for ``forward-to-goal``."""
        return self.primitive.replace("-", "_")

    @property
    def unseen(self) -> tuple[str, ...]:
        """The transfer worlds (every world but the training world)."""
        return self.worlds[1:]


LOSS_WINDOW = 5_000
"""Final actor and critic losses are the mean over this many last update steps."""


@dataclass(frozen=True)
class TrainingSummary:
    """One run's table 4 figures."""

    name: str
    algo: str
    preset: str
    seed: int
    state: str
    steps_done: int
    total_steps: int
    max_avg_reward: float
    max_episode_reward: float
    best_eval_reward: float
    best_step: int
    final_actor_loss: float
    final_critic_loss: float
    drove_to_goal: bool
    """Whether some evaluation (without crashing) reached the goal in at least half its episodes."""
    collided_share: float
    """Share of the training episodes (exploration noise on) that ended in a collision."""


def max_average_reward(rewards: np.ndarray, window: int = AVERAGE_WINDOW) -> float:
    """Best mean of ``window`` consecutive episodes (the mean of all when the run has fewer).

    ``episodes.csv``'s running ``average_reward`` is not used: over its first episodes it averages
    fewer than ``window``, so its maximum is often one lucky warm-up episode.
    """
    if len(rewards) < window:
        return float(np.mean(rewards))
    return float(np.max(np.convolve(rewards, np.ones(window) / window, mode="valid")))


def final_mean(losses: np.ndarray) -> float:
    """Mean of the last ``LOSS_WINDOW`` logged losses (NaN before the first update)."""
    tail = losses[-LOSS_WINDOW:]
    tail = tail[~np.isnan(tail)]
    return float(tail.mean()) if len(tail) else float("nan")


def summarize_training(run_dir: Path, metrics: dict[str, dict[str, np.ndarray]]) -> TrainingSummary:
    """Table 4 figures of ``run_dir`` from its ``metrics`` (``read_metrics`` of ``run_dir/metrics``)."""
    match = RUN_NAME.match(run_dir.name)
    config = json.loads((run_dir / "config.json").read_text())
    status = json.loads((run_dir / "status.json").read_text())
    episodes, evaluations, steps = metrics["episodes"], metrics["evaluations"], metrics["steps"]
    best = int(np.argmax(evaluations["mean_reward"]))
    return TrainingSummary(
        name=run_dir.name, algo=match["algo"], preset=match["preset"], seed=int(match["seed"]),
        state=str(status.get("state")), steps_done=int(steps["step"][-1]) if len(steps["step"]) else 0,
        total_steps=int(config["total_steps"]),
        max_avg_reward=max_average_reward(episodes["reward"]),
        max_episode_reward=float(np.max(episodes["reward"])),
        best_eval_reward=float(evaluations["mean_reward"][best]), best_step=int(evaluations["step"][best]),
        final_actor_loss=final_mean(steps["actor_loss"]),
        final_critic_loss=final_mean(steps["critic_loss"]),
        drove_to_goal=bool(np.any((evaluations["success_rate"] >= 0.5) & (evaluations["collision_rate"] == 0))),
        collided_share=float(np.mean(episodes["collided"])),
    )


CURVE_COLUMNS = ("step", "mean_reward", "success_rate", "collision_rate")
"""The evaluation columns kept per run: its learning curve."""


def curve_of(evaluations: dict[str, np.ndarray]) -> dict[str, list[float]]:
    return {column: evaluations[column].tolist() for column in CURVE_COLUMNS}


@dataclass
class Archive:
    """An earlier report's per-run numbers (its JSON), standing in for run directories that are gone."""

    summaries: dict[str, TrainingSummary] = field(default_factory=dict)
    curves: dict[str, dict[str, list[float]]] = field(default_factory=dict)
    transfers: dict[str, dict] = field(default_factory=dict)
    baseline: dict | None = None
    shifts: dict[str, dict[str, float] | None] = field(default_factory=dict)

    @classmethod
    def load(cls, path: Path | None) -> Archive:
        """The archive in ``path``; empty when there is none yet."""
        if path is None or not path.is_file():
            return cls()
        try:
            data = json.loads(path.read_text())
            return cls(summaries={entry["name"]: TrainingSummary(**entry) for entry in data["training"]},
                       curves=data.get("curves", {}), transfers=data["transfer"], baseline=data.get("baseline"),
                       shifts=data.get("shift", {}))
        except (ValueError, KeyError, TypeError) as error:
            raise SystemExit(f"cannot read the archive {path} ({error!r}): expected the JSON an earlier report "
                             "wrote; pass --archive none to build the report from the run directories alone") from None


@dataclass
class Runs:
    """The runs a report counts: finished run directories, and the archived runs none of them replaces."""

    summaries: list[TrainingSummary]
    directories: dict[str, Path]
    """The finished runs whose directory is here (their actors can be tested)."""
    curves: dict[str, dict[str, list[float]]]
    """Learning curves of the runs that have one (a directory, or an archived curve)."""
    in_progress: list[str]
    """Run directories still training, described; they count only once finished."""


def gather_runs(run_dirs: dict[str, Path], archive: Archive) -> Runs:
    summaries, curves = dict(archive.summaries), dict(archive.curves)
    directories, in_progress = {}, []
    for name, directory in run_dirs.items():
        metrics = read_metrics(directory / "metrics")  # steps.csv has a row per step: read it once
        summary = summarize_training(directory, metrics)
        if summary.state != "finished":  # a run in progress would count a half-trained actor
            in_progress.append(f"{name} ({summary.state} at step {summary.steps_done} of {summary.total_steps})")
            continue
        summaries[name], curves[name], directories[name] = summary, curve_of(metrics["evaluations"]), directory
    return Runs([summaries[name] for name in sorted(summaries)], directories,
                {name: curves[name] for name in sorted(summaries) if name in curves}, in_progress)
