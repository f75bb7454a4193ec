"""The command line that made a benchmark's results, as its report's header quotes it."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path


def made_by(script: str, argv: list[str] | None = None) -> str:
    """``script``'s command with ``argv`` (default: this process's arguments), quoted for a shell, in backticks."""
    given = sys.argv[1:] if argv is None else argv
    return f"`{shlex.join(['.venv/bin/python', f'benchmarks/{Path(script).name}', *given])}`"
