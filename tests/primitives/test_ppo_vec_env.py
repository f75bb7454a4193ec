"""The rsl-rl-lib VecEnv adapter: shapes, dtypes, time-outs apart from terminations, resets, and the runner."""

from __future__ import annotations

import functools

import gymnasium as gym
import numpy as np
import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import GaussianDistribution
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils import LogWriter
from tensordict import TensorDict

from primitives import get_spec
from primitives.learners.ppo import OBS_GROUP, ActorMeanModel, PPOConfig, WorldVecEnv, make_world_vec_env

PRIMITIVE = "forward-to-goal"
SHORT_LIMIT = 6


def _short_world(limit: int = SHORT_LIMIT) -> gym.Env:
    return gym.wrappers.TimeLimit(get_spec(PRIMITIVE).make_env("training", goal_distance=2.0), limit)


def _build_env(num_envs: int = 2, limit: int = SHORT_LIMIT, **overrides) -> WorldVecEnv:
    factory = functools.partial(_short_world, limit)
    return WorldVecEnv([factory] * num_envs, max_episode_length=limit, **{"seed": 0, **overrides})


def _actions(env: WorldVecEnv, throttle: float, steering: float = 0.0) -> torch.Tensor:
    return torch.tensor([[throttle, steering]] * env.num_envs)


def test_observations_actions_rewards_dones_have_the_contract_shapes_and_dtypes():
    env = make_world_vec_env(PRIMITIVE, 2, seed=3)
    try:
        obs = env.get_observations()
        assert isinstance(obs, TensorDict) and list(obs.keys()) == [OBS_GROUP]
        assert obs.batch_size == torch.Size([2])
        assert obs[OBS_GROUP].shape == (2, 414) and obs[OBS_GROUP].dtype == torch.float32
        assert (env.num_envs, env.num_actions, env.max_episode_length) == (2, 2, 400)
        assert env.cfg["primitive"] == PRIMITIVE and env.cfg["world"] == "training"

        obs, rewards, dones, extras = env.step(_actions(env, 0.5))
        assert obs[OBS_GROUP].shape == (2, 414) and obs[OBS_GROUP].dtype == torch.float32
        assert rewards.shape == (2,) and rewards.dtype == torch.float32
        assert dones.shape == (2,) and dones.dtype == torch.long
        assert extras["time_outs"].shape == (2,) and extras["time_outs"].dtype == torch.bool
        assert extras["episode"] == {}
        assert env.episode_length_buf.tolist() == [1, 1]
    finally:
        env.close()


def test_wrong_action_shape_is_refused_with_the_expected_shape():
    env = _build_env()
    try:
        with pytest.raises(ValueError, match=r"expected \(num_envs, num_actions\) = \(2, 2\)"):
            env.step(torch.zeros(3, 2))
    finally:
        env.close()


def test_returned_observations_are_not_overwritten_by_the_next_step():
    env = _build_env()
    try:
        first, *_ = env.step(_actions(env, 1.0))
        kept = first[OBS_GROUP].clone()
        env.step(_actions(env, 1.0))
        assert torch.equal(first[OBS_GROUP], kept)
    finally:
        env.close()


def test_time_limit_is_a_time_out_and_the_world_restarts_in_the_same_step():
    heard = []
    env = _build_env(listener=lambda rewards, finished: heard.append((rewards.copy(), finished)))
    try:
        for _ in range(SHORT_LIMIT - 1):
            obs, _, dones, extras = env.step(_actions(env, 1.0))
            assert not dones.any() and not extras["time_outs"].any()
        moved = obs[OBS_GROUP][:, 1].clone()  # task-frame y: the car drove forward
        assert (moved > 0.05).all()
        obs, _, dones, extras = env.step(_actions(env, 1.0))
        assert dones.tolist() == [1, 1] and extras["time_outs"].tolist() == [True, True]
        episode = extras["episode"]
        assert episode["length"].tolist() == [SHORT_LIMIT] * 2
        assert episode["collision"].tolist() == [0.0, 0.0] and episode["success"].tolist() == [0.0, 0.0]
        assert {"return", "reward_collision", "reward_closeness"} <= set(episode)
        assert (obs[OBS_GROUP][:, 1].abs() < 0.15).all()  # already the next episode's first observation
        assert (obs[OBS_GROUP][:, 8:11].abs() < 0.05).all()  # at rest
        assert env.episode_length_buf.tolist() == [0, 0]
    finally:
        env.close()
    assert len(heard) == SHORT_LIMIT and all(r.shape == (2,) for r, _ in heard)
    assert all(not finished for _, finished in heard[:-1])
    ends = heard[-1][1]
    assert [e.world for e in ends] == [0, 1] and all(e.truncated and not e.terminated for e in ends)
    assert [e.length for e in ends] == [SHORT_LIMIT] * 2
    np.testing.assert_allclose([e.reward for e in ends], episode["return"].numpy(), rtol=1e-6)
    np.testing.assert_allclose([e.reward for e in ends], np.sum([r for r, _ in heard], axis=0), rtol=1e-9)


