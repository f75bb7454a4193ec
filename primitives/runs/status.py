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
