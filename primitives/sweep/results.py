"""Reading a sweep's results back from its storage path: its config and every trial's run directory.

Needs neither Ray nor torch, so the report and the learning-curve figure read a sweep anywhere its
storage path is mounted.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primitives.runs.layout import RunLayout
from primitives.sweep.config import SweepConfig
from primitives.sweep.trainable import last_evaluation

SWEEP_FILE = "sweep.json"
"""The resolved sweep config, in ``STORAGE/NAME``."""
RUNS_DIR = "runs"
"""The trials' run directories, in ``STORAGE/NAME`` (a filesystem storage path)."""


@dataclass(frozen=True)
class SweepRun:
    """One trial's run directory as it stands.

    Attributes:
        name: the run directory's name (``td3-thesis-s0``).
        root: the run directory.
        config: its ``config.json``.
        state: its ``status.json`` state (running, interrupted, failed, finished).
        step: its last checkpointed step.
        evaluation: its latest evaluation's metrics (``trainable.last_evaluation``; empty: none yet).
    """

    name: str
    root: Path
    config: dict[str, Any]
    state: str
    step: int
    evaluation: dict[str, float]

    @property
    def total_steps(self) -> int:
        """The run's length."""
        return int(self.config["total_steps"])


def read_sweep_config(sweep_dir: str | Path) -> SweepConfig:
    """The ``sweep.json`` of the sweep in ``sweep_dir`` (``STORAGE/NAME``)."""
    path = Path(sweep_dir) / SWEEP_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing; {sweep_dir} is not a sweep's directory (expected STORAGE/NAME "
                                "of a `primitives sweep`)")
    return SweepConfig.from_dict(json.loads(path.read_text(encoding="utf-8")))


def sweep_runs(sweep_dir: str | Path) -> list[SweepRun]:
    """Every run directory of the sweep in ``sweep_dir`` that has begun (config.json written), by name."""
    runs = []
    for root in sorted((Path(sweep_dir) / RUNS_DIR).glob("*/config.json")):
        layout = RunLayout(root.parent)
        status = json.loads(layout.status.read_text(encoding="utf-8")) if layout.status.is_file() else {}
        config = json.loads(layout.config.read_text(encoding="utf-8"))
        runs.append(SweepRun(layout.root.name, layout.root, config, str(status.get("state", "created")),
                             int(status.get("step", 0)), last_evaluation(layout)))
    return runs


__all__ = ["RUNS_DIR", "SWEEP_FILE", "SweepRun", "read_sweep_config", "sweep_runs"]
