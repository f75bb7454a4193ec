"""The candidate check: a forward-to-goal in every forward-to-goal step of a compound task, the rest shipped."""

from types import SimpleNamespace

import pytest
from candidate_tasks import _where, main, run_task


def test_the_scripted_controller_as_candidate_finishes_a_task_and_its_table_names_the_candidates(tmp_path, capsys):
    row = run_task(("forward-to-goal@scripted", "l-corridor", 1))
    assert row["success_rate"] == 1.0 and row["collision_rate"] == 0.0 and row["failed"] == []
    assert row["mean_steps"] > 0
    main(["forward-to-goal@scripted", "--tasks", "l-corridor", "--episodes", "1", "--jobs", "1",
          "--out", str(tmp_path)])
    text = (tmp_path / "candidate_tasks.md").read_text()
    assert "| forward-to-goal@scripted | 100% / 0% /" in text and "| forward-to-goal | " in text  # shipped beside it


def test_a_bad_candidate_is_refused_before_anything_runs(tmp_path):
    with pytest.raises((ValueError, LookupError, FileNotFoundError)):
        main(["forward-to-goal@999", "--tasks", "l-corridor", "--out", str(tmp_path)])
    assert not (tmp_path / "candidate_tasks.md").exists()


def test_a_failed_episode_names_the_step_that_did_not_finish_and_how_far_it_was():
    done = SimpleNamespace(name="approach", outcome="finished", success=True, final_distance=0.01)
    followed = SimpleNamespace(name="follow", outcome="reached", success=True, final_distance=0.32)
    short = SimpleNamespace(name="to-the-end", outcome="timeout", success=False, final_distance=1.123)
    assert _where([done, followed, short]) == "to-the-end timeout 1.12 m from its goal"
    assert _where([done, followed]) == "collided"
