import functools
import math

import numpy as np
import pytest
from _composer_support import Seek, make_skill

from composer import make_task_env, transfer_task
from composer.frames import quantities, step_frame, step_observation, yaw_of
from envs import OBS_LAYOUT, TaskFrame, reframe_observation


@functools.cache
def _recorded_situation():
    """A real observation (episode frame) from the training world, lidar seeing walls, and its goal."""
    env = make_task_env(transfer_task("training"))
    skill = make_skill(Seek(throttle=0.6))
    try:
        obs, _ = env.reset(seed=3)
        for _ in range(25):
            obs, *_ = env.step(skill.act(obs).astype(np.float32))
        return obs, env.unwrapped.goal
    finally:
        env.close()


@pytest.mark.parametrize("heading", [0.4, 2.9, -3.0, math.pi, -1.2])
def test_a_rotated_and_shifted_situation_looks_the_same_in_its_task_frame(heading):
    obs, goal = _recorded_situation()
    assert (obs[OBS_LAYOUT["lidar_hit_fraction"]] < 1).sum() > 20  # walls in view
    canonical = step_observation(obs, step_frame(obs, goal), goal)
    # the same situation as an env whose episode frame is rotated and shifted would report it
    other = TaskFrame((2.5, -1.0), heading)
    moved_obs = reframe_observation(obs, other)
    moved_goal = other.points_to_frame(np.array([goal[0], goal[1], 0.0]))[:2]
    moved = step_observation(moved_obs, step_frame(moved_obs, moved_goal), moved_goal)
    np.testing.assert_allclose(moved, canonical, atol=2e-4)
    # canonical: the car at the origin, the goal straight up +y at its distance, nose near +y
    np.testing.assert_allclose(canonical[OBS_LAYOUT["position"]][:2], 0.0, atol=1e-5)
    assert canonical[OBS_LAYOUT["goal_distance"]][0] == pytest.approx(np.hypot(*(goal - obs[:2])), abs=1e-5)
    assert canonical[OBS_LAYOUT["orientation"]][3] > 0.5 and abs(yaw_of(canonical[3:7]) - math.pi / 2) < 0.5


def test_the_reframed_quaternion_keeps_the_training_sign_across_the_180_degree_line():
    obs = np.zeros(414, dtype=np.float32)
    h = 3.0  # the car points (almost) along world -x, and so does the step's goal direction
    obs[OBS_LAYOUT["orientation"]] = [0.0, 0.0, math.sin(h / 2), math.cos(h / 2)]
    goal = np.array([-4.0, -0.17])
    fixed = step_observation(obs, step_frame(obs, goal), goal)[OBS_LAYOUT["orientation"]]
    assert fixed[3] > 0.5  # a naive quaternion product gives w < 0 here
    assert abs(yaw_of(fixed) - math.pi / 2) < 0.2  # nose 0.18 rad right of the goal


def test_hand_off_quantities_do_not_depend_on_the_frame():
    rng = np.random.default_rng(0)
    obs = rng.normal(size=414).astype(np.float32)
    obs[OBS_LAYOUT["orientation"]] = [0.0, 0.0, math.sin(0.3), math.cos(0.3)]
    goal = np.array([2.0, 3.0])
    here = quantities(obs, goal, collided=False, steps=4)
    frame = step_frame(obs, goal)
    local = step_observation(obs, frame, goal)
    there = quantities(local, frame.points_to_frame(np.array([2.0, 3.0, 0.0]))[:2], collided=False, steps=4)
    assert there == pytest.approx(here, abs=1e-5)
    assert local[OBS_LAYOUT["position"]][:2] == pytest.approx([0.0, 0.0], abs=1e-6)
    assert float(local[OBS_LAYOUT["goal_distance"]][0]) == pytest.approx(here["goal_distance"], abs=1e-5)
