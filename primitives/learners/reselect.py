"""Choose a finished run's actor again, by another rule, among the actors it evaluated: no retraining.

The rule that picks ``RUN/best`` (``LearnerConfig.select_by``) only reads the evaluations, so applying
another rule to a finished run's ``metrics/evaluations.csv`` picks what a run trained with that rule would
have kept. The run must have kept every evaluated actor (``--keep-evaluated-actors true``). The chosen actor
is evaluated again on the run's own evaluation episodes, which must give the logged mean reward (else the
env or the code changed since the run trained, and nothing is written); then it becomes ``best/actor.pt``,
its evaluation ``best/evaluation.json`` (and status.json's ``best``) and the rule the config's ``select_by``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from primitives.atomic import atomic_write_json
from primitives.learners.actor_file import load_actor, save_actor
from primitives.learners.config import SELECTIONS, RunConfig
from primitives.learners.env_worker import make_run_env
from primitives.learners.evaluation import evaluate, evaluation_seeds, is_better
from primitives.runs.layout import RunLayout
from primitives.runs.metrics import read_metrics
from primitives.runs.status import is_finished

REWARD_TOLERANCE = 1e-4
"""How far the re-evaluated mean reward may lie from the logged one (the CSV keeps six decimals)."""


def choose(evaluations: dict[str, np.ndarray], select_by: str) -> dict[str, Any]:
    """The row of ``evaluations`` (``read_metrics``'s columns) that the rule ``select_by`` keeps."""
    best = None
    for i, step in enumerate(evaluations["step"]):
        row = {key: float(evaluations[key][i]) for key in ("mean_reward", "success_rate", "collision_rate")}
        if is_better(row, best, select_by):
            best = {**row, "step": int(step)}
    if best is None:
        raise ValueError("the run logged no evaluation to choose from")
    return best


def reselect(run_dir: str | Path, select_by: str) -> dict[str, Any]:
    """Make the actor that ``select_by`` keeps among ``run_dir``'s evaluated actors its best; its evaluation."""
    if select_by not in SELECTIONS:
        raise ValueError(f"select_by {select_by!r} is not one of {', '.join(SELECTIONS)}")
    layout = RunLayout(Path(run_dir))
    if not is_finished(layout):
        raise ValueError(f"run {layout.root} is not finished (status.json); choose among a finished run's actors")
    data = json.loads(layout.config.read_text(encoding="utf-8"))
    if data.get("algo") not in ("td3", "ddpg"):
        raise ValueError(f"run {layout.root} trained {data.get('algo')!r}; reselect reads TD3 and DDPG runs")
    config = RunConfig.from_dict(data)
    hp = config.hyperparameters
    if hp.average_actors_over > 0.0:
        raise ValueError(f"run {layout.root}'s actor is the average of its late actors (average_actors_over "
                         f"{hp.average_actors_over}), not one of its evaluated actors")
    chosen = choose(read_metrics(layout.metrics)["evaluations"], select_by)
    actor_path = layout.evaluated_actor(chosen["step"])
    if not actor_path.is_file():
        raise FileNotFoundError(f"{actor_path} is missing: the run kept its best actor only; train with "
                                "--keep-evaluated-actors true to choose among its actors afterwards")
    actor = load_actor(actor_path).eval()
    env = make_run_env(config)
    try:
        result = evaluate(actor, env, evaluation_seeds(hp.seed, hp.eval_episodes), chosen["step"])
    finally:
        env.close()
    if not math.isclose(result.mean_reward, chosen["mean_reward"], rel_tol=0.0, abs_tol=REWARD_TOLERANCE):
        raise ValueError(f"the actor of step {chosen['step']} scores {result.mean_reward:.6f} on the run's "
                         f"evaluation episodes now, {chosen['mean_reward']:.6f} when it trained: the env or the "
                         "code changed since; nothing was written")
    save_actor(actor, layout.best_actor)
    atomic_write_json(layout.best_evaluation, result.to_dict())
    # config.json's and status.json's times are the run's start and end (the reports' wall time): kept
    status = json.loads(layout.status.read_text(encoding="utf-8"))
    _rewrite(layout.config, replace(config, hyperparameters=hp.replace(select_by=select_by)).to_dict())
    _rewrite(layout.status, {**status, "best": result.to_dict()})
    return result.to_dict()


def _rewrite(path: Path, data: dict[str, Any]) -> None:
    """``data`` into the JSON file ``path``, its access and modification times as they were."""
    times = path.stat()
    atomic_write_json(path, data)
    os.utime(path, ns=(times.st_atime_ns, times.st_mtime_ns))