def _fleet_env(limit: int) -> WorldVecEnv:
    """The same two short worlds as ``_build_env``'s, as cars of one ``DiffDriveVectorEnv``."""
    return make_world_vec_env(PRIMITIVE, 2, seed=0, vectorization="fleet", max_episode_steps=limit,
                              env_kwargs={"goal_distance": 2.0})


@pytest.mark.parametrize("build", [lambda limit: _build_env(limit=limit), _fleet_env], ids=["sync", "fleet"])
def test_a_collision_is_a_termination_not_a_time_out_and_only_that_world_restarts(build):
    env = build(200)
    try:
        backing = torch.tensor([[-1.0, 0.0], [0.0, 0.0]])  # world 0 reverses into the back wall, world 1 waits
        for _ in range(200):
            obs, _, dones, extras = env.step(backing)
            if dones.any():
                break
        assert dones.tolist() == [1, 0] and extras["time_outs"].tolist() == [False, False]
        assert extras["episode"]["collision"].tolist() == [1.0] and extras["episode"]["success"].tolist() == [0.0]
        lengths = env.episode_length_buf.tolist()
        assert lengths[0] == 0 and lengths[1] > 10
    finally:
        env.close()


def test_episode_lengths_cannot_be_randomised():
    env = _build_env()
    try:
        with pytest.raises(ValueError, match="init_at_random_ep_len=False"):
            env.episode_length_buf = torch.zeros(2, dtype=torch.long)
    finally:
        env.close()


def test_subprocess_worlds_step_like_in_process_worlds():
    sync, subprocess = _build_env(), _build_env(subprocesses=True)
    try:
        for _ in range(SHORT_LIMIT):
            a = sync.step(_actions(sync, 0.7, 0.2))
            b = subprocess.step(_actions(subprocess, 0.7, 0.2))
        assert torch.equal(a[0][OBS_GROUP], b[0][OBS_GROUP]) and torch.equal(a[1], b[1]) and torch.equal(a[2], b[2])
        assert torch.equal(a[3]["time_outs"], b[3]["time_outs"])
    finally:
        sync.close()
        subprocess.close()


def test_rsl_rl_runner_drives_the_adapter_through_resets_and_time_outs(tmp_path):
    env = _build_env(num_envs=2, limit=5)
    seen = []
    step = env.step

    def checked_step(actions):
        out = step(actions)
        obs, rewards, dones, extras = out
        assert obs[OBS_GROUP].shape == (2, 414) and rewards.shape == (2,) and dones.shape == (2,)
        seen.append((dones.clone(), extras["time_outs"].clone()))
        return out

    env.step = checked_step
    config = PPOConfig(num_envs=2, num_steps_per_env=10, num_mini_batches=2, num_learning_epochs=1)
    cfg = config.runner_cfg(ActorMeanModel, GaussianDistribution, PPO, MLPModel)
    scalars: dict[str, list[float]] = {}
    cfg["logger"] = {"class_name": lambda log_dir: _Scalars(scalars)}
    torch.manual_seed(0)
    runner = OnPolicyRunner(env, cfg, log_dir=str(tmp_path), device="cpu")
    try:
        runner.learn(2)
    finally:
        env.close()
    assert len(seen) == 20
    dones = torch.stack([d for d, _ in seen])
    time_outs = torch.stack([t for _, t in seen])
    assert dones[4].tolist() == [1, 1] and dones[9].tolist() == [1, 1]  # every 5 steps: the time limit
    assert torch.equal(time_outs, dones.bool())  # 5 steps cannot reach a wall: every end is a time-out
    # rsl-rl's own bookkeeping (from dones) and the adapter's episode logs agree on the episode length
    assert list(runner.logger.length_buffer) == [5.0] * 8
    assert scalars["Episode/length"] == [5.0, 5.0] and scalars["Training/mean_episode_length"] == [5.0, 5.0]
    assert all(np.isfinite(v) for values in scalars.values() for v in values)


class _Scalars(LogWriter):
    def __init__(self, sink: dict[str, list[float]]):
        self.sink = sink

    def add_scalar(self, tag, scalar_value, global_step):
        self.sink.setdefault(tag, []).append(float(scalar_value))
