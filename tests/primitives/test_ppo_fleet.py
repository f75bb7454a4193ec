"""PPO on the vectorised world (``vectorization="fleet"``): the sync adapter's contract, seeds and a tiny run."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode
from tensordict import TensorDict
from test_ppo_train import _build_config
from test_ppo_vec_env import SHORT_LIMIT, _actions

from primitives import get_spec
from primitives.learners.ppo import OBS_GROUP, PPOConfig, WorldVecEnv, make_world_vec_env, train_ppo
from primitives.runs import RunLayout

PRIMITIVE = "forward-to-goal"
NEAR = {"goal_distance": 2.0}
"""The training world with the goal 2 m ahead, as the sync adapter's tests use it."""


def _build_env(num_envs: int = 2, limit: int = SHORT_LIMIT, **overrides) -> WorldVecEnv:
    kwargs = {"seed": 0, "vectorization": "fleet", "max_episode_steps": limit, "env_kwargs": NEAR, **overrides}
    return make_world_vec_env(PRIMITIVE, num_envs, **kwargs)


def _contract(env: WorldVecEnv) -> dict:
    """What rsl-rl-lib reads of the adapter, before and after one step: shapes, dtypes, keys and counters."""
    obs = env.get_observations()
    before = (type(obs), list(obs.keys()), obs.batch_size, obs[OBS_GROUP].shape, obs[OBS_GROUP].dtype)
    stepped, rewards, dones, extras = env.step(_actions(env, 0.5))
    return {
        "sizes": (env.num_envs, env.num_actions, env.obs_dim, env.max_episode_length),
        "world": (env.cfg["primitive"], env.cfg["world"]),
        "before": before,
        "after": (type(stepped), list(stepped.keys()), stepped[OBS_GROUP].shape, stepped[OBS_GROUP].dtype),
        "rewards": (rewards.shape, rewards.dtype),
        "dones": (dones.shape, dones.dtype),
        "extras": (sorted(extras), extras["time_outs"].shape, extras["time_outs"].dtype, extras["episode"]),
        "lengths": env.episode_length_buf.tolist(),
    }


def test_the_fleet_adapter_meets_the_sync_adapters_contract():
    fleet = make_world_vec_env(PRIMITIVE, 2, seed=3, vectorization="fleet")
    sync = make_world_vec_env(PRIMITIVE, 2, seed=3, vectorization="sync")
    try:
        assert type(fleet.vector).__name__ == "DiffDriveVectorEnv" and fleet.cfg["vectorization"] == "fleet"
        got, expected = _contract(fleet), _contract(sync)
    finally:
        fleet.close()
        sync.close()
    assert got == expected
    assert got["before"][0] is TensorDict and got["sizes"] == (2, 2, 414, 400) and got["lengths"] == [1, 1]
    assert got["extras"] == (["episode", "time_outs"], (2,), torch.bool, {})


@pytest.mark.parametrize("preset", ["thesis", "tuned"])  # the training world; the varied-blocked-35 distribution
@pytest.mark.parametrize("seed", [0, 11])
def test_world_i_starts_from_seed_plus_i_as_in_the_sync_adapter(preset, seed):
    world, env_kwargs, _ = get_spec(PRIMITIVE).run_setup(preset)
    envs = {kind: make_world_vec_env(PRIMITIVE, 3, world=world, seed=seed, vectorization=kind, env_kwargs=env_kwargs)
            for kind in ("sync", "fleet")}
    try:
        sync, fleet = (envs[kind].get_observations()[OBS_GROUP] for kind in ("sync", "fleet"))
    finally:
        for env in envs.values():
            env.close()
    assert torch.equal(fleet[0], sync[0])  # arena 0 stands at the origin: bit for bit
    # arena k stands 200 m x k out: the same numbers up to rounding (about 1e-14)
    np.testing.assert_allclose(fleet.numpy(), sync.numpy(), rtol=0.0, atol=1e-9)
    assert not torch.equal(sync[1], sync[2])  # the worlds did draw different episodes


def test_a_time_limit_is_a_time_out_reported_in_extras_and_the_world_restarts_at_once():
    heard = []
    env = _build_env(listener=lambda rewards, finished: heard.append((rewards.copy(), finished)))
    try:
        for _ in range(SHORT_LIMIT - 1):
            obs, _, dones, extras = env.step(_actions(env, 1.0))
            assert not dones.any() and not extras["time_outs"].any() and extras["episode"] == {}
        assert (obs[OBS_GROUP][:, 1] > 0.05).all()  # task-frame y: the cars drove forward
        obs, _, dones, extras = env.step(_actions(env, 1.0))
        assert dones.tolist() == [1, 1] and extras["time_outs"].tolist() == [True, True]
        episode = extras["episode"]
        assert episode["length"].tolist() == [SHORT_LIMIT] * 2
        assert episode["collision"].tolist() == [0.0, 0.0] and episode["success"].tolist() == [0.0, 0.0]
        assert {"return", "reward_collision", "reward_closeness"} <= set(episode)
        assert (obs[OBS_GROUP][:, 1].abs() < 0.15).all()  # already the next episode's first observation
        assert (obs[OBS_GROUP][:, 8:11].abs() < 0.05).all()  # at rest
        assert env.episode_length_buf.tolist() == [0, 0]
        _, _, dones, extras = env.step(_actions(env, 1.0))
        assert not dones.any() and env.episode_length_buf.tolist() == [1, 1]
    finally:
        env.close()
    ends = heard[SHORT_LIMIT - 1][1]
    assert [e.world for e in ends] == [0, 1] and all(e.truncated and not e.terminated for e in ends)
    rewards = np.sum([r for r, _ in heard[:SHORT_LIMIT]], axis=0)
    np.testing.assert_allclose(episode["return"].numpy(), rewards, rtol=1e-6)
    # every step's components are summed, the last one's too (it comes from final_info): equations 1-5's reward
    # is the four components' sum over 5
    components = sum(episode[key].numpy() for key in episode if key.startswith("reward_"))
    np.testing.assert_allclose(components / 5.0, rewards, rtol=1e-5, atol=1e-5)


def test_a_vector_env_that_does_not_reset_in_the_same_step_is_refused():
    vector = get_spec(PRIMITIVE).make_vector(1)  # NEXT_STEP, gymnasium's default
    try:
        with pytest.raises(ValueError, match="SAME_STEP"):
            WorldVecEnv(vector=vector, max_episode_length=400)
    finally:
        vector.close()
    with pytest.raises(ValueError, match="one of"):
        make_world_vec_env(PRIMITIVE, 1, vectorization="auto")


def test_fleet_is_a_vectorization_that_auto_never_picks():
    assert PPOConfig(vectorization="fleet").vector_kind() == "fleet"
    assert {PPOConfig(vectorization="auto", num_envs=n).vector_kind() for n in (1, 2, 4, 64)} <= {"sync", "async"}
    assert AutoresetMode.SAME_STEP.value == "SameStep"  # what make_world_vec_env asks PrimitiveSpec.make_vector for


def test_a_tiny_ppo_run_trains_on_the_fleet(tmp_path):
    run = RunLayout(tmp_path / "run")
    train_ppo(_build_config(vectorization="fleet"), run.root, progress=False)
    config = json.loads(run.config.read_text())
    assert config["hyperparameters"]["vectorization"] == "fleet"
    status = json.loads(run.status.read_text())
    assert status["state"] == "finished" and status["step"] == 256
    assert run.best_actor.is_file()
