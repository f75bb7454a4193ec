"""Machine-readable training metrics: three CSV streams in ``RUN/metrics/``, written atomically.

- ``steps.csv``, one row per environment step: step, episode, reward (the step's), critic_loss,
  actor_loss.
- ``episodes.csv``, one row per training episode: episode, step (its last), length, reward,
  average_reward (mean of the last 100 episodes), terminated, truncated, goal_reached, collided.
- ``evaluations.csv``, one row per evaluation: step, mean_reward, std_reward, min_reward,
  max_reward, success_rate, collision_rate, mean_length, best (1 if it became the best).

A loss is empty on a step without that update (the warm-up; the actor every ``policy_delay``).
Rows are kept in memory and appended at each checkpoint by rewriting the file atomically, so a
crash leaves every file whole; rows past the checkpoint a run resumes from are dropped
(``truncate``). These are the thesis's figures 17 to 22: actor loss, critic loss, average reward,
evaluation reward, episode reward and step reward.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from primitives.atomic import atomic_write_text

STREAMS: dict[str, tuple[str, ...]] = {
    "steps": ("step", "episode", "reward", "critic_loss", "actor_loss"),
    "episodes": (
        "episode", "step", "length", "reward", "average_reward", "terminated", "truncated", "goal_reached", "collided",
    ),
    "evaluations": (
        "step", "mean_reward", "std_reward", "min_reward", "max_reward", "success_rate", "collision_rate",
        "mean_length", "best",
    ),
}
"""Stream name -> its columns; every stream has a ``step`` column."""


def _format(value: float | int | bool | None) -> str:
    if value is None:
        return ""
    if isinstance(value, bool | int | np.integer):
        return str(int(value))
    return f"{float(value):.9g}"


class MetricsLog:
    """Rows of the three streams, buffered until ``flush``."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.pending: dict[str, list[str]] = {name: [] for name in STREAMS}

    def path(self, stream: str) -> Path:
        """The CSV file of ``stream``."""
        return self.directory / f"{stream}.csv"

    def log(self, stream: str, *values: float | int | bool | None) -> None:
        """One row of ``stream``, its values in ``STREAMS[stream]`` order."""
        self.pending[stream].append(",".join(_format(v) for v in values))

    def flush(self) -> None:
        """Append the buffered rows to each file (atomically: the whole file is rewritten)."""
        for stream, rows in self.pending.items():
            path = self.path(stream)
            old = path.read_text(encoding="utf-8") if path.is_file() else ",".join(STREAMS[stream]) + "\n"
            if rows or not path.is_file():
                atomic_write_text(path, old + "".join(row + "\n" for row in rows))
            rows.clear()

    def truncate(self, step: int) -> None:
        """Drop buffered rows and file rows whose ``step`` is past ``step`` (resuming from there)."""
        for stream, rows in self.pending.items():
            rows.clear()
            path = self.path(stream)
            if not path.is_file():
                continue
            header, *lines = path.read_text(encoding="utf-8").splitlines()
            column = header.split(",").index("step")
            kept = [line for line in lines if int(line.split(",")[column]) <= step]
            if len(kept) != len(lines):
                atomic_write_text(path, "\n".join([header, *kept]) + "\n")


def read_metrics(directory: str | Path) -> dict[str, dict[str, np.ndarray]]:
    """Every stream as columns: ``{"steps": {"step": array, "reward": array, ...}, ...}`` (NaN where empty)."""
    return MetricsTail(directory).read()


class MetricsTail:
    """Reads the rows appended to a run's streams since its last ``read``, as ``read_metrics`` gives them.

    A flush rewrites a file as its old text plus new rows, so the rows past the bytes already read are the new
    ones; a live viewer reads a long run's steps once each, not once per checkpoint.
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.offsets = dict.fromkeys(STREAMS, 0)

    def read(self) -> dict[str, dict[str, np.ndarray]]:
        """The new rows of every stream as columns (empty arrays where none came)."""
        streams: dict[str, dict[str, np.ndarray]] = {}
        for stream, columns in STREAMS.items():
            path = self.directory / f"{stream}.csv"
            data = b""
            if path.is_file():
                with path.open("rb") as f:
                    f.seek(self.offsets[stream])
                    data = f.read()
            data = data[: data.rfind(b"\n") + 1]  # whole lines only
            lines = data.decode("utf-8").splitlines()
            if self.offsets[stream] == 0:
                lines = lines[1:]  # the header
            self.offsets[stream] += len(data)
            rows = list(csv.reader(lines))
            streams[stream] = {
                name: np.array([float(row[i]) if row[i] else np.nan for row in rows], dtype=np.float64)
                for i, name in enumerate(columns)
            }
        return streams
