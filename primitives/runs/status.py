"""``status.json``: where a run stands (running, interrupted, failed, finished) and at which step."""

from __future__ import annotations

import json
from typing import Any

from primitives.atomic import atomic_write_json
from primitives.runs.layout import RunLayout

STATES = ("running", "interrupted", "failed", "finished")
"""``status.json`` ``state`` values: ``interrupted`` and ``failed`` runs can be resumed."""


def write_status(layout: RunLayout, state: str, step: int, **extra: Any) -> None:
    """Write ``{"state", "step", **extra}`` atomically; ``step`` is the last checkpointed step."""
    if state not in STATES:
        raise ValueError(f"status state {state!r} is not one of {STATES}")
    atomic_write_json(layout.status, {"state": state, "step": int(step), **extra})


def read_status(layout: RunLayout) -> dict[str, Any]:
    """The run's status, or a clear error when it is missing or unreadable."""
    if not layout.status.is_file():
        raise FileNotFoundError(f"{layout.status} is missing; is {layout.root} a run directory?")
    try:
        return json.loads(layout.status.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"{layout.status} is not readable JSON: {error}") from error


def is_finished(layout: RunLayout) -> bool:
    """Whether the run has a status.json and it says ``finished`` (a run still going, stopped or absent has not)."""
    return layout.status.is_file() and read_status(layout).get("state") == "finished"


def read_resumable_config(layout: RunLayout, config_type: Any) -> Any:
    """The run config of an unfinished run, via ``config_type.from_dict`` (``RunConfig`` or PPO's).

    A missing config.json raises FileNotFoundError; an unreadable one, or a run that already
    finished, raises ValueError saying so.
    """
    if not layout.config.is_file():
        raise FileNotFoundError(f"{layout.config} is missing; {layout.root} is not a run directory")
    try:
        config = config_type.from_dict(json.loads(layout.config.read_text(encoding="utf-8")))
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise ValueError(f"{layout.config} is not a valid run config: {error}") from error
    status = read_status(layout)
    if status.get("state") == "finished":
        raise ValueError(f"run {layout.root} already finished at step {status.get('step')}; nothing to resume")
    return config
