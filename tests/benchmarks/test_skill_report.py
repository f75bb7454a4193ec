"""The skill report's learning table: arrive rates over the training evaluations' reachable goals only."""

import numpy as np
import pytest
from skill_report import _cache_key, _current, blocked_episodes, learning_rows, reachable_arrive_rates

from primitives import get_spec
from primitives.learners import resolve_config, train
from primitives.runs import RunLayout
from primitives.runs.evaluation_trace import EvaluationTrace


@pytest.fixture(scope="module")
def blocked_run(tmp_path_factory):
    """A tiny tuned run on varied-blocked-35 whose 8 evaluation episodes hold blocked and open goals."""
    config = resolve_config(
        "forward-to-goal", "td3", "tuned", max_episode_steps=40, total_steps=200, learning_starts=60,
        eval_every=100, eval_episodes=8, batch_size=16, hidden_dims=(16, 16), buffer_size=500)
    root = tmp_path_factory.mktemp("runs") / "blocked"
    train(config, root, progress=False)
    return root


def test_blocked_episodes_are_those_with_the_front_wall_before_the_goal(blocked_run):
    seeds = EvaluationTrace.load(RunLayout(blocked_run).evaluation_trace(100)).seeds
    env = get_spec("forward-to-goal").make("varied-blocked-35")
    walls = []
    for seed in seeds:
        env.reset(seed=seed)
        walls.append((env.unwrapped.layout.front_wall, env.unwrapped.layout.goal[1]))
    env.close()
    expected = [wall is not None and wall < goal for wall, goal in walls]
    assert blocked_episodes(blocked_run, seeds).tolist() == expected


def test_arrive_rates_leave_the_blocked_episodes_out(blocked_run):
    steps, arrive, held = reachable_arrive_rates(blocked_run)
    assert steps.tolist() == [100, 200]
    trace = EvaluationTrace.load(RunLayout(blocked_run).evaluation_trace(200))
    blocked = blocked_episodes(blocked_run, trace.seeds)
    outcomes = np.array(trace.outcomes)
    assert blocked.any() and not blocked.all()  # run seed 0's evaluation seeds draw both kinds
    assert arrive[-1] == pytest.approx(np.mean(outcomes[~blocked] == "arrived"))
    assert held[-1] == pytest.approx(np.mean(outcomes[blocked] != "collided"))
    row = learning_rows("tiny", [blocked_run])[0]
    assert row[:3] == ["tiny", "blocked", "200"]
    assert row[5] == "never" or int(row[5]) in (100, 200)


def test_the_cache_forgets_results_of_runs_that_are_gone_or_whose_actor_changed(blocked_run, tmp_path):
    import shutil

    moved = tmp_path / "moved"
    shutil.copytree(blocked_run, moved)
    jobs = {name: (str(run), "training", "training", {}, 3) for name, run in (("kept", blocked_run), ("moved", moved))}
    stored = {_cache_key(job): {"name": name} for name, job in jobs.items()}
    stored[_cache_key((None, "training", "training", {}, 3))] = {"name": "scripted"}
    assert sorted(r["name"] for r in _current(stored).values()) == ["kept", "moved", "scripted"]
    best = RunLayout(moved).best_actor
    best.write_bytes(best.read_bytes() + b"retrained")
    assert sorted(r["name"] for r in _current(stored).values()) == ["kept", "scripted"]
    shutil.rmtree(moved)
    assert sorted(r["name"] for r in _current(stored).values()) == ["kept", "scripted"]
