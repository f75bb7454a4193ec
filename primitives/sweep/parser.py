"""Sweep files: TOML in, a validated ``SweepConfig`` out, or every mistake with its line and the expected value.

The format (``sweeps/*.toml`` are examples)::

    name = "thesis-td3-ddpg"          # optional, default: the file's stem
    primitive = "forward-to-goal"     # required: a registered primitive
    algos = ["td3", "ddpg"]           # required: learners
    presets = ["thesis"]              # required: the primitive's presets
    seeds = [0, 1, 2]                 # required: one run per seed
    num_samples = 1                   # optional: draws of the random dimensions per grid point

    [overrides]                       # optional: hyperparameters of every run (any field of every algo's config)
    total_steps = 30000
    eval_every = 2500

    [run]                             # optional: world, max_episode_steps, env = { KEY = VALUE }
    max_episode_steps = 400

    [search]                          # optional: the searched hyperparameters (none: a reproduction)
    actor_lr = { grid = [1e-4, 3e-4] }          # every value
    critic_lr = { loguniform = [1e-5, 1e-3] }   # sampled; also uniform = [lo, hi], randint = [lo, hi),
    batch_size = { choice = [100, 256] }        #   choice = [values]

    [resources]                       # optional
    cpus_per_trial = 1                # CPUs per run (2+: the env steps in a child process)
    max_concurrent = 0                # most runs at once (0: as many as the CPUs allow)

    [scheduler]                       # optional, only with [search]: ASHA early stopping on eval_reward
    kind = "asha"
    grace_period = 10000              # steps before a run can be stopped
    reduction_factor = 3
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from primitives.learners.catalog import LEARNERS, learner
from primitives.registry import get_spec, primitive_names
from primitives.sweep.config import GRID_KINDS, RANDOM_KINDS, SCHEDULERS, Dimension, SchedulerConfig, SweepConfig
from primitives.toml_lines import TomlLines, load_toml

_TOP = ("name", "primitive", "algos", "presets", "seeds", "num_samples", "overrides", "run", "search", "resources",
        "scheduler")
_RUN = ("world", "max_episode_steps", "env")
_RESOURCES = ("cpus_per_trial", "max_concurrent")
_SCHEDULER = ("kind", "grace_period", "reduction_factor")
_KINDS = GRID_KINDS + RANDOM_KINDS
MAX_SWEEP_BYTES = 64 * 1024
"""Largest sweep file read."""


class SweepError(ValueError):
    """A sweep file that cannot run; the message names each bad line and what was expected."""


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


_TYPE_CHECKS = {
    int: (_is_int, "an integer"),
    float: (_is_number, "a number"),
    bool: (lambda v: isinstance(v, bool), "true or false"),
    str: (lambda v: isinstance(v, str), "a string"),
    tuple: (lambda v: isinstance(v, list) and all(_is_int(x) for x in v), "an array of integers"),
}


class _Parser:
    """Collects ``"SOURCE:LINE: message"`` errors while reading a sweep file's data."""

    def __init__(self, text: str, source: str) -> None:
        self.source, self.lines, self.errors = source, TomlLines(text), []

    def error(self, path: tuple, message: str) -> None:
        self.errors.append(f"{self.source}:{self.lines.line(*path)}: {message}")

    def table(self, data: dict, key: str, allowed: tuple | None) -> dict:
        value = data.get(key, {})
        if not isinstance(value, dict):
            self.error((key,), f"{key} must be a table [{key}], got {value!r}")
            return {}
        if allowed is not None:
            for name in value:
                if name not in allowed:
                    self.error((key, name), f"[{key}]: unknown key {name!r}; expected one of: {', '.join(allowed)}")
        return value

    def names(self, data: dict, key: str, known: tuple[str, ...]) -> tuple[str, ...]:
        value = data.get(key)
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            self.error((key,) if key in data else (), f"{'bad' if key in data else 'missing'} field {key!r}; "
                       f"expected {key} = a non-empty array of: {', '.join(known)}")
            return ()
        errors = len(self.errors)
        for name in value:
            if name not in known:
                self.error((key,), f"{key}: unknown {name!r}; expected one of: {', '.join(known)}")
        if len(set(value)) != len(value):
            self.error((key,), f"{key}: {value!r} names one twice; expected each once")
        return tuple(value) if len(self.errors) == errors else ()

    def integer(self, table: dict, key: str, path: tuple, low: int, default: int) -> int:
        if key not in table:
            return default
        value = table[key]
        if not _is_int(value) or value < low:
            self.error(path + (key,), f"{key} must be an integer >= {low}, got {value!r}")
            return default
        return int(value)

    # -- the file ------------------------------------------------------------------------------
    def parse(self, data: dict, default_name: str) -> SweepConfig | None:
        for key in data:
            if key not in _TOP:
                self.error((key,), f"unknown key {key!r}; expected one of: {', '.join(_TOP)}")
        name = data.get("name", default_name)
        if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
            self.error(("name",), f"name must be a non-empty string without '/', got {name!r}")
        primitive = data.get("primitive")
        if primitive not in primitive_names():
            self.error(("primitive",) if "primitive" in data else (),
                       f"{'unknown' if 'primitive' in data else 'missing'} primitive {primitive!r}; "
                       f"expected primitive = one of: {', '.join(primitive_names())}")
            return None
        algos = self.names(data, "algos", tuple(LEARNERS))
        presets = self.names(data, "presets", tuple(get_spec(primitive).presets))
        seeds = data.get("seeds")
        if not isinstance(seeds, list) or not seeds or not all(_is_int(s) and s >= 0 for s in seeds) \
                or len(set(seeds)) != len(seeds):
            self.error(("seeds",) if "seeds" in data else (), f"{'bad' if 'seeds' in data else 'missing'} field "
                       f"'seeds': {seeds!r}; expected seeds = a non-empty array of distinct integers >= 0")
            seeds = []
        num_samples = self.integer(data, "num_samples", (), 1, 1)
        if not algos:  # the hyperparameters' names and types depend on the algorithms
            return None
        fields = self.field_types(algos)
        overrides = self.overrides(data, fields)
        search = self.search(data, fields)
        if num_samples > 1 and not any(d.kind in RANDOM_KINDS for d in search):
            self.error(("num_samples",), f"num_samples = {num_samples} draws nothing: no [search] dimension is "
                       f"sampled; expected 1, or a dimension of kind {', '.join(RANDOM_KINDS)}")
        run = self.table(data, "run", _RUN)
        world = run.get("world")
        if world is not None and not isinstance(world, str):
            self.error(("run", "world"), f"[run]: world must be a string, got {world!r}")
        max_episode_steps = self.integer(run, "max_episode_steps", ("run",), 1, 0) or None
        env_kwargs = run.get("env")
        if env_kwargs is not None and not isinstance(env_kwargs, dict):
            self.error(("run", "env"), f"[run]: env must be an inline table {{ KEY = VALUE }}, got {env_kwargs!r}")
        resources = self.table(data, "resources", _RESOURCES)
        cpus = self.integer(resources, "cpus_per_trial", ("resources",), 1, 1)
        concurrent = self.integer(resources, "max_concurrent", ("resources",), 0, 0)
        scheduler = self.scheduler(data, bool(search))
        if self.errors:
            return None
        sweep = SweepConfig(name, primitive, algos, presets, tuple(seeds), overrides, search, num_samples, world,
                            max_episode_steps, env_kwargs, cpus, concurrent, scheduler, self.source)
        self.resolve_each(sweep)
        return sweep

    def field_types(self, algos: tuple[str, ...]) -> dict[str, dict[str, type]]:
        """Hyperparameter name -> {algo: its type}, for the names every algorithm in ``algos`` has."""
        types = [learner(a).config_type().field_types() for a in algos]
        common = set.intersection(*(set(t) for t in types)) if types else set()
        return {name: {a: t[name] for a, t in zip(algos, types, strict=True)} for name in sorted(common)}

    def value(self, path: tuple, name: str, value: Any, types: dict[str, type], what: str) -> Any:
        for kind in set(types.values()):
            ok, expected = _TYPE_CHECKS[kind]
            if not ok(value):
                self.error(path, f"{what}: {name} must be {expected}, got {value!r}")
                return None
        return tuple(value) if isinstance(value, list) else value

    def unknown_field(self, path: tuple, name: str, fields: dict, what: str) -> bool:
        if name in fields:
            return False
        self.error(path, f"{what}: unknown hyperparameter {name!r} (it must be one of every algorithm in algos); "
                   f"expected one of: {', '.join(fields)}")
        return True

    def overrides(self, data: dict, fields: dict) -> dict[str, Any]:
        values = {}
        for name, value in self.table(data, "overrides", None).items():
            path = ("overrides", name)
            if name == "seed":
                self.error(path, "[overrides]: seed is set by seeds = [...]; expected it there")
            elif not self.unknown_field(path, name, fields, "[overrides]"):
                parsed = self.value(path, name, value, fields[name], "[overrides]")
                if parsed is not None:
                    values[name] = parsed
        return values

    def search(self, data: dict, fields: dict) -> tuple[Dimension, ...]:
        dims = []
        overrides = data.get("overrides", {}) if isinstance(data.get("overrides"), dict) else {}
        for name, spec in self.table(data, "search", None).items():
            path = ("search", name)
            if name == "seed" or name in overrides:
                where = "seeds = [...]" if name == "seed" else "[overrides]"
                self.error(path, f"[search]: {name} is already set by {where}; expected it in one place")
                continue
            if self.unknown_field(path, name, fields, "[search]"):
                continue
            if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in _KINDS:
                self.error(path, f"[search]: {name} = {spec!r}; expected {name} = {{ KIND = [...] }} with KIND one "
                           f"of: {', '.join(_KINDS)}")
                continue
            kind, values = next(iter(spec.items()))
            dim = self.dimension(path + (kind,), name, kind, values, fields[name])
            if dim is not None:
                dims.append(dim)
        return tuple(dims)

    def dimension(self, path: tuple, name: str, kind: str, values: Any, types: dict[str, type]) -> Dimension | None:
        what = f"[search]: {name}.{kind}"
        if not isinstance(values, list) or not values:
            self.error(path, f"{what} must be a non-empty array, got {values!r}")
            return None
        if kind in ("grid", "choice"):
            parsed = [self.value(path, name, v, types, f"[search] {kind}") for v in values]
            return None if any(v is None for v in parsed) else Dimension(name, kind, tuple(parsed))
        kinds = set(types.values())
        wanted = {int} if kind == "randint" else {float}
        if not kinds <= wanted:
            self.error(path, f"{what}: {name} is {'/'.join(sorted(k.__name__ for k in kinds))}; {kind} samples "
                       f"{'integers' if kind == 'randint' else 'floats'}; expected grid or choice for it")
            return None
        ok = len(values) == 2 and all(_is_int(v) if kind == "randint" else _is_number(v) for v in values)
        if not ok or values[0] >= values[1] or (kind == "loguniform" and values[0] <= 0):
            low = " > 0" if kind == "loguniform" else ""
            self.error(path, f"{what} = {values!r}; expected [low{low}, high] with low < high")
            return None
        return Dimension(name, kind, (values[0], values[1]))

    def scheduler(self, data: dict, has_search: bool) -> SchedulerConfig | None:
        if "scheduler" not in data:
            return None
        table = self.table(data, "scheduler", _SCHEDULER)
        kind = table.get("kind", "asha")
        if kind not in SCHEDULERS:
            self.error(("scheduler", "kind"), f"[scheduler]: kind {kind!r}; expected one of: {', '.join(SCHEDULERS)}")
        if not has_search:
            self.error(("scheduler",), "[scheduler]: a sweep without [search] reproduces seeds, which are never "
                       "stopped early; expected no [scheduler], or a [search] table")
        return SchedulerConfig(str(kind), self.integer(table, "grace_period", ("scheduler",), 1, 10_000),
                               self.integer(table, "reduction_factor", ("scheduler",), 2, 3))

    def resolve_each(self, sweep: SweepConfig) -> None:
        """Resolve every (algo, preset) with the overrides and each dimension's first value, as a run would."""
        probe = {d.name: d.values[0] for d in sweep.search}
        for algo in sweep.algos:
            for preset in sweep.presets:
                try:
                    learner(algo).resolve(sweep.primitive, preset, world=sweep.world,
                                          max_episode_steps=sweep.max_episode_steps, env_kwargs=sweep.env_kwargs,
                                          **sweep.overrides, **probe)
                except (ValueError, TypeError, KeyError) as error:
                    path = ("run",) if "world" in str(error) or "env" in str(error) else ("overrides",)
                    self.error(path, f"{algo} {preset}: {error}")


def parse_sweep(text: str, source: str = "<sweep>", default_name: str = "sweep") -> SweepConfig:
    """Validate a sweep file's text; raises ``SweepError`` naming every bad line and the expected value."""
    data = load_toml(text, source, MAX_SWEEP_BYTES, "a sweep file", SweepError)
    parser = _Parser(text, source)
    sweep = parser.parse(data, default_name)
    if parser.errors or sweep is None:
        raise SweepError("\n".join(parser.errors))
    return sweep


def load_sweep(path: str | Path) -> SweepConfig:
    """Read and validate a sweep file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"sweep file {path} does not exist; expected a TOML file such as "
                                "sweeps/tuned_seeds.toml")
    return parse_sweep(path.read_text(encoding="utf-8"), str(path), path.stem)


__all__ = ["SweepError", "load_sweep", "parse_sweep"]
