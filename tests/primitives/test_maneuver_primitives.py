"""The maneuver primitives (turn, reverse, stop): their objectives by hand, their worlds and their scripts."""

import math

import numpy as np
import pytest

from envs import Situation
from envs.maneuver import ManeuverDistribution, maneuver_target
from primitives import get_spec
from primitives.reverse.objective import ReverseObjective
from primitives.stop.objective import StopObjective
from primitives.turn.objective import CRUISE, TURN_RATE, TurnObjective


def _quat(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def _situation(**overrides) -> Situation:
    base = dict(position=np.array([0.0, 0.0, 0.05]), orientation=_quat(math.pi / 2), linear_velocity=np.zeros(3),
                angular_velocity=np.zeros(3), goal=np.array([0.0, 2.0]), start_goal_distance=2.0, top_speed=1.0,
                collided=False, goal_reached=False)
    base.update(overrides)
    return Situation(**base)


def test_turn_objective_by_hand():
    # nose at +y (pi/2), target 0 rad (a right turn of 90 degrees), turning right at 0.3 rad/s, 0.2 m/s forward
    s = _situation(target_heading=0.0, angular_velocity=np.array([0.0, 0.0, -0.3]),
                   linear_velocity=np.array([0.0, 0.2, 0.0]))
    objective = TurnObjective()
    reward, parts = objective.reward(s)
    wanted = -TURN_RATE  # e / turn_time = -pi, clipped
    assert parts["heading"] == pytest.approx(-0.5)
    assert parts["turn_rate"] == pytest.approx(-abs(-0.3 - wanted) / TURN_RATE)
    assert parts["speed"] == pytest.approx(-abs(0.2 - CRUISE) / CRUISE)
    assert parts["finish"] == 0.0 and reward == pytest.approx(sum(parts.values()))
    assert objective.goal_feature(s) == pytest.approx(-math.pi / 2) and not objective.terminated(s)

    done = _situation(target_heading=math.pi / 2 + 0.05, angular_velocity=np.array([0.0, 0.0, 0.1]))
    _, parts = objective.reward(done)
    assert parts["finish"] == objective.finish_bonus and objective.terminated(done)
    assert objective.finish_error(done) == pytest.approx(0.05) and objective.settled(done)
    spinning = _situation(target_heading=math.pi / 2, angular_velocity=np.array([0.0, 0.0, 0.5]))
    assert not objective.terminated(spinning)  # swinging through the heading is not finishing


def test_reverse_objective_by_hand():
    # task frame +y toward the goal behind the car: the nose points along -y; backing at 0.3 m/s, 1 m to go
    s = _situation(orientation=_quat(-math.pi / 2), position=np.array([0.0, 1.0, 0.05]),
                   linear_velocity=np.array([0.0, 0.3, 0.0]))
    objective = ReverseObjective()
    reward, parts = objective.reward(s)
    assert parts["distance"] == pytest.approx(-0.5)
    assert parts["velocity"] == pytest.approx(-abs(0.3 - 0.5) / 0.5)  # wanted min(0.5, 1 / 0.8)
    assert parts["heading"] == pytest.approx(0.0, abs=1e-12)
    assert reward == pytest.approx(sum(parts.values())) and objective.goal_feature(s) == pytest.approx(1.0)
    turned_round = _situation(position=np.array([0.0, 1.0, 0.05]))  # nose along +y, toward the goal
    assert objective.reward(turned_round)[1]["heading"] == pytest.approx(-1.0)
    arrived = _situation(orientation=_quat(-math.pi / 2), position=np.array([0.1, 1.9, 0.05]))
    assert objective.terminated(arrived) and objective.reward(arrived)[1]["finish"] == objective.finish_bonus


def test_stop_objective_by_hand():
    objective = StopObjective()
    rolling = _situation(position=np.array([0.0, 2.3, 0.05]), linear_velocity=np.array([0.0, 0.4, 0.0]),
                         angular_velocity=np.array([0.0, 0.0, 0.1]))
    reward, parts = objective.reward(rolling)
    assert parts["speed"] == pytest.approx(-0.4) and parts["overrun"] == pytest.approx(-0.3 / 0.5)
    assert parts["yaw_rate"] == pytest.approx(-0.2) and not objective.terminated(rolling)
    assert objective.goal_feature(rolling) == pytest.approx(-0.3)  # past the limit: negative
    at_rest_before = _situation(position=np.array([0.0, 1.0, 0.05]))
    at_rest_past = _situation(position=np.array([0.0, 2.2, 0.05]))
    assert objective.terminated(at_rest_before) and not objective.terminated(at_rest_past)
    crash = objective.reward(_situation(collided=True))[1]
    assert crash["collision"] == -(1.0 + objective.collision_penalty) and crash["finish"] == 0.0


def test_maneuver_targets_put_the_goal_where_the_maneuver_ends():
    turn = maneuver_target("turn", (1.0, 2.0), 0.0, -math.pi / 2)  # nose along world +x, turn right
    assert turn.frame.heading == 0.0 and turn.target_heading == pytest.approx(0.0)
    end = turn.frame.points_to_world(np.array([*turn.end, 0.0]))[:2]
    np.testing.assert_allclose(end, [1.65, 1.35], atol=1e-9)  # a quarter circle of 0.65 m, clockwise
    reverse = maneuver_target("reverse", (1.0, 2.0), math.pi / 2, 1.5)
    np.testing.assert_allclose(reverse.frame.points_to_world(np.array([*reverse.goal, 0.0]))[:2], [1.0, 0.5],
                               atol=1e-9)
    with pytest.raises(ValueError, match="unknown maneuver 'spin'"):
        maneuver_target("spin", (0, 0), 0, 1)


def test_maneuver_distributions_are_seeded_and_checked():
    turn = get_spec("turn")
    env = turn.make("turn-varied")
    first = [env.reset(seed=s)[0][7] for s in (3, 4, 3)]
    assert first[0] == first[2] and first[0] != first[1]
    assert math.radians(30) - 1e-6 <= abs(first[0]) <= math.radians(120) + 1e-6
    env.close()
    with pytest.raises(ValueError, match="maneuver 'spin' is not one of turn, reverse, stop"):
        ManeuverDistribution("x", "", "spin", (0.1, 0.2))
    with pytest.raises(ValueError, match="start_speed must be a range"):
        ManeuverDistribution("x", "", "stop", (0.1, 0.2), start_speed=(0.5, 2.0))


def test_a_rolling_start_rolls_along_the_nose():
    env = get_spec("stop").make("stop-open")
    _, info = env.reset(seed=0)
    layout = env.unwrapped.layout
    assert layout.start_speed > 0.3 and info["speed"] == pytest.approx(layout.start_speed, rel=0.02)
    obs, *_ = env.step(np.zeros(2, dtype=np.float32))
    assert obs[9] > 0.0 and abs(obs[8]) < 0.05  # moving along the task frame's +y, not sideways
    env.close()


@pytest.mark.parametrize("primitive", ["turn", "reverse", "stop"])
def test_each_scripted_controller_meets_its_finish_rule(primitive):
    spec = get_spec(primitive)
    controller = spec.baseline()
    env = spec.make(spec.train_world)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        while True:
            obs, _, terminated, truncated, info = env.step(controller.act(obs))
            if terminated or truncated:
                break
        assert terminated and not info["collided"], (primitive, seed)
        assert info["settled"] and info["finish_error"] <= env.unwrapped.objective.finish_tolerance
    env.close()


def test_a_warm_start_takes_every_parameter_of_the_same_shape_and_keeps_the_rest():
    import torch

    from primitives.learners.td3 import TD3

    source = TD3(414, 2, get_spec("forward-to-goal").presets["tuned"]["td3"])  # goal-clearance-line: 12 features
    target = TD3(414, 2, get_spec("turn").presets["tuned"]["td3"])  # maneuver-heading: 8 features
    own_input = target.actor.state_dict()["body.0.weight"].clone()
    kept = target.load_networks(source.state_dict())
    assert kept == ["actor.body.0.weight", "actor_target.body.0.weight", "critic.obs_weight",
                    "critic_target.obs_weight"]
    assert torch.equal(target.actor.state_dict()["body.2.weight"], source.actor.state_dict()["body.2.weight"])
    assert torch.equal(target.actor.state_dict()["body.0.weight"], own_input)
    assert torch.equal(target.critic.state_dict()["weight2"], source.critic.state_dict()["weight2"])
    with pytest.raises(ValueError, match="no parameter of the source networks matches"):
        target.load_networks({name: {"x": torch.zeros(1)} for name in ("actor", "actor_target", "critic",
                                                                       "critic_target")})
