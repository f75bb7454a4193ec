"""The function Ray Tune runs for each trial: create or resume the trial's run directory, train, report.

Each trial is the same run lifecycle as ``primitives train`` (``learner(algo).trainer_type()``'s
``create`` or ``resume``), so its directory is an ordinary run directory. After each checkpoint
(the first episode end after each evaluation) the trial reports to Tune:

| metric | meaning |
|---|---|
| ``step`` | environment steps at the checkpoint (ASHA's clock) |
| ``total_steps`` | the run's length |
| ``eval_step`` | the step of the latest evaluation |
| ``eval_reward`` | its mean episode reward (ASHA's metric, maximised) |
| ``success_rate``, ``collision_rate`` | its shares of episodes that arrived and that collided |
| ``best_reward`` | the best evaluation's mean reward so far (``best/evaluation.json``) |

Where the run directory lives:

- a filesystem storage path (local or shared by every machine): ``STORAGE/NAME/runs/<trial>``,
  written in place, so a lost worker loses at most the steps since the run's last checkpoint and a
  restored trial resumes from that checkpoint;
- an object-store URI: a local directory on the worker, reported to Tune as the trial's checkpoint
  at each checkpoint (Tune uploads it), and fetched back before a restored trial resumes.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

from primitives.learners.catalog import learner
from primitives.runs.layout import RunLayout
from primitives.sweep.config import SweepConfig
from primitives.sweep.trial import Trial, check_same_run, trial_index


def last_evaluation(layout: RunLayout) -> dict[str, float]:
    """The latest row of ``metrics/evaluations.csv`` and the best reward, as the metrics Tune gets (empty: none)."""
    path = layout.metrics / "evaluations.csv"
    rows = list(csv.DictReader(path.read_text(encoding="utf-8").splitlines())) if path.is_file() else []
    if not rows:
        return {}
    row = rows[-1]
    metrics = {"eval_step": int(float(row["step"])), "eval_reward": float(row["mean_reward"]),
               "success_rate": float(row["success_rate"]), "collision_rate": float(row["collision_rate"])}
    if layout.best_evaluation.is_file():
        metrics["best_reward"] = float(json.loads(layout.best_evaluation.read_text(encoding="utf-8"))["mean_reward"])
    return metrics


class _Reporter:
    """The trainer's callback: one Tune report per new checkpoint (with the run directory, when mirrored)."""

    def __init__(self, layout: RunLayout, total_steps: int, mirror: bool) -> None:
        self.layout, self.total_steps, self.mirror = layout, total_steps, mirror
        self.reported = -1

    def __call__(self, trainer: Any) -> None:
        if trainer.checkpoint_step > 0 and trainer.checkpoint_step != self.reported:
            self.report(trainer.checkpoint_step)

    def report(self, step: int) -> None:
        from ray import tune

        self.reported = step
        metrics = {"step": int(step), "total_steps": self.total_steps, **last_evaluation(self.layout)}
        checkpoint = tune.Checkpoint.from_directory(str(self.layout.root)) if self.mirror else None
        tune.report(metrics, checkpoint=checkpoint)


def run_trial(config: dict[str, Any], *, sweep: dict[str, Any], runs_root: str, mirror: bool) -> None:
    """Train the trial ``config`` names (a Tune function trainable; ``tune.with_parameters`` binds the rest).

    ``sweep`` is ``SweepConfig.to_dict()``; ``runs_root`` holds the trials' run directories;
    ``mirror``: the storage is an object-store URI (see the module docstring).
    """
    os.environ.setdefault("RERUN_ANALYTICS", "0")
    from ray import tune

    from primitives.runs.lifecycle import complete_finished_run
    from primitives.runs.status import read_status

    settings = SweepConfig.from_dict(sweep)
    index = trial_index(tune.get_context().get_trial_id()) if settings.has_random else None
    trial = Trial.from_tune(config, index)
    run_config = trial.run_config(settings)
    layout = RunLayout(Path(runs_root) / trial.name)
    if mirror and not layout.config.is_file() and (checkpoint := tune.get_checkpoint()) is not None:
        checkpoint.to_directory(str(layout.root))
    reporter = _Reporter(layout, run_config.hyperparameters.total_steps, mirror)
    algorithm = learner(trial.algo)
    options = algorithm.options(settings.cpus_per_trial >= 2)
    if layout.config.is_file():
        check_same_run(layout.root, run_config)
        complete_finished_run(layout.root)
        if read_status(layout).get("state") == "finished":  # it finished before the sweep was interrupted
            reporter.report(read_status(layout)["step"])
            return
        trainer = algorithm.trainer_type().resume(layout.root, **options)
    else:
        trainer = algorithm.trainer_type().create(run_config, layout.root, **options)
    trainer.run(progress=False, callback=reporter)
    reporter.report(trainer.step)


__all__ = ["last_evaluation", "run_trial"]
