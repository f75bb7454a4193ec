"""Line numbers of the keys of a sweep file: ``tomllib`` gives values without positions, so we find them.

A path is a tuple like ``("seeds",)``, ``("search", "actor_lr")`` or ``("search", "actor_lr", "grid")``.
The scanner knows what a sweep file uses: ``[table]`` headers, ``key = value`` lines and the keys of
an inline table on its line. (``composer.toml_lines`` does the same for task files, with arrays of
tables; ``primitives`` cannot import ``composer``.)
"""

from __future__ import annotations

import re

_HEADER = re.compile(r"^\s*\[\s*([A-Za-z0-9_\-.\" ]+?)\s*\]\s*(#.*)?$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+|\"[^\"]*\")\s*=")
_INLINE_KEY = re.compile(r"([A-Za-z0-9_\-]+)\s*=")


class SweepLines:
    """Where each table, key and inline-table key of a sweep file's text starts (1-based)."""

    def __init__(self, text: str) -> None:
        self._lines: dict[tuple, int] = {}
        table: tuple = ()
        for number, line in enumerate(text.splitlines(), start=1):
            header = _HEADER.match(line)
            if header:
                table = tuple(part.strip().strip('"') for part in header.group(1).split("."))
                self._lines.setdefault(table, number)
                continue
            key = _KEY.match(line)
            if not key:
                continue
            path = table + (key.group(1).strip('"'),)
            self._lines.setdefault(path, number)
            value = line[key.end():]
            if "{" in value:
                for sub in _INLINE_KEY.finditer(value[value.index("{"):]):
                    self._lines.setdefault(path + (sub.group(1),), number)

    def line(self, *path: str) -> int:
        """The line of ``path``, or of the nearest enclosing path found in the text (else 1)."""
        while path:
            if path in self._lines:
                return self._lines[path]
            path = path[:-1]
        return 1


__all__ = ["SweepLines"]
