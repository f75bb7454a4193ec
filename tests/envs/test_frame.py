import math

import numpy as np
import pytest

from envs import OBS_LAYOUT, TaskFrame, reframe_observation


def test_points_round_trip_and_goal_lands_on_plus_y():
    frame = TaskFrame.toward((2.0, -1.0), (5.0, 3.0))
    goal = frame.points_to_frame(np.array([5.0, 3.0, 0.0]))
    np.testing.assert_allclose(goal, [0.0, 5.0, 0.0], atol=1e-12)
    pts = np.random.default_rng(0).normal(size=(10, 3))
    np.testing.assert_allclose(frame.points_to_world(frame.points_to_frame(pts)), pts, atol=1e-12)


def test_quaternion_of_a_car_facing_the_frame_heading_is_yaw_90deg():
    heading = 0.3
    frame = TaskFrame((0.0, 0.0), heading)
    q_world = np.array([0.0, 0.0, math.sin(heading / 2), math.cos(heading / 2)])  # nose along heading
    qx, qy, qz, qw = frame.quaternion_to_frame(q_world)
    assert math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)) == pytest.approx(math.pi / 2)


def test_reframe_observation_matches_the_canonical_situation():
    rng = np.random.default_rng(1)
    canonical = rng.normal(size=414).astype(np.float32)
    canonical[OBS_LAYOUT["orientation"]] = [0, 0, math.sin(0.4), math.cos(0.4)]
    frame = TaskFrame((1.5, -2.0), 2.2)  # some other frame, described in the canonical one
    # express the canonical situation in `frame`, then back again
    back_frame = TaskFrame((0.0, 0.0), math.pi / 2).relative_to(frame)
    there = reframe_observation(canonical, frame)
    back = reframe_observation(there, back_frame)
    np.testing.assert_allclose(back, canonical, atol=1e-5)
    lidar = OBS_LAYOUT["lidar_hit_fraction"]
    np.testing.assert_array_equal(there[lidar], canonical[lidar])


def test_frame_toward_itself_is_refused():
    with pytest.raises(ValueError, match="no direction"):
        TaskFrame.toward((1.0, 1.0), (1.0, 1.0))


def test_orientation_keeps_w_non_negative_across_the_half_turn():
    frame = TaskFrame((0.0, 0.0), -3.1)
    yaw = 3.0
    q_world = np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])
    assert frame.quaternion_to_frame(q_world)[3] >= 0.0
    assert (frame.quaternion_to_frame(np.stack([q_world, -q_world]))[:, 3] >= 0.0).all()
