import gc
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import primitives  # noqa: F401  (registers the DiffDrive/* ids)
from envs import OBS_LAYOUT, OBS_SIZE, DiffDriveEnv
from envs.worlds import get_world, vary_world
from primitives.forward_to_goal import GYM_IDS, ForwardToGoalObjective, make_env
from primitives.forward_to_goal.controller import GoalSeekingController


def _build_env(world="training", **overrides):
    return gym.make(GYM_IDS[world], **overrides)


def _rollout(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards)


@pytest.mark.parametrize("env_id", sorted(GYM_IDS.values()))
def test_check_env_passes_for_every_world(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("world", sorted(GYM_IDS))
def test_observation_and_reward_contract(world):
    env = _build_env(world)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(60):
        assert obs.shape == (OBS_SIZE,) and obs.dtype == np.float32
        assert env.observation_space.contains(obs)
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2))
        parts = [info[f"reward_{k}"] for k in ("collision", "closeness", "linear_velocity", "angular_velocity")]
        assert -1.0 <= reward <= 1.0
        assert reward == pytest.approx(sum(parts) / 5.0, abs=1e-12)
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()


def test_same_seed_same_actions_same_trajectory_across_envs_and_resets():
    actions = np.random.default_rng(1).uniform(-1, 1, (120, 2))
    a, b = _build_env(), _build_env()
    obs_a, rew_a = _rollout(a, actions, seed=7)
    _rollout(b, actions[::-1], seed=99)  # a different history first
    obs_b, rew_b = _rollout(b, actions, seed=7)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)


def test_an_episode_does_not_depend_on_how_the_car_drove_in_earlier_episodes():
    """Tight circles reorder PyBullet's contact manifolds, which ``restoreState`` keeps; a reset must not."""
    actions = np.random.default_rng(3).uniform(-1, 1, (40, 2))
    expected = _rollout(_build_env(), actions, seed=7)
    used = _build_env(terminate_on_collision=False)
    for seed in (0, 1):
        for circle in ([1, 1], [1, -1], [-1, 1], [-1, -1], [1, 0], [0.5, 1]):
            used.reset(seed=seed)
            for _ in range(60):
                used.step(circle)
            observations, rewards = _rollout(used, actions, seed=7)
            np.testing.assert_array_equal(observations, expected[0], err_msg=f"after seed {seed}, {circle}")
            np.testing.assert_array_equal(rewards, expected[1])


def test_different_seeds_give_different_starts():
    env = _build_env()
    starts = {tuple(np.round(env.reset(seed=s)[0][:8], 6)) for s in range(5)}
    assert len(starts) == 5


