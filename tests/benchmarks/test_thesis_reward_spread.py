"""The thesis reward's spread over sets of episodes: disjoint sets, their means beside table 5, a clear refusal."""

import sys

import numpy as np
import pytest
from skill_report import THESIS_TABLE_5
from thesis_reward_spread import SCRIPTED, main, measure_set, summaries


def test_each_set_is_its_own_episodes_and_its_rewards_are_the_episodes_of_those_seeds():
    first, second = measure_set((SCRIPTED, "boundary-free", 0, 2)), measure_set((SCRIPTED, "boundary-free", 2, 2))
    again = measure_set((SCRIPTED, "boundary-free", 1, 2))
    assert again["rewards"][0] == pytest.approx(first["rewards"][1])  # episode seed 1 in both
    assert again["rewards"][1] == pytest.approx(second["rewards"][0])  # episode seed 2 in both
    assert first["rewards"] != second["rewards"] and all(first["arrived"])
    assert all(80.0 < a <= 400.0 for a in first["angular"])  # equation 4's sum over 400 steps, mostly +1 at rest


def test_the_summary_counts_sets_over_table_5_and_gives_the_standard_error_of_one_set():
    bar = THESIS_TABLE_5["boundary-free"]
    rng = np.random.default_rng(0)
    results = []
    for k, centre in enumerate((bar - 1.0, bar + 1.0, bar + 2.0)):
        rewards = centre + rng.normal(0.0, 5.0, size=40)
        rewards += centre - rewards.mean()  # each set's mean exactly its centre
        results.append({"skill": "runs/a", "world": "boundary-free", "first_seed": 40 * k, "rewards": list(rewards),
                        "angular": list(rewards * 2.0 + rng.normal(0.0, 1.0, size=40)), "arrived": [True] * 40})
    [row] = summaries(results[::-1])  # the order of the jobs does not matter
    assert row["set_means"] == pytest.approx([bar - 1.0, bar + 1.0, bar + 2.0])
    assert row["sets_over_table_5"] == 2 and row["mean"] == pytest.approx(bar + 2.0 / 3.0)
    everything = np.concatenate([r["rewards"] for r in results])
    assert row["set_standard_error"] == pytest.approx(np.std(everything, ddof=1) / np.sqrt(40))
    assert row["reward_angular_correlation"] > 0.9


def test_a_path_that_is_not_a_run_is_refused_before_anything_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["thesis_reward_spread.py", str(tmp_path), "--out", str(tmp_path / "out")])
    with pytest.raises(SystemExit):
        main()
    assert "is not a run directory" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
