"""The ``[[step]]`` tables of a task file: primitive, goal, end rule, failure rule and start conditions."""

from __future__ import annotations

from composer.frames import QUANTITIES
from composer.skill import parse_skill_ref
from composer.task import ON_FAILURE, Goal, TaskStep, Until
from composer.toml_check import TomlChecker, is_number, is_pair
from primitives import Condition, get_spec, primitive_names

_STEP = ("name", "primitive", "version", "goal", "until", "on_failure", "start_when")
_UNTIL = ("reached", "timeout", "collision", "finished")
_GOAL_HELP = 'goal = "world", goal = { ahead = METRES } or goal = { point = [X, Y] }'
_OPS = ("<=", ">=", "==")


class StepParser(TomlChecker):
    """Validates the ``[[step]]`` array of a task file (see ``composer.task_parser`` for the format)."""

    def steps(self, data: dict) -> tuple[TaskStep, ...]:
        """Every valid step of ``data["step"]``; the invalid ones leave errors."""
        entries = data.get("step")
        if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
            self.error(("step",), "missing [[step]] tables; expected at least one [[step]] with primitive, goal, until")
            return ()
        steps, seen = [], set()
        for i, entry in enumerate(entries):
            step = self.step(entry, i)
            if step is not None:
                if step.name in seen:
                    self.error(("step", i, "name"),
                               f"step {i + 1}: name {step.name!r} is used twice; expected unique names")
                seen.add(step.name)
                steps.append(step)
        return tuple(steps)

    def step(self, entry: dict, i: int) -> TaskStep | None:
        """Step ``i``, or None after recording what is wrong with it."""
        path, what = ("step", i), f"step {i + 1}"
        errors = len(self.errors)
        self.unknown_keys(entry, _STEP, path, what)
        name = entry.get("name", f"step-{i + 1}")
        if not isinstance(name, str) or not name:
            self.error(path + ("name",), f"{what}: name must be a non-empty string, got {name!r}")
        primitive, version = self.primitive(entry, path, what)
        goal = self.goal(entry, path, what, primitive)
        until = self.until(entry, path, what, maneuver=goal is not None and goal.kind == "maneuver")
        on_failure = entry.get("on_failure", "stop")
        if on_failure not in ON_FAILURE:
            self.error(path + ("on_failure",), f"{what}: on_failure is {on_failure!r}; expected one of: "
                       f"{', '.join(repr(v) for v in ON_FAILURE)}")
        start_when = self.conditions(entry, path, what)
        if len(self.errors) > errors:
            return None
        return TaskStep(name, primitive, goal, until, version, on_failure, start_when, self.lines.line(*path))

    def primitive(self, entry: dict, path: tuple, what: str):
        """The registered primitive's name and the version asked for (``NAME@VERSION`` or ``version``)."""
        ref = entry.get("primitive")
        if not isinstance(ref, str):
            expected = f"primitive = one of: {', '.join(primitive_names())}"
            self.error(path + ("primitive",) if ref is not None else path, f"{what}: "
                       f"{'missing field' if ref is None else 'bad field'} 'primitive'; expected {expected}")
            return "", None
        try:
            name, version = parse_skill_ref(ref)
            get_spec(name)
        except ValueError:
            self.error(path + ("primitive",), f"{what}: unknown primitive {ref!r}; expected one of: "
                       f"{', '.join(primitive_names())}")
            return "", None
        if "version" in entry:
            extra = entry["version"]
            if version is not None:
                self.error(path + ("version",), f"{what}: version given twice ({ref!r} and version = {extra!r}); "
                           "expected one of them")
            elif not isinstance(extra, str | int) or isinstance(extra, bool) or not str(extra):
                self.error(path + ("version",), f"{what}: version must be a string or an integer, got {extra!r}")
            else:
                version = str(extra)
        return name, version

    def goal(self, entry: dict, path: tuple, what: str, primitive: str = "") -> Goal | None:
        """``"world"``, ``{ ahead = M }`` or ``{ point = [X, Y] }``; a maneuver's ``{ KEY = VALUE }``."""
        parameter = get_spec(primitive).goal if primitive else None
        if parameter is not None:
            return self.maneuver_goal(entry, path, what, primitive, parameter)
        if "goal" not in entry:
            self.error(path, f"{what}: missing field 'goal'; expected {_GOAL_HELP}")
            return None
        value, at = entry["goal"], path + ("goal",)
        if value == "world":
            return Goal("world")
        if isinstance(value, dict) and set(value) == {"ahead"} and is_number(value["ahead"]) and value["ahead"] > 0:
            return Goal("ahead", ahead=float(value["ahead"]))
        if isinstance(value, dict) and set(value) == {"point"} and is_pair(value["point"]):
            return Goal("point", point=(float(value["point"][0]), float(value["point"][1])))
        self.error(at, f"{what}: goal is {value!r}; expected {_GOAL_HELP} (ahead > 0)")
        return None

    def maneuver_goal(self, entry: dict, path: tuple, what: str, primitive: str, parameter) -> Goal | None:
        """``{ KEY = VALUE }`` for a maneuver primitive, its value checked against the spec's range."""
        expected = f"goal = {{ {parameter.describe()} }}"
        value = entry.get("goal")
        if not isinstance(value, dict) or set(value) != {parameter.key}:
            where = path + ("goal",) if "goal" in entry else path
            self.error(where, f"{what}: {primitive} needs {expected}, got {value!r}")
            return None
        try:
            command = parameter.parse(value[parameter.key])
        except ValueError as error:
            self.error(path + ("goal", parameter.key), f"{what}: {primitive} goal: {error}")
            return None
        return Goal("maneuver", maneuver=parameter.maneuver, key=parameter.key, written=float(value[parameter.key]),
                    command=command)

    def until(self, entry: dict, path: tuple, what: str, maneuver: bool = False) -> Until | None:
        """The end rule; ``timeout`` is required.

        A maneuver's step ends when it is finished (``reached`` is for goal points).
        """
        if "until" not in entry:
            self.error(path, f"{what}: missing field 'until'; expected until = {{ timeout = STEPS, reached = RADIUS, "
                       "collision = true }} (timeout required)")
            return None
        table, at = entry["until"], path + ("until",)
        if not isinstance(table, dict):
            self.error(at, f"{what}: until must be a table, got {table!r}")
            return None
        self.unknown_keys(table, _UNTIL, at, f"{what} until")
        timeout = table.get("timeout")
        if timeout is None:
            self.error(at, f"{what}: missing field 'until.timeout'; expected a positive integer (env steps)")
        elif not isinstance(timeout, int) or isinstance(timeout, bool) or timeout <= 0:
            self.error(at + ("timeout",),
                       f"{what}: until.timeout must be a positive integer (env steps), got {timeout!r}")
            timeout = None
        reached = table.get("reached")
        if reached is not None and not (is_number(reached) and reached > 0):
            self.error(at + ("reached",), f"{what}: until.reached must be a radius > 0 (m), got {reached!r}")
            reached = None
        if maneuver and reached is not None:
            self.error(at + ("reached",), f"{what}: until.reached is a radius around a goal point; a maneuver's "
                       "step ends by its finish rule (finished = true, the default for it)")
            reached = None
        collision = table.get("collision", True)
        if not isinstance(collision, bool):
            self.error(at + ("collision",), f"{what}: until.collision must be true or false, got {collision!r}")
        finished = table.get("finished", maneuver)
        if not isinstance(finished, bool):
            self.error(at + ("finished",), f"{what}: until.finished must be true or false, got {finished!r}")
        if timeout is None:
            return None
        return Until(int(timeout), None if reached is None else float(reached), bool(collision), bool(finished))

    def conditions(self, entry: dict, path: tuple, what: str) -> tuple[Condition, ...]:
        """The ``start_when`` list of ``{ quantity, op, value }``."""
        items = entry.get("start_when", [])
        if not isinstance(items, list):
            self.error(path + ("start_when",), f"{what}: start_when must be a list of {{ quantity, op, value }}")
            return ()
        out = []
        for k, item in enumerate(items):
            at = path + ("start_when", k)
            if not isinstance(item, dict) or set(item) - {"quantity", "op", "value", "description"}:
                self.error(at, f"{what}: start_when[{k}] is {item!r}; expected {{ quantity, op, value }}")
                continue
            quantity, op, value = item.get("quantity"), item.get("op"), item.get("value")
            if quantity not in QUANTITIES:
                self.error(at, f"{what}: start_when[{k}] quantity {quantity!r}; "
                           f"expected one of: {', '.join(QUANTITIES)}")
            elif op not in _OPS:
                self.error(at, f"{what}: start_when[{k}] op {op!r}; expected one of: {', '.join(_OPS)}")
            elif not is_number(value):
                self.error(at, f"{what}: start_when[{k}] value {value!r}; expected a number")
            else:
                out.append(Condition(quantity, op, float(value), str(item.get("description", ""))))
        return tuple(out)


__all__ = ["StepParser"]