def test_envs_in_one_process_do_not_interfere():
    actions = np.random.default_rng(2).uniform(-1, 1, (50, 2))
    alone = _rollout(_build_env(), actions, seed=4)[0]
    a, b = _build_env(), _build_env()
    a.reset(seed=4)
    b.reset(seed=5)
    interleaved = [a.reset(seed=4)[0]]
    for act in actions:
        b.step(-act)
        interleaved.append(a.step(act)[0])
    np.testing.assert_array_equal(alone, np.array(interleaved[: len(alone)]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_full_throttle_straight_reaches_the_goal_area(seed):
    env = _build_env()
    env.reset(seed=seed)
    reached = False
    for _ in range(400):
        _, _, terminated, truncated, info = env.step([1.0, 0.0])
        reached = reached or info["goal_reached"]
        if terminated or truncated:
            break
    assert reached


def test_steering_hard_into_a_wall_collides_and_terminates():
    env = _build_env()
    env.reset(seed=0)
    for _ in range(400):
        _, _, terminated, _, info = env.step([1.0, 1.0])
        if terminated:
            break
    assert info["collided"] and terminated
    assert info["reward_collision"] == -1.0


def test_collision_can_be_kept_without_termination():
    env = _build_env(terminate_on_collision=False)
    env.reset(seed=0)
    flags = [env.step([1.0, 1.0])[4]["collided"] for _ in range(150)]
    assert any(flags)


@pytest.mark.parametrize(
    "action, message",
    [
        ([np.nan, 0.0], "not finite"),
        ([0.0, np.inf], "not finite"),
        ([0.0, 0.0, 0.0], "shape"),
        ([[0.0, 0.0]], "shape"),
    ],
)
def test_bad_actions_raise_clear_errors(action, message):
    env = _build_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)


def test_out_of_range_actions_are_clipped():
    actions_big = np.tile([5.0, -3.0], (30, 1))
    actions_clipped = np.tile([1.0, -1.0], (30, 1))
    big = _rollout(_build_env(), actions_big, seed=1)[0]
    clipped = _rollout(_build_env(), actions_clipped, seed=1)[0]
    np.testing.assert_array_equal(big, clipped)


def test_lidar_sees_walls_in_training_and_nothing_without_walls():
    walled, _ = _build_env("training").reset(seed=0)
    free, _ = _build_env("boundary-free").reset(seed=0)
    assert (walled[OBS_LAYOUT["lidar_hit_fraction"]] < 1.0).sum() > 50
    np.testing.assert_array_equal(free[OBS_LAYOUT["lidar_hit_fraction"]], 1.0)
    # a miss reports the ray's end point at 8 m from the sensor
    points = free[OBS_LAYOUT["lidar_hit_point"]].reshape(-1, 3)
    sensor = free[OBS_LAYOUT["position"]]
    assert np.allclose(np.linalg.norm(points[:, :2] - sensor[:2], axis=1), 8.0, atol=0.4)


def test_lidar_noise_and_dropout_come_from_the_env_rng():
    clean, _ = _build_env().reset(seed=0)
    noisy_env = _build_env(lidar_noise_std=0.05, lidar_dropout=0.2)
    global_state = np.random.get_state()[1].copy()
    noisy_a, _ = noisy_env.reset(seed=0)
    noisy_b, _ = noisy_env.reset(seed=0)
    np.testing.assert_array_equal(np.random.get_state()[1], global_state)
    np.testing.assert_array_equal(noisy_a, noisy_b)
    fractions = OBS_LAYOUT["lidar_hit_fraction"]
    assert not np.array_equal(clean[fractions], noisy_a[fractions])
    assert (noisy_a[fractions] == 1.0).sum() > (clean[fractions] == 1.0).sum()


def test_dynamic_goal_moves_forward_when_reached():
    env = _build_env("dynamic-goal")
    env.reset(seed=0)
    goals = set()
    for _ in range(400):
        _, _, terminated, _, info = env.step([1.0, 0.0])
        goals.add(round(float(info["goal"][1]), 3))
        if terminated:
            break
    assert info["goals_reached"] >= 2 and len(goals) >= 3


@pytest.mark.parametrize("world, passes", [("continuous-path", True), ("training", False)])
def test_only_the_continuous_path_goes_on_past_the_goal(world, passes):
    driver = GoalSeekingController(slow_radius=1e-6, front_stop=0.0, brake_time=0.0)  # never slows down
    env = _build_env(world)
    obs, info = env.reset(seed=0)
    for _ in range(300):
        obs, _, terminated, _, info = env.step(driver.act(obs))
        if terminated:
            break
    assert terminated is not passes
    assert bool(obs[OBS_LAYOUT["position"]][1] > info["goal"][1] + 3.0) is passes


def test_the_clearance_ahead_is_the_exact_range_of_the_wall_before_the_nose():
    env = make_env(vary_world(get_world("continuous-path"), goal_distance=6.0, front_wall=3.0), lidar_noise_std=0.2)
    env.reset(seed=0)
    wall = env._situation.clearance_ahead
    assert wall == pytest.approx(3.0 - env.lidar_origin()[1], abs=0.01)  # the face's world y; exact under noise
    for _ in range(40):
        env.step([1.0, 0.0])
    assert env._situation.clearance_ahead < wall - 0.5
    env.close()


def test_the_scripted_controller_stops_short_of_a_wall_between_it_and_its_goal():
    # coasting from full speed ended inside the lidar's 0.25 m blind zone, where the wall reads as open space
    env = make_env(vary_world(get_world("continuous-path"), goal_distance=6.0, front_wall=3.0), reward="arrive")
    driver = GoalSeekingController()
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        for _ in range(200):
            obs, _, terminated, _, info = env.step(driver.act(obs))
            assert not terminated, f"seed {seed} drove into the wall"
        nearest = 0.25 + obs[OBS_LAYOUT["lidar_hit_fraction"]].min() * (8.0 - 0.25)
        assert np.linalg.norm(obs[OBS_LAYOUT["linear_velocity"]][:2]) < 0.05 and nearest > 0.35
    env.close()


def test_goal_distance_override_and_bad_values():
    env = _build_env(goal_distance=3.0)
    obs, info = env.reset(seed=0)
    assert info["goal"][1] == pytest.approx(3.0)
    obs, info = env.reset(seed=0, options={"goal_distance": 2.5})
    assert info["goal"][1] == pytest.approx(2.5)
    with pytest.raises(ValueError, match="goal_distance"):
        env.reset(options={"goal_distance": -1.0})
    with pytest.raises(TypeError, match="objective"):
        DiffDriveEnv("training")
    with pytest.raises(ValueError, match="unknown world"):
        DiffDriveEnv("moon", ForwardToGoalObjective())


def test_render_rgb_array_headless():
    env = _build_env(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 5.0


def _rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def test_many_resets_do_not_grow_memory():
    env = _build_env()
    for _ in range(100):
        env.reset()
    gc.collect()
    before = _rss_kib()
    for _ in range(1000):
        env.reset()
    gc.collect()
    grown_mib = (_rss_kib() - before) / 1024
    assert grown_mib < 8.0, f"1000 resets grew RSS by {grown_mib:.1f} MiB"


def test_orientation_is_in_the_task_frame():
    env = _build_env()
    obs, _ = env.reset(seed=0)
    qx, qy, qz, qw = obs[OBS_LAYOUT["orientation"]]
    yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    assert abs(yaw - math.pi / 2) <= env.unwrapped.world.yaw_jitter + 1e-3  # nose along +y


def test_the_car_parts_are_its_urdf_links_posed_where_the_physics_has_them():
    from envs.car_parts import DRAWN_LINKS
    from envs.racecar import STEERING_ANGLE

    env = make_env("training")
    env.reset(seed=0)
    parts = {p.name: i for i, p in enumerate(env.car_parts)}
    assert set(parts) == set(DRAWN_LINKS) and all(p.mesh.is_file() for p in env.car_parts)
    poses = env.car_part_poses()
    left, right = poses[parts["left_front_wheel"]], poses[parts["right_front_wheel"]]
    rear = poses[parts["left_rear_wheel"]]
    assert left[1] > 0.05 > -0.05 > right[1] and left[0] > rear[0] + 0.2  # left is +y, the nose is +x
    for _ in range(30):  # full left: the steering hinges turn by the steering angle about the car's z axis
        env.step(np.array([0.0, 1.0]))
    turn = _rotation(poses[parts["left_steering_hinge"]][3:]).T @ _rotation(
        env.car_part_poses()[parts["left_steering_hinge"]][3:])
    assert math.acos((np.trace(turn) - 1.0) / 2.0) == pytest.approx(STEERING_ANGLE, abs=0.05)
    env.close()


def test_wall_boxes_are_the_episodes_standing_walls():
    env = make_env("training")
    env.reset(seed=0)
    expected = [[*w.center, w.height / 2, *w.half_extents, w.height / 2] for w in get_world("training").walls]
    np.testing.assert_allclose(env.wall_boxes().reshape(-1, 6), expected, atol=1e-6)
    env.close()
    env = make_env("boundary-free")
    env.reset(seed=0)
    assert env.wall_boxes().shape == (0, 2, 3)
    env.close()


def _rotation(q) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
