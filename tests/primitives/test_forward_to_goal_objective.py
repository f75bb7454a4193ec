import numpy as np
import pytest

from envs import Situation
from primitives.forward_to_goal import ForwardToGoalObjective


def _situation(**overrides):
    base = dict(
        position=np.array([0.0, 1.0, 0.05]),
        orientation=np.array([0.0, 0.0, 0.7071, 0.7071]),
        linear_velocity=np.array([0.0, 0.0, 0.0]),
        angular_velocity=np.array([0.0, 0.0, 0.0]),
        goal=np.array([0.0, 4.0]),
        start_goal_distance=4.0,
        top_speed=1.0,
        collided=False,
        goal_reached=False,
    )
    base.update(overrides)
    return Situation(**base)


def test_components_match_equations_1_to_5():
    s = _situation(linear_velocity=np.array([0.1, 0.5, 0.0]), angular_velocity=np.array([0.01, -0.02, 0.03]))
    reward, parts = ForwardToGoalObjective().reward(s)
    assert parts["collision"] == 1.0
    assert parts["closeness"] == pytest.approx(1 - 3.0 / 4.0)
    assert parts["linear_velocity"] == pytest.approx(2 * (0.5 - 0.1))
    assert parts["angular_velocity"] == pytest.approx(1 - 0.06)
    assert reward == pytest.approx((1 + 0.25 + 0.8 + 0.94) / 5)


def test_collision_and_fast_spin_give_minus_one():
    _, parts = ForwardToGoalObjective().reward(_situation(collided=True, angular_velocity=np.array([0.0, 0.0, 0.2])))
    assert parts["collision"] == -1.0 and parts["angular_velocity"] == -1.0


def test_components_are_clipped_to_their_ranges():
    far_behind = _situation(position=np.array([0.0, -20.0, 0.05]), linear_velocity=np.array([0.0, -5.0, 0.0]))
    reward, parts = ForwardToGoalObjective().reward(far_behind)
    assert parts["closeness"] == -1.0 and parts["linear_velocity"] == -2.0
    assert -1.0 <= reward <= 1.0


def test_termination_rules_are_arguments():
    hit, at_goal = _situation(collided=True), _situation(goal_reached=True)
    assert ForwardToGoalObjective().terminated(hit)
    assert not ForwardToGoalObjective(terminate_on_collision=False).terminated(hit)
    assert not ForwardToGoalObjective().terminated(at_goal)
    assert ForwardToGoalObjective(terminate_on_goal=True).terminated(at_goal)


def test_goal_feature_is_planar_distance():
    s = _situation(position=np.array([3.0, 0.0, 0.05]), goal=np.array([0.0, 4.0]))
    assert ForwardToGoalObjective().goal_feature(s) == pytest.approx(5.0)
