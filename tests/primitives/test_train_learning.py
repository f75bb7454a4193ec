"""A learning test that can fail: TD3 (tuned) and DDPG beat a random policy on a cheap forward-to-goal task.

The cheap task: 100-step episodes, and the angular-velocity threshold of equation 4 raised to
1 rad/s so that the chassis' vibration does not make every moving step score -1 on that term.
There, standing still (what an untrained actor does) and random actions both earn about 40 per
episode, steady half throttle about 60 and full throttle about 79; a learner has to find out
that driving forward pays.
"""

import numpy as np
import pytest
import torch

from primitives.learners import evaluate, make_run_env, resolve_config, train

MARGIN = 15.0
"""Evaluation reward a learner must gain over the random policy (about 40 on this task)."""


def _build_config(algo: str, **overrides):
    base = dict(
        total_steps=8000, learning_starts=500, eval_every=1000, eval_episodes=3, hidden_dims=(64, 64),
    )
    return resolve_config(
        "forward-to-goal", algo, "tuned", max_episode_steps=100, env_kwargs={"angular_threshold": 1.0},
        **{**base, **overrides},
    )


class _RandomActor(torch.nn.Module):
    def __init__(self, seed: int) -> None:
        super().__init__()
        self.generator = torch.Generator().manual_seed(seed)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.rand(obs.shape[0], 2, generator=self.generator) * 2 - 1


@pytest.fixture(scope="module")
def random_reward():
    config = _build_config("td3")
    env = make_run_env(config)
    seeds = np.random.SeedSequence(0, spawn_key=(3,)).generate_state(3).tolist()  # the runs' evaluation seeds
    result = evaluate(_RandomActor(0), env, seeds, step=0)
    env.close()
    return result.mean_reward


@pytest.mark.parametrize("algo", ["td3", "ddpg"])
def test_learner_beats_a_random_policy_by_a_clear_margin(algo, random_reward, tmp_path):
    best = train(_build_config(algo), tmp_path / algo, progress=False)
    assert best["mean_reward"] > random_reward + MARGIN, (best["mean_reward"], random_reward)
