"""Running a sweep on Ray Tune: start or join Ray, build or restore the Tuner, run it, read the results.

The sweep's results live in ``STORAGE/NAME``: Tune's experiment state and trial results, the
resolved ``sweep.json``, and (for a filesystem storage path) ``runs/<trial>``, each trial's run
directory. ``run_sweep`` starts a sweep; with ``resume`` it restores an interrupted one
(``Tuner.restore``): trials that finished are kept, unfinished and errored ones resume from their
run directories' checkpoints.
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from primitives.sweep.config import METRIC, TIME_ATTR, SweepConfig
from primitives.sweep.results import RUNS_DIR, SWEEP_FILE, SweepRun, sweep_runs
from primitives.sweep.trial import Trial, trial_index

SWEEP_EXTRA = "sweep"
"""The optional dependency group that installs Ray Tune (``pip install -e '.[sweep]'``)."""
DEFAULT_STORAGE = Path("runs/sweeps")
"""Where sweeps are kept unless ``storage`` says otherwise (relative to the working directory)."""
MIRROR_CACHE = Path.home() / ".cache" / "diffdrive-primitives" / "sweeps"
"""Where a worker keeps the run directories of a sweep stored at an object-store URI."""


class RayMissingError(ValueError):
    """Ray Tune is not installed; the message says which extra installs it."""


def require_ray() -> Any:
    """The ``ray`` module, or ``RayMissingError`` naming the extra to install."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # with verbose=0: Tune prints nothing; TrialLines does
    try:
        import ray
        from ray import tune  # noqa: F401
    except ImportError as error:
        raise RayMissingError(
            f"primitives sweep needs Ray Tune, which is not installed ({error}); install the {SWEEP_EXTRA!r} extra: "
            f".venv/bin/python -m pip install -e '.[{SWEEP_EXTRA}]'"
        ) from None
    return ray


@dataclass
class SweepOptions:
    """How a sweep runs (not what it trains: that is the ``SweepConfig``).

    Attributes:
        storage: a directory (local or shared by every machine) or an object-store URI
            (``s3://bucket/sweeps``); the sweep lives in ``STORAGE/NAME``.
        address: an existing Ray cluster (``auto`` or ``HOST:PORT``); None starts Ray locally.
        resume: restore the interrupted sweep in ``STORAGE/NAME`` instead of starting one.
        cpus: CPUs of a locally started Ray (None: the machine's).
        max_concurrent: most trials at once, over the sweep file's (None: the file's).
        progress_interval: seconds between refreshes of the trial lines.
        callbacks: more Ray Tune callbacks (kept in the experiment state, so they come back on restore).
    """

    storage: str = str(DEFAULT_STORAGE)
    address: str | None = None
    resume: bool = False
    cpus: int | None = None
    max_concurrent: int | None = None
    progress_interval: float = 15.0
    callbacks: list[Any] = field(default_factory=list)


@dataclass(frozen=True)
class SweepOutcome:
    """What a sweep left: its directory, each run as it stands, Tune's state of each trial.

    Attributes:
        sweep_dir: ``STORAGE/NAME``.
        runs: the run directories (empty for an object-store storage: they are Tune checkpoints there).
        trial_states: run name -> ``FINISHED`` (reached its total_steps), ``ERROR``, or ``STOPPED`` (by the
            scheduler, or by an interruption: ``resume`` continues those)
        errors: run name -> the error of each failed trial.
        wall_s: seconds the Tuner ran.
        trial_count: how many trials the sweep makes (an interrupted sweep may not have created all).
    """

    sweep_dir: str
    runs: list[SweepRun]
    trial_states: dict[str, str]
    errors: dict[str, str]
    wall_s: float
    trial_count: int

    @property
    def finished(self) -> int:
        """How many trials' runs reached their ``total_steps``."""
        return sum(state == "FINISHED" for state in self.trial_states.values())

    @property
    def complete(self) -> bool:
        """Every trial of the sweep ran to its ``total_steps``."""
        return self.finished == self.trial_count


def _is_uri(storage: str) -> bool:
    return "://" in storage and not storage.startswith("file://")


def _storage_root(storage: str) -> str:
    if _is_uri(storage):
        return storage.rstrip("/")
    return str(Path(storage.removeprefix("file://")).expanduser().resolve())


def _read_text(path: str) -> str | None:
    import pyarrow.fs

    filesystem, inner = pyarrow.fs.FileSystem.from_uri(path) if _is_uri(path) else (pyarrow.fs.LocalFileSystem(),
                                                                                     path)
    if filesystem.get_file_info(inner).type != pyarrow.fs.FileType.File:
        return None
    with filesystem.open_input_stream(inner) as stream:
        return stream.read().decode("utf-8")


def _write_text(path: str, text: str) -> None:
    import pyarrow.fs

    filesystem, inner = pyarrow.fs.FileSystem.from_uri(path) if _is_uri(path) else (pyarrow.fs.LocalFileSystem(),
                                                                                     path)
    filesystem.create_dir(inner.rsplit("/", 1)[0], recursive=True)
    with filesystem.open_output_stream(inner) as stream:
        stream.write(text.encode("utf-8"))


