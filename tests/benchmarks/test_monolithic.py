"""The monolithic baseline's world and budget (``benchmarks/monolithic.py``)."""

import json
from dataclasses import replace

import pytest

import primitives
from composer import load_task
from envs.worlds import get_world
from primitives.export import ArtifactStore

assert primitives  # registers every primitive


@pytest.fixture(scope="module")
def monolithic():
    import monolithic

    return monolithic


def test_the_monolithic_world_is_the_tasks_arena_with_its_final_goal_registered_by_name(monolithic):
    task = load_task("l-corridor")
    world = monolithic.task_world(task)
    assert world.goal_point == task.steps[-1].goal.point
    assert world.walls == task.world.walls
    assert get_world("task-l-corridor") == world


def test_a_task_that_ends_in_a_maneuver_has_no_final_point_and_is_refused(monolithic):
    task = load_task("dead-end")
    reverse = next(s for s in task.steps if s.primitive == "reverse")
    ending_in_reverse = replace(task, steps=(*task.steps[:-1], reverse))
    with pytest.raises(ValueError, match="ends with a maneuver goal; a monolithic policy needs a final point"):
        monolithic.task_world(ending_in_reverse)


def test_the_budget_is_the_shipped_training_steps_of_each_primitive_the_task_uses_once(monolithic):
    store = ArtifactStore()

    def steps(name):
        return int(store.manifest(f"{name}@{store.resolve(name)[1]}")["source_run"]["total_steps"])

    task = load_task("s-bend")  # forward-to-goal three times and turn twice: each counted once
    assert monolithic.budget(task) == steps("forward-to-goal") + steps("turn")


def test_a_rerun_keeps_the_monolithic_rows_whose_runs_are_gone_and_only_those(tmp_path):
    import compound_tasks

    previous = tmp_path / "compound_tasks.json"
    rows = [{"task": "s-bend", "agent": "monolithic (s-bend-s0)", "episodes": 50},
            {"task": "dead-end", "agent": "monolithic (dead-end-s0)", "episodes": 50},
            {"task": "box-pass", "agent": "monolithic (box-pass-s0)", "episodes": 20},
            {"task": "s-bend", "agent": "composed", "episodes": 50}]
    previous.write_text(json.dumps({"episodes": 50, "rows": rows}))
    kept = compound_tasks.kept_monolithic(previous, ["s-bend", "dead-end", "box-pass"], 50, measured={"dead-end"})
    assert [r["agent"] for r in kept] == ["monolithic (s-bend-s0)"] and kept[0]["kept"]
    assert compound_tasks.kept_monolithic(tmp_path / "none.json", ["s-bend"], 50, set()) == []
