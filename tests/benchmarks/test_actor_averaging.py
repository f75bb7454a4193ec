"""The averaging benchmark rebuilds the actor training keeps, finds the best-rule actor, and counts seeds at table 5."""

import json

import numpy as np
import pytest
import torch
from actor_averaging import SIDE_CASES, averaged_actor, tables
from checkpoint_spread import best_rule_step
from skill_report import WORLDS

from primitives.learners import resolve_config, train
from primitives.learners.actor_file import load_actor
from primitives.runs import RunLayout
from primitives.runs.metrics import read_metrics


@pytest.fixture(scope="module")
def averaged_run(tmp_path_factory):
    config = resolve_config(
        "forward-to-goal", "td3", "tuned", max_episode_steps=40, total_steps=200, learning_starts=60,
        eval_every=50, eval_episodes=2, batch_size=16, hidden_dims=(16, 16), buffer_size=500,
        keep_evaluated_actors=True, average_actors_over=0.5)
    root = tmp_path_factory.mktemp("runs") / "averaged"
    train(config, root, progress=False)
    return root


def test_the_rebuilt_average_is_the_actor_training_kept(averaged_run, tmp_path):
    steps = averaged_actor(averaged_run, 0.5, tmp_path / "average.pt")
    assert steps == [100, 150, 200] == json.loads(RunLayout(averaged_run).best_evaluation.read_text())["averaged_steps"]
    rebuilt, kept = load_actor(tmp_path / "average.pt").state_dict(), load_actor(RunLayout(averaged_run).best_actor)
    assert all(torch.equal(value, rebuilt[name]) for name, value in kept.state_dict().items())


def test_the_best_rule_step_is_the_highest_training_evaluation_not_the_average(averaged_run):
    evaluations = read_metrics(RunLayout(averaged_run).metrics)["evaluations"]
    assert best_rule_step(averaged_run) == int(evaluations["step"][np.argmax(evaluations["mean_reward"])])


def test_the_table_counts_the_seeds_at_or_over_table_5():
    results = [{"run": run, "rule": rule, "case": case, "arrive_rate": 1.0, "collision_rate": 0.0,
                "thesis_reward": 238.0 + (run == "s1") + 2.0 * (rule == "average")}
               for run in ("s0", "s1") for rule in ("best", "average") for case in (*WORLDS, *SIDE_CASES)]
    picks = {run: {"best": 25_000, "average": [50_000, 100_000]} for run in ("s0", "s1")}
    text = tables(results, picks, 50, 10)
    assert "| boundary-free | 238.72 | 238.5 (238.0) | 1 of 2 | 240.5 (240.0) | 2 of 2 |" in text
    assert "| s1 | continuous-path | 100% / 0% / 239.0 | 100% / 0% / 241.0 | +2.0 |" in text
