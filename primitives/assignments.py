"""``KEY=VALUE`` command-line pairs (``train --env``, ``evaluate --set``) as a dict."""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any


def parse_key_values(pairs: Iterable[str], flag: str, known: Iterable[str] = ()) -> dict[str, Any]:
    """Values are JSON (``7``, ``[1, 2]``, ``true``) or else plain strings; a pair without ``=`` is refused.

    ``flag`` and ``known`` only word the error (``"--set expects KEY=VALUE, ...; known keys: ..."``).
    """
    out: dict[str, Any] = {}
    names = ", ".join(known)
    for pair in pairs:
        key, sep, text = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"{flag} expects KEY=VALUE, got {pair!r}" + (f"; known keys: {names}" if names else ""))
        try:
            out[key] = json.loads(text)
        except json.JSONDecodeError:
            out[key] = text
    return out
