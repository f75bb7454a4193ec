import pytest
from _composer_support import task_toml

from composer import TaskError, load_task, parse_task, shipped_tasks, transfer_task
from primitives.toml_lines import TomlLines

GOOD = """name = "t"

[world]
name = "continuous-path"
goal_distance = [3.0, 4.0]

[[step]]
name = "one"
primitive = "forward-to-goal"
goal = { ahead = 2.0 }
until = { reached = 0.5, timeout = 100 }

[[step]]
name = "two"
primitive = "forward-to-goal@7"
goal = { point = [0.3, 4.0] }
until = { reached = 0.5, timeout = 100, collision = false }
on_failure = "continue"
start_when = [
  { quantity = "speed", op = "<=", value = 0.4 },
]
"""


def test_a_good_file_parses_into_the_task_it_describes():
    task = parse_task(GOOD, "task.toml")
    assert task.world.name == "continuous-path" and task.world.goal_distance == (3.0, 4.0)
    assert task.world.start_speed == 0.0
    rolling = parse_task(GOOD.replace("goal_distance = [3.0, 4.0]", "goal_distance = [3.0, 4.0]\nstart_speed = 0.4"),
                         "task.toml")
    assert rolling.world.start_speed == 0.4
    one, two = task.steps
    assert (one.goal.kind, one.goal.ahead, one.until.reached, one.until.timeout) == ("ahead", 2.0, 0.5, 100)
    assert (two.version, two.goal.point, two.until.collision, two.on_failure) == ("7", (0.3, 4.0), False, "continue")
    assert two.start_when[0].quantity == "speed" and two.start_when[0].value == 0.4
    assert (one.line, two.line) == (7, 13)


def test_every_shipped_task_loads_and_the_transfer_tasks_match_evaluate():
    assert {"route", "dynamic-goal", "boundary-free", "continuous-path"} <= set(shipped_tasks())
    route = load_task("route")
    assert len(route.steps) >= 3 and all(s.until.reached for s in route.steps)
    for world in ("dynamic-goal", "boundary-free", "continuous-path"):
        shipped, built = load_task(world), transfer_task(world)
        assert shipped.world == built.world and shipped.guard == built.guard
        (a,), (b,) = shipped.steps, built.steps
        assert (a.primitive, a.goal, a.until, a.on_failure) == (b.primitive, b.goal, b.until, b.on_failure)


def _line_of(text, fragment):
    return next(i for i, ln in enumerate(text.splitlines(), 1) if fragment in ln)


@pytest.mark.parametrize(
    ("old", "new", "line_of", "expected"),
    [
        ('primitive = "forward-to-goal@7"', 'primitive = "forward-to-gaol"', "forward-to-gaol",
         "unknown primitive 'forward-to-gaol'; expected one of: forward-to-goal"),
        ('name = "continuous-path"', 'name = "moon"', '"moon"',
         "unknown world 'moon'; expected one of: training, dynamic-goal, boundary-free, continuous-path"),
        ("goal = { ahead = 2.0 }\n", "", "[[step]]",
         "step 1: missing field 'goal'; expected goal = \"world\", goal = { ahead = METRES }"),
        ("until = { reached = 0.5, timeout = 100 }", "until = { reached = 0.5, timeout = -3 }", "timeout = -3",
         "until.timeout must be a positive integer (env steps), got -3"),
        ("until = { reached = 0.5, timeout = 100 }", "until = { reached = 0.5 }", "until = { reached = 0.5 }",
         "missing field 'until.timeout'; expected a positive integer"),
        ('on_failure = "continue"', 'on_failure = "retry"', "retry", "expected one of: 'stop', 'continue'"),
        ('{ quantity = "speed", op = "<=", value = 0.4 }', '{ quantity = "sped", op = "<=", value = 0.4 }', "sped",
         "quantity 'sped'; expected one of: speed, goal_distance, goal_bearing, collided, steps"),
        ("goal = { ahead = 2.0 }", "goal = { ahead = -2.0 }", "ahead = -2.0", "(ahead > 0)"),
        ('name = "one"', 'name = "one"\nspeed = 3', "speed = 3", "step 1: unknown key 'speed'; expected one of:"),
        ("goal_distance = [3.0, 4.0]", "goal_distance = [4.0, 3.0]", "[world]", "goal_distance must be a range"),
        ("goal_distance = [3.0, 4.0]", "goal_distance = [3.0, 4.0]\nstart_speed = 2.0", "[world]",
         "start_speed must be in [0, 1] m/s"),
    ],
)
def test_bad_files_are_refused_naming_the_line_and_the_expected_value(old, new, line_of, expected):
    assert old in GOOD
    text = GOOD.replace(old, new, 1)
    with pytest.raises(TaskError) as caught:
        parse_task(text, "task.toml")
    message = str(caught.value)
    assert f"task.toml:{_line_of(text, line_of)}:" in message, message
    assert expected in message, message


def test_every_mistake_is_reported_at_once_and_syntax_errors_name_their_line():
    text = GOOD.replace('"continuous-path"', '"moon"').replace('"forward-to-goal@7"', '"nope"')
    message = str(pytest.raises(TaskError, parse_task, text, "task.toml").value)
    assert len(message.splitlines()) == 2 and "moon" in message and "nope" in message
    with pytest.raises(TaskError, match=r"task.toml: not valid TOML: .*line 3"):
        parse_task('[world]\nname = "training"\nname = = 3\n', "task.toml")
    with pytest.raises(TaskError, match=r"task.toml:1: missing table \[world\]"):
        parse_task(task_toml().split("[world]")[0], "task.toml")


def test_line_index_finds_dotted_inline_and_multiline_keys():
    lines = TomlLines(GOOD)
    assert lines.line("step", 1, "until", "collision") == 17
    assert lines.line("step", 1, "start_when", 0) == 20
    assert lines.line("step", 0, "nothing", "here") == 7  # falls back to the [[step]] header


def test_a_missing_task_file_lists_the_shipped_ones(tmp_path):
    with pytest.raises(FileNotFoundError, match="shipped task: .*route"):
        load_task(tmp_path / "nope.toml")


def test_oversized_task_files_and_tasks_with_too_many_steps_are_refused(tmp_path):
    leg = ("{ ahead = 1.0 }", "{ reached = 0.5, timeout = 50 }", "")
    many = task_toml(steps=[leg] * 201)
    with pytest.raises(TaskError, match="201 steps; a task holds at most 200"):
        parse_task(many, "many.toml")
    assert len(parse_task(task_toml(steps=[leg] * 200), "fine.toml").steps) == 200
    huge = tmp_path / "huge.toml"
    huge.write_text(task_toml(steps=[leg]) + "# padding\n" * 40_000)
    with pytest.raises(TaskError, match=r"huge.toml: \d+ bytes; a task file holds at most 262144"):
        load_task(huge)
