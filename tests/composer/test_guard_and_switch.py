import math

import numpy as np
import pytest
from _composer_support import Constant, Ticks, build_task, make_skill

from composer import ActionSwitch, GuardConfig, SafetyGuard, SwitchConfig, TaskRunner
from envs import OBS_LAYOUT, OBS_SIZE

WALL_Y = 5.75  # the training world's front wall


def _obs(velocity=(0.0, 1.0), hits=(), yaw=math.pi / 2):
    """A synthetic observation: base at the origin, nose at ``yaw``, lidar hits at ``hits`` (x, y)."""
    obs = np.zeros(OBS_SIZE, dtype=np.float32)
    obs[OBS_LAYOUT["orientation"]] = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    obs[OBS_LAYOUT["linear_velocity"]] = [velocity[0], velocity[1], 0.0]
    obs[OBS_LAYOUT["lidar_hit_fraction"]] = 1.0
    points = np.full((100, 3), 50.0)
    for i, (x, y) in enumerate(hits):
        obs[OBS_LAYOUT["lidar_hit_fraction"].start + i] = 0.1
        points[i] = [x, y, 0.1]
    obs[OBS_LAYOUT["lidar_hit_point"]] = points.ravel()
    return obs


def test_time_to_collision_follows_the_documented_sweep():
    guard = SafetyGuard(GuardConfig())  # disc of 0.30 m centred 0.08 m behind the base
    ahead = guard.check(_obs(hits=[(0.0, 0.72)]))  # 0.80 m from the disc centre: a 0.50 m gap at 1 m/s
    assert ahead.time_to_collision == pytest.approx(0.5) and ahead.clearance == pytest.approx(0.5)
    assert ahead.brake and ahead.ray == 0 and "time to collision 0.50 s < 0.60 s" in ahead.reason
    far = guard.check(_obs(hits=[(0.0, 1.92)]))
    assert not far.brake and far.time_to_collision == pytest.approx(1.7)
    assert guard.check(_obs(hits=[(0.35, 0.5)])).time_to_collision == math.inf  # passes beside the disc
    assert guard.check(_obs(hits=[(0.0, -1.0)])).time_to_collision == math.inf  # behind
    standing = guard.check(_obs(velocity=(0.0, 0.0), hits=[(0.0, 0.32)]))  # at rest, 0.10 m ahead of the disc
    assert standing.brake and standing.time_to_collision == math.inf and "clearance 0.10 m < 0.15 m" in standing.reason
    assert not SafetyGuard(GuardConfig(enabled=False)).check(_obs(hits=[(0.0, 0.72)])).brake
    np.testing.assert_array_equal(SafetyGuard.apply(np.array([0.9, -0.4]), ahead), [0.0, -0.4])
    np.testing.assert_array_equal(SafetyGuard.apply(np.array([-0.5, 0.2]), ahead), [-0.5, 0.2])  # may back away


@pytest.mark.parametrize("enabled", [False, True])
def test_the_guard_brakes_before_a_wall_that_full_throttle_would_hit(enabled):
    task = build_task("training", steps=[("{ point = [0.0, 4.5] }", "{ timeout = 220, collision = true }", "")],
                      extra=f"[guard]\nenabled = {str(enabled).lower()}\n")
    ticks = Ticks()
    with TaskRunner(task, [make_skill(Constant(1.0))], observer=ticks) as runner:
        result = runner.run_episode(0, seed=0)
    (step,) = result.steps
    if not enabled:
        assert step.outcome == "collided" and step.guard_brakes == 0
        return
    assert step.outcome == "timeout" and not result.collided and step.guard_brakes > 0
    first = next(t for t in ticks.ticks if t.guard.brake)
    assert "braking" in first.guard.reason and first.action[0] == 0.0 and first.policy_action[0] == 1.0
    assert ticks.ticks[-1].car_position[1] < WALL_Y - 0.25  # the car's nose is 0.14 m ahead of its base


def test_the_action_switch_limits_only_after_a_switch_and_only_until_caught_up():
    switch = ActionSwitch(SwitchConfig(max_delta=0.25))
    action, limited = switch.filter(np.array([1.0, -1.0]))
    assert not limited and action.tolist() == [1.0, -1.0]  # no switch pending: passes through
    switch.commit(action)
    switch.begin_switch()
    out = []
    for _ in range(5):
        action, limited = switch.filter(np.array([0.0, 0.0]))
        switch.commit(action)
        out.append((action.tolist(), limited))
    assert out[0] == ([0.75, -0.75], True) and out[3] == ([0.0, 0.0], False)
    assert not switch.limiting
    assert not ActionSwitch(SwitchConfig(enabled=False)).filter(np.ones(2))[1]
    with pytest.raises(ValueError, match="max_delta must be in"):
        SwitchConfig(max_delta=0.0)
