"""rsl-rl-lib's per-iteration scalars, kept in ``RUN/metrics/iterations.jsonl`` beside the shared CSV streams.

rsl-rl-lib 6 reports each iteration through a ``LogWriter``: ``Loss/value``, ``Loss/surrogate``,
``Loss/entropy``, ``Optimizer/learning_rate``, ``Model/mean_policy_std``, ``Performance/*``,
``Training/mean_reward``, ``Training/mean_episode_length`` and the adapter's ``Episode/*`` means.
``IterationLog.writer_factory`` gives rsl-rl-lib a writer that collects one iteration's scalars and
hands them to ``IterationLog.log`` (one JSON line: ``{"step", "iteration", "<tag>": value, ...}``)
and to a callback (the trainer's metrics and progress bar).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rsl_rl.utils import LogWriter

from primitives.atomic import atomic_write_text

ITERATIONS_FILE = "iterations.jsonl"

IterationCallback = Callable[[int, int, dict[str, float]], None]
"""``callback(step, iteration, scalars)`` after each iteration; ``step`` counts environment steps after it."""


class IterationLog:
    """``RUN/metrics/iterations.jsonl``; on resume, the lines past ``resume_step`` are dropped."""

    def __init__(self, metrics_dir: Path, *, resume_step: int | None = None) -> None:
        self.path = Path(metrics_dir) / ITERATIONS_FILE
        self.writer: _IterationWriter | None = None
        """The writer rsl-rl-lib made last (one per ``learn`` call)."""
        kept = []
        if resume_step is not None and self.path.is_file():
            rows = [json.loads(line) for line in self.path.read_text(encoding="utf-8").splitlines() if line.strip()]
            kept = [row for row in rows if int(row["step"]) <= resume_step]
        atomic_write_text(self.path, "".join(json.dumps(row) + "\n" for row in kept))

    def log(self, step: int, iteration: int, scalars: dict[str, float]) -> None:
        """Append one iteration's line."""
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps({"step": int(step), "iteration": int(iteration), **scalars}) + "\n")

    def writer_factory(self, steps_per_iteration: int, callback: IterationCallback) -> Callable[..., LogWriter]:
        """What rsl-rl-lib's runner config takes as ``cfg["logger"]["class_name"]``: ``(log_dir) -> LogWriter``.

        A plain function, so rsl-rl-lib's deep copy of its config keeps pointing at this log.
        """

        def report(step: int, iteration: int, scalars: dict[str, float]) -> None:
            self.log(step, iteration, scalars)
            callback(step, iteration, scalars)

        def make_writer(log_dir: str | None = None) -> LogWriter:
            self.writer = _IterationWriter(report, steps_per_iteration)
            return self.writer

        return make_writer


class _IterationWriter(LogWriter):
    """Gathers one iteration's scalars; a new iteration number (or ``stop``) hands them on."""

    def __init__(self, report: IterationCallback, steps_per_iteration: int) -> None:
        self._report, self._spi = report, steps_per_iteration
        self._iteration: int | None = None
        self._row: dict[str, Any] = {}

    def add_scalar(self, tag: str, scalar_value: float, global_step: int) -> None:
        """Collect ``tag`` of iteration ``global_step``."""
        if tag.endswith("/time"):  # rsl-rl repeats some curves against wall time; steps are our x axis
            return
        if global_step != self._iteration:
            self.flush()
            self._iteration = int(global_step)
        self._row[tag] = float(scalar_value)

    def stop(self) -> None:
        """End of a ``learn`` call: hand on the last iteration."""
        self.flush()

    def flush(self) -> None:
        """Hand on the iteration collected so far (before a checkpoint)."""
        if self._iteration is not None and self._row:
            self._report((self._iteration + 1) * self._spi, self._iteration, self._row)
        self._row = {}