def _check_saved_sweep(sweep: SweepConfig, sweep_dir: str, resume: bool) -> None:
    """A new sweep needs an unused ``sweep_dir``; a resumed one needs the same sweep there."""
    saved = _read_text(f"{sweep_dir}/{SWEEP_FILE}")
    if not resume:
        if saved is not None:
            raise FileExistsError(
                f"{sweep_dir} already holds sweep {sweep.name!r}; continue it with `primitives sweep {sweep.source} "
                "--resume`, or give the sweep another name (name = ... in the file) or another --storage"
            )
        _write_text(f"{sweep_dir}/{SWEEP_FILE}", json.dumps(sweep.to_dict(), indent=2) + "\n")
        return
    if saved is None:
        raise FileNotFoundError(
            f"no sweep to resume in {sweep_dir} (no {SWEEP_FILE}); start it without --resume"
        )
    changed = sweep.differences(SweepConfig.from_dict(json.loads(saved)))
    if changed:
        raise ValueError(
            f"{sweep.source} differs from the sweep in {sweep_dir} in: {', '.join(changed)}; resume with the file it "
            "started from, or start a new sweep under another name"
        )


def _start_ray(ray: Any, options: SweepOptions) -> None:
    if ray.is_initialized():
        return
    if options.address is not None:
        ray.init(address=options.address, logging_level=logging.WARNING, log_to_driver=True)
    else:
        ray.init(num_cpus=options.cpus or os.cpu_count() or 1, include_dashboard=False,
                 logging_level=logging.WARNING)


def _max_steps(sweep: SweepConfig) -> int:
    searched = [max(d.values) for d in sweep.search if d.name == "total_steps"]
    if searched:
        return int(searched[0])
    return max(Trial(a, p, sweep.seeds[0], {d.name: d.values[0] for d in sweep.search}).run_config(sweep)
               .hyperparameters.total_steps for a in sweep.algos for p in sweep.presets)


def param_space(sweep: SweepConfig) -> dict[str, Any]:
    """Tune's search space: a grid over algorithms, presets, seeds and the grid dimensions; the rest sampled."""
    from ray import tune

    samplers = {"grid": tune.grid_search, "choice": tune.choice, "uniform": lambda v: tune.uniform(*v),
                "loguniform": lambda v: tune.loguniform(*v), "randint": lambda v: tune.randint(*v)}
    return {
        "algo": tune.grid_search(list(sweep.algos)),
        "preset": tune.grid_search(list(sweep.presets)),
        "seed": tune.grid_search(list(sweep.seeds)),
        "search": {d.name: samplers[d.kind](list(d.values)) for d in sweep.search},
    }


class _TrialNamer:
    """Names each Tune trial (and its directory) after its run directory."""

    def __init__(self, sampled: bool) -> None:
        self.sampled = sampled

    def __call__(self, trial: Any) -> str:
        return Trial.from_tune(trial.config, trial_index(trial.trial_id) if self.sampled else None).name


def _build_tuner(sweep: SweepConfig, options: SweepOptions, root: str, sweep_dir: str) -> Any:
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler

    from primitives.sweep.progress import TrialLines
    from primitives.sweep.trainable import run_trial

    mirror = _is_uri(root)
    runs_root = str(MIRROR_CACHE / sweep.name / RUNS_DIR) if mirror else f"{sweep_dir}/{RUNS_DIR}"
    trainable = tune.with_resources(
        tune.with_parameters(run_trial, sweep=sweep.to_dict(), runs_root=runs_root, mirror=mirror),
        {"cpu": sweep.cpus_per_trial},
    )
    if options.resume:
        return tune.Tuner.restore(sweep_dir, trainable, resume_unfinished=True, resume_errored=True)
    scheduler = None
    if sweep.scheduler is not None:
        s = sweep.scheduler
        scheduler = ASHAScheduler(time_attr=TIME_ATTR, metric=METRIC, mode="max", max_t=_max_steps(sweep),
                                  grace_period=s.grace_period, reduction_factor=s.reduction_factor)
    namer = _TrialNamer(sweep.has_random)
    concurrent = options.max_concurrent if options.max_concurrent is not None else sweep.max_concurrent
    tune_config = tune.TuneConfig(num_samples=sweep.num_samples, scheduler=scheduler,
                                  max_concurrent_trials=concurrent or None, trial_name_creator=namer,
                                  trial_dirname_creator=namer)
    run_config = tune.RunConfig(
        name=sweep.name, storage_path=root, verbose=0,
        callbacks=[TrialLines(sweep.name, options.progress_interval), *options.callbacks],
        checkpoint_config=tune.CheckpointConfig(num_to_keep=1),
        failure_config=tune.FailureConfig(max_failures=0),
    )
    return tune.Tuner(trainable, param_space=param_space(sweep), tune_config=tune_config, run_config=run_config)


def run_sweep(sweep: SweepConfig, options: SweepOptions | None = None) -> SweepOutcome:
    """Run ``sweep`` (or, with ``options.resume``, finish it) and return what it left."""
    options = options or SweepOptions()
    ray = require_ray()
    root = _storage_root(options.storage)
    sweep_dir = f"{root}/{sweep.name}"
    _check_saved_sweep(sweep, sweep_dir, options.resume)
    _start_ray(ray, options)
    tuner = _build_tuner(sweep, options, root, sweep_dir)
    started = time.monotonic()
    results = tuner.fit()
    wall = time.monotonic() - started
    states, errors = {}, {}
    for result in results:
        name, metrics = Path(result.path).name, result.metrics or {}
        finished = "step" in metrics and metrics["step"] >= metrics["total_steps"]
        states[name] = "ERROR" if result.error else ("FINISHED" if finished else "STOPPED")
        if result.error:
            errors[name] = str(result.error).strip().splitlines()[-1]
    runs = [] if _is_uri(root) else sweep_runs(sweep_dir)
    return SweepOutcome(sweep_dir, runs, states, errors, wall, sweep.trial_count())


__all__ = ["DEFAULT_STORAGE", "SWEEP_EXTRA", "RayMissingError", "SweepOptions", "SweepOutcome", "param_space",
           "require_ray", "run_sweep"]
