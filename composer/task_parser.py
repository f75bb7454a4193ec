"""Task files: TOML in, a validated ``Task`` out, or every mistake with its line and the expected value.

The format::

    name = "route"                        # optional, default: the file's stem
    description = "one line"              # optional

    [world]
    name = "continuous-path"              # required: a registered world
    goal_distance = 4.0                   # optional world overrides: goal_distance (m or [lo, hi]),
                                          #   start, start_jitter ([x, y] m), yaw_jitter (rad),
                                          #   goal_advance (m), start_speed (m/s, rolling start)
    goal_radius = 0.5                     # optional env options: goal_radius, lidar_noise_std,
                                          #   lidar_dropout
    walls = [ { center = [0.0, 3.0], half_extents = [1.2, 0.05] } ]   # optional: the world's walls
                                          #   replaced by these boxes (m, episode frame at the
                                          #   nominal start, +y along the path)

    [guard]                               # optional, see composer.guard.GuardConfig
    enabled = true
    time_to_collision = 0.6

    [switch]                              # optional, see composer.switch.SwitchConfig
    max_delta = 0.2
    max_wait = 25

    [[step]]                              # one or more, run in order
    name = "leg-1"                        # optional, default "step-N"
    primitive = "forward-to-goal"         # required; "NAME@VERSION" or a separate version = "..."
    goal = { ahead = 3.0 }                # required: "world", { ahead = M } or { point = [X, Y] };
                                          #   a maneuver's own: turn { heading = DEG }, reverse
                                          #   { distance = M }, stop { within = M } (its spec's range)
    until = { reached = 0.5, timeout = 200, collision = true }   # timeout required; finished = true
                                          #   ends it by its primitive's finish rule (a maneuver's default)
    on_failure = "stop"                   # optional: "stop" (default) or "continue"
    start_when = [ { quantity = "speed", op = "<=", value = 0.3 } ]   # optional extra start conditions
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from composer.guard import GuardConfig
from composer.switch import SwitchConfig
from composer.task import Task, task_path
from composer.task_steps import StepParser
from composer.toml_check import is_number, is_pair
from envs import WORLDS, Wall
from primitives.toml_lines import load_toml

_TOP = ("name", "description", "world", "guard", "switch", "step")
_OVERRIDES = {"goal_distance": "range", "start": "pair", "start_jitter": "pair", "yaw_jitter": "number",
              "goal_advance": "number", "start_speed": "number"}
_ENV_OPTIONS = ("goal_radius", "lidar_noise_std", "lidar_dropout")


class TaskError(ValueError):
    """A task file that cannot run; the message names each bad line and what was expected."""


class _Parser(StepParser):
    """The whole file: top-level keys, ``[world]``, ``[guard]``, ``[switch]`` and the steps."""

    def parse(self, data: dict, default_name: str) -> Task | None:
        self.unknown_keys(data, _TOP, (), "task")
        name = data.get("name", default_name)
        if not isinstance(name, str) or not name:
            self.error(("name",), f"name must be a non-empty string, got {name!r}")
        description = data.get("description", "")
        if not isinstance(description, str):
            self.error(("description",), f"description must be a string, got {description!r}")
        world, env_options = self.world(data)
        guard = self.config(data, "guard", GuardConfig)
        switch = self.config(data, "switch", SwitchConfig)
        steps = self.steps(data)
        if self.errors or world is None:
            return None
        return Task(str(name), world, steps, str(description), env_options, guard, switch, self.source)

    def world(self, data: dict):
        if "world" not in data:
            self.error((), f"missing table [world]; expected [world] with name = one of: {', '.join(WORLDS)}")
            return None, {}
        table = self.table(data, "world", (), "world")
        path = ("world",)
        self.unknown_keys(table, ("name", "walls", *_OVERRIDES, *_ENV_OPTIONS), path, "[world]")
        name = table.get("name")
        if name is None:
            self.error(path, f"[world]: missing field 'name'; expected one of: {', '.join(WORLDS)}")
            return None, {}
        if name not in WORLDS:
            self.error(path + ("name",), f"[world]: unknown world {name!r}; expected one of: {', '.join(WORLDS)}")
            return None, {}
        overrides: dict[str, Any] = {}
        for key, kind in _OVERRIDES.items():
            if key not in table:
                continue
            value = table[key]
            if kind == "range" and is_number(value):
                overrides[key] = float(value)
            elif kind in ("range", "pair") and is_pair(value):
                overrides[key] = (float(value[0]), float(value[1]))
            elif kind == "number" and is_number(value):
                overrides[key] = float(value)
            else:
                expected = {"range": "a number or [low, high]", "pair": "[x, y]", "number": "a number"}[kind]
                self.error(path + (key,), f"[world]: {key} must be {expected}, got {value!r}")
        if "walls" in table:
            walls = self.walls(table["walls"], path + ("walls",))
            if walls is not None:
                overrides.update(walls=walls, corridor=None)
        env_options = {}
        for key in _ENV_OPTIONS:
            if key in table:
                value = self.number(table, key, path, f"[world]: {key}", 0.0, positive=key == "goal_radius")
                if value is not None:
                    env_options[key] = value
        try:
            return WORLDS[name].with_overrides(**overrides), env_options
        except ValueError as error:
            self.error(path, f"[world]: {error}")
            return None, {}

    def walls(self, value, path: tuple) -> tuple[Wall, ...] | None:
        """``[ { center = [X, Y], half_extents = [HX, HY] }, ... ]`` as walls, or None after the errors."""
        expected = "a list of { center = [X, Y], half_extents = [HX, HY] } (metres, half extents > 0)"
        if not isinstance(value, list):
            self.error(path, f"[world]: walls must be {expected}, got {value!r}")
            return None
        walls = []
        for k, entry in enumerate(value):
            ok = (isinstance(entry, dict) and set(entry) == {"center", "half_extents"} and is_pair(entry["center"])
                  and is_pair(entry["half_extents"]) and min(entry["half_extents"]) > 0)
            if not ok:
                self.error(path + (k,), f"[world]: walls[{k}] is {entry!r}; expected {expected}")
                continue
            walls.append(Wall(tuple(map(float, entry["center"])), tuple(map(float, entry["half_extents"]))))
        return tuple(walls) if len(walls) == len(value) else None

    def config(self, data: dict, key: str, cls):
        table = self.table(data, key, (), f"[{key}]")
        fields = cls.__dataclass_fields__
        self.unknown_keys(table, tuple(fields), (key,), f"[{key}]")
        values = {}
        for name, value in table.items():
            if name not in fields:
                continue
            wanted = fields[name].type
            ok = isinstance(value, bool) if wanted == "bool" else (
                isinstance(value, int) and not isinstance(value, bool) if wanted == "int" else is_number(value)
            )
            if not ok:
                expected = {"bool": "true or false", "int": "an integer"}.get(wanted, "a number")
                self.error((key, name), f"[{key}]: {name} must be {expected}, got {value!r}")
            else:
                values[name] = value
        try:
            return cls(**values)
        except ValueError as error:
            self.error((key,), f"[{key}]: {error}")
            return cls()



MAX_TASK_BYTES = 256 * 1024
"""Largest task file read (a 100-step route is about 10 KB)."""
MAX_STEPS = 200
"""Most steps in one task: each writes its own part of the recording on every episode."""


def parse_task(text: str, source: str = "<task>", default_name: str = "task") -> Task:
    """Validate a task file's text; raises ``TaskError`` naming every bad line and the expected value."""
    data = load_toml(text, source, MAX_TASK_BYTES, "a task file", TaskError)
    parser = _Parser(text, source)
    task = parser.parse(data, default_name)
    if parser.errors:
        raise TaskError("\n".join(parser.errors))
    if len(task.steps) > MAX_STEPS:
        raise TaskError(f"{source}: {len(task.steps)} steps; a task holds at most {MAX_STEPS}")
    return task


def load_task(name_or_path: str | Path) -> Task:
    """Read and validate a task file (a path, or the name of a shipped task such as ``"route"``)."""
    path = task_path(name_or_path)
    if path.stat().st_size > MAX_TASK_BYTES:
        raise TaskError(f"{path}: {path.stat().st_size} bytes; a task file holds at most {MAX_TASK_BYTES}")
    return parse_task(path.read_text(encoding="utf-8"), str(path), path.stem)


__all__ = ["TaskError", "load_task", "parse_task"]
