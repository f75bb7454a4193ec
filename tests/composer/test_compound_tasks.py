"""Tasks that chain different primitives: maneuver goals in task files, their hand-offs and their runs."""

import math

import pytest

from composer import TaskRunner, check_chaining, load_task, parse_task, shipped_tasks
from composer.skill import skills_for

COMPOUND = ("l-corridor", "s-bend", "box-pass", "dead-end")


def _task(steps: str, extra: str = "") -> str:
    return f'name = "t"\n{extra}\n[world]\nname = "boundary-free"\n\n{steps}'


TURN_THEN_REVERSE = """
[[step]]
primitive = "turn"
goal = { heading = 60 }
until = { timeout = 200 }

[[step]]
primitive = "reverse"
goal = { distance = 1.0 }
until = { timeout = 200 }
"""


def test_maneuver_goals_are_parsed_into_commands_and_bad_values_refused_by_line():
    task = parse_task(_task(TURN_THEN_REVERSE), "t.toml")
    turn, reverse = task.steps
    assert (turn.goal.kind, turn.goal.maneuver, turn.goal.command) == ("maneuver", "turn", pytest.approx(math.pi / 3))
    assert reverse.goal.command == 1.0 and turn.until.finished and reverse.until.finished
    bad = _task('[[step]]\nprimitive = "turn"\ngoal = { heading = 200 }\nuntil = { timeout = 100 }\n\n'
                '[[step]]\nprimitive = "reverse"\ngoal = { ahead = 1.0 }\nuntil = { timeout = 100 }\n\n'
                '[[step]]\nprimitive = "stop"\ngoal = { within = 0.5 }\nuntil = { reached = 0.3, timeout = 100 }\n')
    with pytest.raises(ValueError) as error:
        parse_task(bad, "bad.toml")
    message = str(error.value)
    assert "bad.toml:8: step 1: turn goal: heading = 200 is out of range: heading = ±30 to ±120 deg" in message
    assert "bad.toml:13: step 2: reverse needs goal = { distance = 0.5 to 3 m" in message
    assert "step 3: until.reached is a radius around a goal point" in message


def test_the_chaining_check_refuses_a_turn_at_speed_handing_over_to_a_reverse_that_needs_rest():
    no_wait = _task(TURN_THEN_REVERSE, "[switch]\nmax_wait = 0\n")
    report = check_chaining(parse_task(no_wait, "t.toml"))
    (broken,) = report.broken
    assert (broken.step, broken.condition.quantity) == (1, "speed") and broken.low >= 0.2
    with pytest.raises(ValueError, match="step 2 'step-2': speed <= 0.1 .*fails"):
        report.raise_if_broken(parse_task(no_wait, "t.toml"))
    # braking at the hand-off (the default wait) or a stop step in between makes it work
    assert not check_chaining(parse_task(_task(TURN_THEN_REVERSE), "t.toml")).broken
    with_stop = TURN_THEN_REVERSE.replace('[[step]]\nprimitive = "reverse"',
                                          '[[step]]\nprimitive = "stop"\ngoal = { within = 0.5 }\n'
                                          'until = { timeout = 50 }\n\n[[step]]\nprimitive = "reverse"')
    assert not check_chaining(parse_task(_task(with_stop, "[switch]\nmax_wait = 0\n"), "t.toml")).broken


@pytest.mark.parametrize("name", COMPOUND)
def test_the_compound_tasks_ship_and_chain(name):
    assert name in shipped_tasks()
    task = load_task(name)
    assert not check_chaining(task).broken
    assert len({s.primitive for s in task.steps}) >= 2  # each needs more than forward-to-goal


def test_a_compound_task_finishes_with_the_scripted_controllers_and_scores_each_step_by_its_primitive():
    task = load_task("dead-end")
    with TaskRunner(task, skills_for(task, scripted=True)) as runner:
        result = runner.run_episode(0, seed=3)
    assert result.success and not result.collided
    assert [s.outcome for s in result.steps] == ["finished"] * 4
    reverse = result.steps[1]
    assert set(reverse.reward_components) == {"distance", "velocity", "heading", "collision", "finish"}
    assert reverse.arrival == "arrived"


def test_a_compound_tasks_recording_colours_and_labels_each_segment_by_its_primitive(tmp_path):
    from _rrd import entity_values

    from composer import RunRecorder
    from composer.recording import primitive_color

    task = load_task("dead-end")
    path = tmp_path / "dead-end.rrd"
    with RunRecorder(path, name="dead-end") as recorder, \
            TaskRunner(task, skills_for(task, scripted=True), observer=recorder) as runner:
        runner.run_episode(0, seed=3)
    labels = entity_values(path, "/world/trajectory/episode_0", "LineStrips3D:labels")
    colors = entity_values(path, "/world/trajectory/episode_0", "LineStrips3D:colors")
    last = max(labels)
    assert labels[last] == ["1 to-the-end: forward-to-goal@scripted", "2 back-out: reverse@scripted",
                            "3 into-branch: turn@scripted", "4 to-goal: forward-to-goal@scripted"]
    packed = [primitive_color(p) for p in ("forward-to-goal", "reverse", "turn", "forward-to-goal")]
    as_int = [(r << 24) | (g << 16) | (b << 8) | a for r, g, b, a in packed]
    assert colors[last] == as_int and len(set(as_int)) == 3  # one colour per primitive, the same for both legs
    handoffs = entity_values(path, "/world/handoffs/episode_0", "Points3D:labels")
    assert handoffs[max(handoffs)] == ["back-out: reverse@scripted", "into-branch: turn@scripted",
                                       "to-goal: forward-to-goal@scripted"]
