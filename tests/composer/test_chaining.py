import pytest
from _composer_support import build_task, two_leg_task

from composer import check_chaining, load_task
from primitives import Condition


def test_the_shipped_route_chains_and_leaves_speed_to_the_run():
    report = check_chaining(load_task("route"))
    assert not report.broken
    first = [h for h in report.handoffs if h.step == 0]
    assert all(h.verdict == "holds" for h in first)  # at rest, facing the first goal
    assert {h.condition.quantity for h in report.at_run_time} <= {"speed", "goal_bearing"}


def test_a_turn_beyond_the_start_cone_is_flagged_with_the_step_that_cannot_start():
    task = build_task(steps=[
        ("{ ahead = 3.0 }", "{ reached = 0.5, timeout = 200 }", 'name = "up"'),
        ("{ point = [3.0, 3.0] }", "{ reached = 0.5, timeout = 200 }", 'name = "right-turn"')])
    report = check_chaining(task)
    (broken,) = report.broken
    assert (broken.step, broken.step_name, broken.condition.quantity) == (1, "right-turn", "goal_bearing")
    assert broken.low > 0.8  # a 90 degree turn: the goal is never inside the 0.8 rad cone
    with pytest.raises(ValueError, match="task 't' cannot chain: step 2 'right-turn': goal_bearing <= 0.8"):
        report.raise_if_broken(task)


def test_declared_start_conditions_are_checked_against_the_previous_end():
    task = build_task(steps=[
        ("{ ahead = 3.0 }", "{ reached = 0.5, timeout = 200 }", ""),
        ("{ ahead = 3.0 }", "{ reached = 0.5, timeout = 200 }",
         'start_when = [ { quantity = "speed", op = ">=", value = 2.0 }, '
         '{ quantity = "goal_distance", op = "<=", value = 3.6 } ]')])
    report = check_chaining(task)
    verdicts = {(h.source, h.condition.quantity): h.verdict for h in report.handoffs if h.step == 1}
    assert verdicts[("start_when", "speed")] == "fails"  # faster than the car's top speed
    assert verdicts[("start_when", "goal_distance")] == "holds"  # 3 m +- the 0.5 m radius


def test_manifest_initiation_replaces_the_spec_and_after_a_timeout_only_step_little_is_known():
    task = two_leg_task()
    strict = (Condition("speed", "<=", 0.0),)
    report = check_chaining(task, [strict, strict])
    assert [h.verdict for h in report.handoffs] == ["holds", "run time"]
    loose = build_task(steps=[("{ ahead = 3.0 }", "{ timeout = 50 }", ""), ("{ ahead = 3.0 }", "{ timeout = 50 }", "")])
    later = [h for h in check_chaining(loose).handoffs if h.step == 1]
    assert all(h.verdict == "run time" for h in later)
