"""Line numbers for TOML keys: ``tomllib`` gives values without positions, so we find them in the text.

A path is a tuple like ``("world", "name")`` or ``("step", 1, "until", "timeout")`` (array-of-tables
entries and inline-array elements are counted from 0). The scanner understands table headers,
``[[array]]`` headers, ``key = value`` lines, dotted keys, inline tables and multi-line arrays,
which is all the task and sweep formats use; ``line`` falls back to the nearest enclosing path it knows.
"""

from __future__ import annotations

import re
import tomllib

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+|\"[^\"]*\")((?:\s*\.\s*(?:[A-Za-z0-9_\-]+|\"[^\"]*\"))*)\s*=")
_INLINE_KEY = re.compile(r"([A-Za-z0-9_\-]+)\s*=")


def _strip_comment(line: str) -> str:
    """The line without a trailing ``# comment`` (a ``#`` inside a string is kept)."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return line[:i]
    return line


def _key_parts(first: str, rest: str) -> tuple[str, ...]:
    parts = [first] + [p for p in re.split(r"\s*\.\s*", rest.strip()) if p]
    return tuple(p.strip('"') for p in parts)


class TomlLines:
    """Where each key, table and array element of a TOML text starts (1-based line numbers)."""

    def __init__(self, text: str) -> None:
        self._lines: dict[tuple, int] = {}
        counts: dict[str, int] = {}
        table: tuple = ()
        open_array: tuple | None = None  # the key of a multi-line array being read, and its depth
        depth = 0
        element = -1
        for number, raw in enumerate(text.splitlines(), start=1):
            line = _strip_comment(raw)
            if open_array is not None:
                element = self._scan_array(line, open_array, number, element)
                depth += line.count("[") - line.count("]")
                if depth <= 0:
                    open_array = None
                continue
            header = _HEADER.match(line)
            if header:
                name = header.group(2).strip().strip('"')
                if header.group(1) == "[[":
                    index = counts.get(name, -1) + 1
                    counts[name] = index
                    table = (name, index)
                else:
                    table = tuple(p.strip('"') for p in name.split("."))
                self._lines.setdefault(table, number)
                continue
            key = _KEY.match(line)
            if not key:
                continue
            path = table + _key_parts(key.group(1), key.group(2))
            self._lines.setdefault(path, number)
            value = line[key.end():]
            if "{" in value:
                for sub in _INLINE_KEY.finditer(value[value.index("{"):]):
                    self._lines.setdefault(path + (sub.group(1),), number)
            if value.strip().startswith("["):
                element = self._scan_array(value, path, number, -1)
                depth = value.count("[") - value.count("]")
                if depth > 0:
                    open_array = path

    def _scan_array(self, text: str, path: tuple, number: int, element: int) -> int:
        """Record the line of every inline table that starts an array element in ``text``."""
        for _ in range(text.count("{")):
            element += 1
            self._lines.setdefault(path + (element,), number)
        return element

    def line(self, *path) -> int:
        """The line of ``path``, or of its nearest enclosing path that appears in the text (else 1)."""
        path = tuple(path)
        while path:
            if path in self._lines:
                return self._lines[path]
            path = path[:-1]
        return 1


def load_toml(text: str, source: str, max_bytes: int, kind: str, error: type[Exception]) -> dict:
    """``text`` parsed as TOML; ``error`` names ``source`` for a text over ``max_bytes`` or one that is not TOML."""
    size = len(text.encode("utf-8"))
    if size > max_bytes:
        raise error(f"{source}: {size} bytes; {kind} holds at most {max_bytes}")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as decode_error:
        raise error(f"{source}: not valid TOML: {decode_error}") from None


__all__ = ["TomlLines", "load_toml"]
