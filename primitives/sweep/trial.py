"""One trial of a sweep: which run it is, where its run directory lives, and its run config.

A trial's Tune config is ``{"algo", "preset", "seed", "search": {name: value}}``; when a dimension
is sampled, its Tune trial id's index tells apart the draws. Its run directory is
``RUNS_ROOT/<algo>-<preset>-s<seed>[-<name><value>...][-t<index>]``, an ordinary run directory that
``primitives train --resume``, ``primitives export`` and the report read unchanged.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primitives.learners.catalog import learner
from primitives.sweep.config import SweepConfig


def _label(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, tuple | list):
        return "x".join(str(v) for v in value)
    return str(value)


@dataclass(frozen=True)
class Trial:
    """One run of a sweep.

    Attributes:
        algo: the learner.
        preset: the primitive's preset the hyperparameters start from.
        seed: the run's seed.
        search: the searched hyperparameters' values in this run.
        index: the trial's index when a dimension is sampled (it tells apart draws), else None.
    """

    algo: str
    preset: str
    seed: int
    search: dict[str, Any]
    index: int | None = None

    @classmethod
    def from_tune(cls, config: dict[str, Any], index: int | None = None) -> Trial:
        """The trial a Tune config describes (``index``: see ``trial_index``, for sweeps that sample)."""
        search = {k: tuple(v) if isinstance(v, list) else v for k, v in config.get("search", {}).items()}
        return cls(config["algo"], config["preset"], int(config["seed"]), search, index)

    @property
    def name(self) -> str:
        """The run directory's name, e.g. ``td3-thesis-s0`` or ``td3-tuned-s1-actor_lr0.0003``."""
        parts = [f"{self.algo}-{self.preset}-s{self.seed}"]
        parts += [f"{name}{_label(value)}" for name, value in sorted(self.search.items())]
        if self.index is not None:
            parts.append(f"t{self.index}")
        return "-".join(parts)

    def run_config(self, sweep: SweepConfig) -> Any:
        """The run config ``primitives train`` would resolve for this trial."""
        overrides = {k: tuple(v) if isinstance(v, list) else v for k, v in {**sweep.overrides, **self.search}.items()}
        return learner(self.algo).resolve(
            sweep.primitive, self.preset, world=sweep.world, max_episode_steps=sweep.max_episode_steps,
            env_kwargs=sweep.env_kwargs, **overrides, seed=self.seed,
        )


def trial_index(trial_id: str) -> int:
    """The sweep-wide index in a Tune trial id (``"6a3f1_00003"`` -> 3); it tells apart the draws of a sampled space."""
    return int(trial_id.rsplit("_", 1)[-1])


def check_same_run(run_dir: Path, config: Any) -> None:
    """Refuse a run directory that holds a run of another config than this trial's."""
    saved = json.loads((run_dir / "config.json").read_text(encoding="utf-8"))
    wanted = json.loads(json.dumps(config.to_dict()))
    differing = sorted(k for k in set(saved) | set(wanted) if saved.get(k) != wanted.get(k))
    if "hyperparameters" in differing:
        hp_saved, hp_wanted = saved.get("hyperparameters", {}), wanted["hyperparameters"]
        differing.remove("hyperparameters")
        differing += sorted(k for k in hp_wanted if hp_saved.get(k) != hp_wanted[k])
    if differing:
        raise ValueError(
            f"{run_dir} holds a run of another config (differs in: {', '.join(differing)}); the sweep file changed "
            "since this run started: restore with the original file, or start a new sweep under another name"
        )


__all__ = ["Trial", "check_same_run", "trial_index"]
