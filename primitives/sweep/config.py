"""A sweep's resolved configuration: which runs it trains and how Ray Tune schedules them.

``SweepConfig`` is what a sweep file (``primitives.sweep.parser``) says, validated; it is saved as
``STORAGE/NAME/sweep.json`` beside the trials it produced and checked again by ``--resume``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

GRID_KINDS = ("grid",)
"""Search kinds Tune expands into every value (a cross product with the algorithms, presets and seeds)."""
RANDOM_KINDS = ("choice", "uniform", "loguniform", "randint")
"""Search kinds Tune samples ``num_samples`` times (``randint``'s high end is excluded, as in Tune)."""
SCHEDULERS = ("asha",)
"""Early-stopping schedulers a sweep may name."""
METRIC = "eval_reward"
"""The metric a scheduler compares: the mean reward of the trial's latest evaluation (maximised)."""
TIME_ATTR = "step"
"""The scheduler's clock: environment steps at the trial's latest checkpoint."""


@dataclass(frozen=True)
class Dimension:
    """One searched hyperparameter.

    Attributes:
        name: a hyperparameter field of every algorithm in the sweep (``actor_lr``).
        kind: ``grid`` or ``choice`` (``values`` lists them), ``uniform``, ``loguniform`` or ``randint``
            (``values`` is ``(low, high)``).
        values: the grid's or choice's values, or the range's two ends.
    """

    name: str
    kind: str
    values: tuple


@dataclass(frozen=True)
class SchedulerConfig:
    """ASHA early stopping (``ray.tune.schedulers.ASHAScheduler``) on ``eval_reward`` against ``step``.

    Attributes:
        kind: ``"asha"``.
        grace_period: steps every trial runs before it can be stopped.
        reduction_factor: at each rung, the best 1 / ``reduction_factor`` of the trials go on.
    """

    kind: str = "asha"
    grace_period: int = 10_000
    reduction_factor: int = 3


@dataclass(frozen=True)
class SweepConfig:
    """A sweep: every (algorithm, preset, seed, search point) combination is one training run.

    Attributes:
        name: the sweep's name; its results live in ``STORAGE/NAME``.
        primitive: the registered primitive trained, e.g. ``"forward-to-goal"``.
        algos: learners (``td3``, ``ddpg``, ``ppo``).
        presets: the primitive's presets (``thesis``, ``tuned``).
        seeds: one run per seed of each combination.
        overrides: hyperparameters set for every run (field name -> value).
        search: the searched hyperparameters; empty for a reproduction (seeds only).
        num_samples: draws of the random dimensions per grid point (1 without random dimensions).
        world: the world to train in (None: each preset's own).
        max_episode_steps: episode time limit (None: the preset's).
        env_kwargs: extra env arguments (None: the preset's).
        cpus_per_trial: CPUs Ray reserves per run; with 2 or more the env steps in a child process.
        max_concurrent: most runs at once (0: as many as the CPUs allow).
        scheduler: early stopping, or None (never with an empty ``search``).
        source: the file it came from (for messages).
    """

    name: str
    primitive: str
    algos: tuple[str, ...]
    presets: tuple[str, ...]
    seeds: tuple[int, ...]
    overrides: dict[str, Any] = field(default_factory=dict)
    search: tuple[Dimension, ...] = ()
    num_samples: int = 1
    world: str | None = None
    max_episode_steps: int | None = None
    env_kwargs: dict[str, Any] | None = None
    cpus_per_trial: int = 1
    max_concurrent: int = 0
    scheduler: SchedulerConfig | None = None
    source: str = "<sweep>"

    @property
    def is_reproduction(self) -> bool:
        """No search space: the runs are seeds of fixed configurations, never stopped early."""
        return not self.search

    @property
    def has_random(self) -> bool:
        """Whether a dimension is sampled (then run names carry the trial's index)."""
        return any(d.kind in RANDOM_KINDS for d in self.search)

    def trial_count(self) -> int:
        """How many runs the sweep makes."""
        grid = math.prod(len(d.values) for d in self.search if d.kind in GRID_KINDS)
        return len(self.algos) * len(self.presets) * len(self.seeds) * grid * self.num_samples

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (``sweep.json``)."""
        data = dataclasses.asdict(self)
        data["search"] = [{"name": d.name, "kind": d.kind, "values": list(d.values)} for d in self.search]
        for key in ("algos", "presets", "seeds"):
            data[key] = list(data[key])
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SweepConfig:
        """Rebuild from ``to_dict`` output."""
        data = dict(data)
        data["search"] = tuple(Dimension(d["name"], d["kind"], tuple(d["values"])) for d in data["search"])
        data["scheduler"] = SchedulerConfig(**data["scheduler"]) if data["scheduler"] else None
        for key in ("algos", "presets", "seeds"):
            data[key] = tuple(data[key])
        return cls(**data)

    def differences(self, other: SweepConfig) -> list[str]:
        """The fields (``source`` aside) whose values differ from ``other``'s."""
        mine, theirs = (json.loads(json.dumps(c.to_dict())) for c in (self, other))  # tuples and lists alike
        return [key for key in mine if key != "source" and mine[key] != theirs[key]]


__all__ = ["GRID_KINDS", "METRIC", "RANDOM_KINDS", "SCHEDULERS", "TIME_ATTR", "Dimension", "SchedulerConfig",
           "SweepConfig"]
