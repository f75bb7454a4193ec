import math
from dataclasses import replace

import numpy as np
import pytest
from _composer_support import Constant, Seek, Spy, Ticks, build_task, make_skill, two_leg_task

from composer import TaskRunner, transfer_task
from envs import OBS_LAYOUT


def test_a_two_leg_route_switches_at_reached_and_each_leg_runs_in_its_own_frame():
    task = two_leg_task()
    first, second = Spy(Seek()), Spy(Seek())
    ticks = Ticks()
    with TaskRunner(task, [make_skill(first), make_skill(second)], observer=ticks) as runner:
        result = runner.run_episode(0, seed=2)
    one, two = result.steps
    assert (one.outcome, two.outcome) == ("reached", "reached") and result.success
    assert result.total_steps == one.steps + one.wait_steps + two.steps + two.wait_steps
    assert len(first.seen) == one.steps and len(second.seen) == two.steps  # the switch happened at reached
    # each leg starts at its frame's origin with its goal straight up +y, at the leg's length
    for spy in (first, second):
        obs = spy.seen[0]
        np.testing.assert_allclose(obs[OBS_LAYOUT["position"]][:2], 0.0, atol=0.03)  # one step from the origin
        qx, qy, qz, qw = obs[OBS_LAYOUT["orientation"]]
        assert abs(math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)) - math.pi / 2) < 0.35
    assert first.seen[0][OBS_LAYOUT["goal_distance"]][0] == pytest.approx(2.0, abs=0.02)
    # leg 2 starts within 0.5 m of (0, 2) and heads for (0.3, 4)
    assert second.seen[0][OBS_LAYOUT["goal_distance"]][0] == pytest.approx(math.hypot(0.3, 2.0), abs=0.55)
    assert [s.index for s in ticks.starts] == [0, 1] and ticks.starts[1].episode_step == one.steps + one.wait_steps
    start = ticks.starts[0].goal  # world goal of leg 1 is 2 m up the path from the episode's start
    assert np.hypot(*(ticks.starts[1].goal - start)) == pytest.approx(math.hypot(0.3, 2.0), abs=1e-6)


def test_a_switch_rate_limits_the_jump_between_two_skills():
    task = build_task("boundary-free", steps=[
        ("{ ahead = 5.0 }", "{ timeout = 10 }", ""), ("{ ahead = 5.0 }", "{ timeout = 14 }", "")])
    ticks = Ticks()
    skills = [make_skill(Constant(1.0, 0.0), initiation=()), make_skill(Constant(-1.0, 1.0), initiation=())]
    with TaskRunner(task, skills, observer=ticks) as runner:
        runner.run_episode(0, seed=0)
    applied = np.array([t.action for t in ticks.ticks])
    asked = np.array([t.policy_action for t in ticks.ticks])
    np.testing.assert_allclose(applied[:10], [[1.0, 0.0]] * 10)  # the first skill starts unfiltered
    ramp = [[1.0 - 0.2 * k, min(0.2 * k, 1.0)] for k in range(1, 10)]  # 0.2 per step, both components
    np.testing.assert_allclose(applied[10:19], ramp, atol=1e-9)
    np.testing.assert_allclose(applied[19:], [[-1.0, 1.0]] * 5)  # caught up: the new skill passes through
    np.testing.assert_allclose(asked[10:], [[-1.0, 1.0]] * 14)
    assert np.abs(np.diff(applied, axis=0)).max() <= 0.2 + 1e-9


@pytest.mark.parametrize("on_failure", ["stop", "continue"])
def test_a_timeout_ends_a_step_as_declared(on_failure):
    task = build_task(steps=[
        ("{ ahead = 3.0 }", "{ reached = 0.5, timeout = 15 }", f'on_failure = "{on_failure}"'),
        ("{ ahead = 3.0 }", "{ timeout = 5 }", "")])
    with TaskRunner(task, [make_skill(Constant(0.0)), make_skill(Constant(0.0))]) as runner:
        result = runner.run_episode(0, seed=0)
    first = result.steps[0]
    assert (first.outcome, first.steps, first.success) == ("timeout", 15, False)
    if on_failure == "stop":
        assert len(result.steps) == 1 and result.total_steps == 15
    else:  # a step without a reached radius succeeds by running out its timeout
        assert [s.outcome for s in result.steps] == ["timeout", "timeout"] and result.steps[1].success
    assert not result.success


