"""The vectorised world: N cars in one PyBullet world against the single-car env they stand for."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import primitives  # noqa: F401  (registers the DiffDrive/* ids and their vector entry point)
from envs import DiffDriveVectorEnv
from primitives.forward_to_goal import make_env
from primitives.forward_to_goal.controller import GoalSeekingController
from primitives.forward_to_goal.env import make_vector_env

ARRIVE = {"reward": "arrive", "stop_clearance": 0.5}
CONTROLLER = GoalSeekingController()


def _single_rollout(world, seed, steps, episodes=1):
    """The scripted controller's observations in ``DiffDriveEnv``: ``episodes`` episodes, reseeded only first."""
    env = make_env(world, **ARRIVE)
    obs, _ = env.reset(seed=seed)
    observations = [obs]
    for episode in range(episodes):
        if episode:
            obs, _ = env.reset()
            observations.append(obs)
        for _ in range(steps):
            obs, _, terminated, _, _ = env.step(CONTROLLER.act(obs))
            observations.append(obs)
            if terminated:
                break
    env.close()
    return np.array(observations)


@pytest.mark.parametrize(("world", "seed"), [("training", 11), ("varied-blocked-35", 11),
                                             ("varied-blocked-junction", 3)])  # seed 3 opens a side wall
def test_the_car_of_arena_0_follows_the_single_car_env_bit_for_bit(world, seed):
    venv = make_vector_env(3, world, **ARRIVE)
    obs, _ = venv.reset(seed=seed)
    trajectory = [obs[0]]
    for _ in range(120):
        obs, *_ = venv.step(CONTROLLER.act(obs))
        trajectory.append(obs[0])
    venv.close()
    np.testing.assert_array_equal(np.array(trajectory), _single_rollout(world, seed, 120))


def test_every_car_starts_where_the_single_car_env_with_its_seed_starts():
    venv = make_vector_env(4, "varied-blocked-35", **ARRIVE)
    obs, info = venv.reset(seed=20)
    for k in range(4):
        env = make_env("varied-blocked-35", **ARRIVE)
        single, single_info = env.reset(seed=20 + k)
        assert venv.starts[k].layout == env.layout
        assert venv.fleet.cars[k].wheel_friction == env.wheel_friction
        np.testing.assert_allclose(obs[k], single, atol=1e-9)  # arena k's offset rounds at 1e-14
        assert info["goal_distance"][k] == pytest.approx(single_info["goal_distance"], abs=1e-9)
        env.close()
    venv.close()


def _run(venv, actions, reset_at=None):
    """Car 0's observations under ``actions``; car 1 is reset alone at step ``reset_at``."""
    obs, _ = venv.reset(seed=[3, 4])
    out = [obs[0]]
    for t, a in enumerate(actions):
        if t == reset_at:
            venv.reset(seed=[None, 99], options={"reset_mask": np.array([False, True])})
        obs, *_ = venv.step(a)
        out.append(obs[0])
    return np.array(out)


def test_a_cars_reset_and_history_leave_every_other_trajectory_unchanged():
    actions = np.random.default_rng(0).uniform(-1, 1, (150, 2, 2)) * [0.7, 1.0]
    fresh = make_vector_env(2, "varied-blocked-35", autoreset_mode="Disabled")
    undisturbed = _run(fresh, actions)
    np.testing.assert_array_equal(_run(fresh, actions, reset_at=60), undisturbed)  # car 1 reset mid-run
    used = make_vector_env(2, "varied-blocked-35", autoreset_mode="Disabled")
    _run(used, actions[::-1])  # an earlier episode of both cars
    np.testing.assert_array_equal(_run(used, actions), undisturbed)  # an episode is its seed and actions
    fresh.close()
    used.close()


def test_next_step_autoreset_starts_the_next_episode_as_the_single_env_does():
    venv = make_vector_env(2, "training", **ARRIVE, max_episode_steps=60)
    obs, _ = venv.reset(seed=5)
    trajectory, ends = [obs[0]], []
    for t in range(125):
        obs, reward, terminated, truncated, _ = venv.step(CONTROLLER.act(obs))
        if ends and t == ends[-1] + 1:  # the autoreset step
            assert reward[0] == 0.0 and not terminated[0] and not truncated[0]
        if truncated[0]:
            assert not terminated[0]
            ends.append(t)
        trajectory.append(obs[0])
    assert ends == [59, 120]
    venv.close()
    expected = _single_rollout("training", 5, 60, episodes=2)  # the reset obs follows the 60th step
    np.testing.assert_array_equal(np.array(trajectory)[: len(expected)], expected)


def test_same_step_autoreset_returns_the_last_observation_beside_the_new_episodes_first():
    venv = make_vector_env(2, "training", max_episode_steps=10, autoreset_mode=AutoresetMode.SAME_STEP)
    obs, _ = venv.reset(seed=0)
    for _ in range(9):
        last, *_ = venv.step(np.zeros((2, 2)))
    obs, _, terminated, truncated, info = venv.step(np.zeros((2, 2)))
    assert truncated.all() and not terminated.any()
    assert info["_final_obs"].all()
    assert not np.array_equal(info["final_obs"], obs)  # the new episodes start elsewhere
    np.testing.assert_allclose(info["final_obs"], last, atol=0.05)  # at rest: the car hardly moved
    obs2, _, _, truncated2, _ = venv.step(np.zeros((2, 2)))
    assert not truncated2.any()
    venv.close()


def test_make_vec_builds_it_with_gymnasiums_spaces_and_autoreset_metadata():
    venv = gym.make_vec("DiffDrive/ContinuousPath-v1", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(venv, DiffDriveVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.max_episode_steps == 400 and venv.world.name == "continuous-path"
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 414) and obs.dtype == np.float32 and venv.observation_space.contains(obs)
    obs, reward, terminated, truncated, info = venv.step(venv.action_space.sample())
    assert reward.shape == terminated.shape == truncated.shape == (3,)
    assert {"reward_collision", "_reward_collision", "goal_distance", "_goal_distance"} <= set(info)
    venv.close()


def test_a_nan_in_one_row_is_refused_naming_it_and_moves_no_car():
    venv = make_vector_env(3, "training")
    venv.reset(seed=1)
    actions = np.full((3, 2), 0.5)
    good, *_ = make_vector_env(3, "training").reset(seed=1)
    bad = actions.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="action row 2 .*not finite"):
        venv.step(bad)
    with pytest.raises(ValueError, match=r"expected \(3, 2\)"):
        venv.step(np.zeros(2))
    reference = make_vector_env(3, "training")
    reference.reset(seed=1)
    np.testing.assert_array_equal(venv.step(actions)[0], reference.step(actions)[0])
    venv.close()
    reference.close()


def test_seeded_grip_is_drawn_per_car_and_again_on_the_same_seed():
    venv = make_vector_env(3, "training", wheel_friction=(0.5, 1.5))
    venv.reset(seed=7)
    first = [car.wheel_friction for car in venv.fleet.cars]
    venv.reset(seed=7)
    assert [car.wheel_friction for car in venv.fleet.cars] == first
    assert len(set(first)) == 3
    venv.close()
