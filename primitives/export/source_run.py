"""Reading a finished training run (``primitives.runs.RunLayout``) for export."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primitives.runs import RunLayout

CONFIG_KEYS = ("primitive", "algo", "preset", "seed", "total_steps", "world")
"""What an export needs from ``config.json``."""
EVALUATION_KEYS = ("step", "mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate")
"""What an export needs from ``best/evaluation.json``."""


@dataclass(frozen=True)
class FinishedRun:
    """A run directory whose status is ``finished``, with its config and best actor's evaluation.

    Attributes:
        root: the run directory (absolute).
        config: ``config.json``, holding at least ``CONFIG_KEYS``.
        evaluation: ``best/evaluation.json``, holding at least ``EVALUATION_KEYS``.
        actor_path: ``best/actor.pt``.
    """

    root: Path
    config: dict[str, Any]
    evaluation: dict[str, Any]
    actor_path: Path


def _read_json(path: Path, what: str) -> dict[str, Any]:
    if not path.is_file():
        raise FileNotFoundError(f"run has no {what}: {path} is missing")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{what} {path} is not readable JSON: {error}") from error
    if not isinstance(data, dict):
        raise ValueError(f"{what} {path} holds a JSON {type(data).__name__}, expected an object")
    return data


def _require(data: dict[str, Any], keys: tuple[str, ...], path: Path) -> None:
    missing = [key for key in keys if key not in data]
    if missing:
        raise ValueError(f"{path} lacks {', '.join(missing)}; an exportable run records {', '.join(keys)}")


def read_finished_run(run_dir: str | Path) -> FinishedRun:
    """Read ``run_dir``; an unfinished run or a missing or incomplete file raises a clear error."""
    layout = RunLayout(Path(run_dir).resolve())
    if not layout.root.is_dir():
        raise FileNotFoundError(f"run directory {layout.root} does not exist")
    status = _read_json(layout.status, "status")
    state = status.get("state")
    if state != "finished":
        raise ValueError(
            f"run {layout.root} is {state!r} (status.json), expected 'finished'; "
            "export a finished run, or resume this one until it finishes"
        )
    config = _read_json(layout.config, "config")
    _require(config, CONFIG_KEYS, layout.config)
    evaluation = _read_json(layout.best_evaluation, "best evaluation")
    _require(evaluation, EVALUATION_KEYS, layout.best_evaluation)
    if not layout.best_actor.is_file():
        raise FileNotFoundError(f"run {layout.root} has no best actor: {layout.best_actor} is missing")
    return FinishedRun(layout.root, config, evaluation, layout.best_actor)