@pytest.mark.parametrize("collision_ends", [True, False])
def test_a_collision_ends_a_step_only_when_declared(collision_ends):
    task = build_task("training", steps=[
        ("{ point = [0.0, 4.5] }", f"{{ timeout = 200, collision = {str(collision_ends).lower()} }}", "")],
        extra="[guard]\nenabled = false\n")
    with TaskRunner(task, [make_skill(Constant(1.0))]) as runner:
        result = runner.run_episode(0, seed=0)
    (step,) = result.steps
    assert result.collided  # full throttle meets the front wall either way
    if collision_ends:
        assert step.outcome == "collided" and step.steps < 200 and not step.success
    else:
        assert step.outcome == "timeout" and step.steps == 200 and step.success


def test_a_step_whose_start_conditions_never_hold_waits_then_fails():
    task = build_task(steps=[("{ ahead = 3.0 }", "{ timeout = 20 }",
                              'start_when = [ { quantity = "speed", op = ">=", value = 0.5 } ]')],
                      extra="[switch]\nmax_wait = 3\n")
    with TaskRunner(task, [make_skill(Seek())]) as runner:
        result = runner.run_episode(0, seed=0)
    (step,) = result.steps
    assert (step.outcome, step.wait_steps, step.steps) == ("not-started", 3, 0)
    assert step.failed_conditions[0].startswith("speed >= 0.5 (is 0.0")


def test_a_one_step_world_goal_task_scores_exactly_as_the_primitives_env_does():
    from primitives.forward_to_goal.env import make_env

    task = transfer_task("continuous-path", episode_steps=60)
    ticks = Ticks()
    with TaskRunner(task, [make_skill(Seek())], observer=ticks) as runner:
        result = runner.run_episode(0, seed=4)
    env = make_env(task.world, terminate_on_collision=False)
    env.reset(seed=4)
    rewards = [env.step(t.action.astype(np.float32))[1] for t in ticks.ticks]
    env.close()
    assert result.total_steps == 60
    assert result.reward == pytest.approx(sum(rewards), abs=1e-3)
    np.testing.assert_allclose([t.reward for t in ticks.ticks], rewards, atol=1e-4)


def test_runner_refuses_skills_that_do_not_match_the_steps():
    task = two_leg_task()
    with pytest.raises(ValueError, match="2 steps but 1 skills"):
        TaskRunner(task, [make_skill(Seek())])
    other = replace(make_skill(Seek()), primitive="turn-in-place")
    with pytest.raises(ValueError, match="runs 'forward-to-goal' but was given skill 'turn-in-place@standin'"):
        TaskRunner(task, [other, other])


def test_each_step_is_scored_by_its_primitives_measure_not_the_envs_objective():
    from primitives.forward_to_goal.env import make_env

    task = transfer_task("continuous-path", episode_steps=40)
    env = make_env("continuous-path", reward="arrive", terminate_on_collision=False)  # not what the spec measures
    ticks = Ticks()
    with TaskRunner(task, [make_skill(Seek())], observer=ticks, env=env) as runner:
        runner.run_episode(0, seed=2)
    env.close()
    assert set(ticks.ticks[0].reward_components) == {"collision", "closeness", "linear_velocity", "angular_velocity"}


def test_the_steps_quantity_counts_the_steps_env_steps():
    task = build_task(steps=[("{ ahead = 3.0 }", "{ timeout = 20 }",
                              'start_when = [ { quantity = "steps", op = ">=", value = 4 } ]')],
                      extra="[switch]\nmax_wait = 10\n")
    with TaskRunner(task, [make_skill(Seek())]) as runner:
        (step,) = runner.run_episode(0, seed=0).steps
    assert (step.outcome, step.wait_steps, step.steps) == ("timeout", 4, 20)
