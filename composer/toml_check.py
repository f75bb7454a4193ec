"""Reading TOML data while collecting every mistake with its line number and the expected value."""

from __future__ import annotations

from typing import Any

from primitives.toml_lines import TomlLines


def is_number(v: Any) -> bool:
    """An int or float TOML value (a boolean is not a number)."""
    return isinstance(v, int | float) and not isinstance(v, bool)


def is_pair(v: Any) -> bool:
    """A TOML array of two numbers."""
    return isinstance(v, list) and len(v) == 2 and all(is_number(x) for x in v)


class TomlChecker:
    """Collects ``"SOURCE:LINE: message"`` errors for paths into a TOML text (see ``TomlLines``)."""

    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self.lines = TomlLines(text)
        self.errors: list[str] = []

    def error(self, path: tuple, message: str) -> None:
        """Record ``message`` at the line of ``path``."""
        self.errors.append(f"{self.source}:{self.lines.line(*path)}: {message}")

    def unknown_keys(self, table: dict, allowed: tuple, path: tuple, what: str) -> None:
        """An error for every key of ``table`` not in ``allowed``."""
        for key in table:
            if key not in allowed:
                self.error(path + (key,), f"{what}: unknown key {key!r}; expected one of: {', '.join(allowed)}")

    def table(self, data: dict, key: str, path: tuple, what: str) -> dict:
        """``data[key]`` if it is a table (``{}`` when absent), else an error and ``{}``."""
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.error(path + (key,), f"{what} must be a table, got {value!r}")
            return {}
        return value

    def number(self, table: dict, key: str, path: tuple, what: str, low: float, positive: bool = False):
        """``table[key]`` as a float if it is a number >= ``low`` (> when ``positive``), else an error and None."""
        value = table[key]
        ok = is_number(value) and (value > low if positive else value >= low)
        if not ok:
            bound = f"> {low:g}" if positive else f">= {low:g}"
            self.error(path + (key,), f"{what} must be a number {bound}, got {value!r}")
            return None
        return float(value)


__all__ = ["TomlChecker", "is_number", "is_pair"]
