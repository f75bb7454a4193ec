"""PPO's actor is the project's Actor: the conversion is exact, and rsl-rl-lib's own ONNX export agrees."""

from __future__ import annotations

import functools

import numpy as np
import onnxruntime as ort
import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import GaussianDistribution
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from primitives import get_spec
from primitives.export.parity import PARITY_ATOL, random_observations, record_observations
from primitives.learners import Actor
from primitives.learners.ppo import OBS_GROUP, ActorMeanModel, PPOConfig, make_world_vec_env, to_actor

PRIMITIVE = "forward-to-goal"


@functools.cache
def _observations() -> np.ndarray:
    obs = record_observations(get_spec(PRIMITIVE), 300, seed=2)
    obs.setflags(write=False)
    return obs


def _build_model(normalize_obs: bool = True, **overrides) -> ActorMeanModel:
    obs = torch.from_numpy(_observations().copy())
    groups = {"actor": [OBS_GROUP], "critic": [OBS_GROUP]}
    kwargs = {"hidden_dims": (400, 300), "obs_normalization": normalize_obs,
              "distribution_cfg": {"class_name": GaussianDistribution, "init_std": 0.5}, **overrides}
    torch.manual_seed(0)
    model = ActorMeanModel(TensorDict({OBS_GROUP: obs[:4]}, batch_size=[4]), groups, "actor", 2, **kwargs)
    model.train()
    model.update_normalization(TensorDict({OBS_GROUP: obs}, batch_size=[len(obs)]))
    with torch.no_grad():  # move the weights away from their initialisation
        for p in model.mlp.parameters():
            p.add_(0.05 * torch.randn_like(p))
    return model


@pytest.mark.parametrize("normalize_obs", [True, False])
def test_to_actor_gives_exactly_the_models_deterministic_output(normalize_obs):
    model = _build_model(normalize_obs)
    actor = to_actor(model)
    assert isinstance(actor, Actor) and actor.normalize_obs is normalize_obs and not actor.training
    assert (actor.obs_dim, actor.action_dim, actor.hidden_dims) == (414, 2, (400, 300))
    obs = torch.from_numpy(_observations().copy())
    with torch.no_grad():
        expected = model(TensorDict({OBS_GROUP: obs}, batch_size=[len(obs)]))
        torch.testing.assert_close(actor(obs), expected, rtol=0.0, atol=0.0)
    assert expected.abs().max() <= 1.0 and expected.std() > 0.01
    if normalize_obs:
        torch.testing.assert_close(actor.normalizer.mean, model.obs_normalizer.mean, rtol=0.0, atol=0.0)
        assert actor.normalizer.count == len(obs)


@pytest.mark.parametrize("normalize_obs", [True, False])
def test_an_encoder_sits_before_the_normaliser_and_travels_into_the_actor(normalize_obs):
    model = _build_model(normalize_obs, encoder="goal-bearing", hidden_dims=(64, 64))
    actor = to_actor(model)
    assert actor.encoder_name == "goal-bearing" and actor.feature_dim == 108 and actor.obs_dim == 414
    obs = torch.from_numpy(_observations().copy())
    with torch.no_grad():
        expected = model(TensorDict({OBS_GROUP: obs}, batch_size=[len(obs)]))
        torch.testing.assert_close(actor(obs), expected, rtol=0.0, atol=0.0)
    assert expected.std() > 0.01
    if normalize_obs:  # the statistics are over the 108 features, fed raw observations by rsl-rl-lib
        features = actor.encoder(obs)
        torch.testing.assert_close(actor.normalizer.mean, features.mean(0), rtol=1e-4, atol=1e-4)


def test_to_actor_copies_so_later_training_does_not_change_the_saved_actor():
    model = _build_model()
    actor = to_actor(model)
    before = [p.clone() for p in actor.parameters()]
    with torch.no_grad():
        for p in model.parameters():
            p.add_(1.0)
    assert all(torch.equal(a, b) for a, b in zip(actor.parameters(), before, strict=True))


def test_the_model_refuses_what_an_actor_cannot_be():
    with pytest.raises(ValueError, match="two hidden layers"):
        _build_model(hidden_dims=(64, 64, 64))
    with pytest.raises(ValueError, match="needs a distribution_cfg"):
        _build_model(distribution_cfg=None)
    with pytest.raises(TypeError, match="converts an ActorMeanModel"):
        to_actor(Actor(414, 2))


@pytest.mark.filterwarnings("ignore::FutureWarning")
def test_rsl_rl_onnx_export_of_the_policy_matches_the_converted_actor(tmp_path):
    env = make_world_vec_env(PRIMITIVE, 1, seed=0)
    try:
        config = PPOConfig(num_envs=1, num_steps_per_env=8, num_mini_batches=1)
        torch.manual_seed(0)
        runner = OnPolicyRunner(env, config.runner_cfg(ActorMeanModel, GaussianDistribution, PPO, MLPModel), None)
    finally:
        env.close()
    model = runner.alg.get_policy()
    trained = _build_model()
    model.load_state_dict(trained.state_dict())  # normaliser statistics and moved weights
    runner.export_policy_to_onnx(str(tmp_path))  # rsl-rl-lib's own export path (batch 1, input "obs")
    session = ort.InferenceSession(str(tmp_path / "policy.onnx"), providers=["CPUExecutionProvider"])
    actor = to_actor(model)
    for obs in (_observations()[:64], random_observations(_observations(), 64, seed=1)):
        got = np.concatenate([session.run(None, {"obs": row[None]})[0] for row in obs])
        with torch.no_grad():
            expected = actor(torch.from_numpy(obs.copy())).numpy()
        assert np.abs(got - expected).max() <= PARITY_ATOL
