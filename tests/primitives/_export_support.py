"""Shared helpers of the export, store and policy tests: a small trained actor and run directories."""

from __future__ import annotations

import copy
import functools
import json
from pathlib import Path

import numpy as np
import torch

from envs import OBS_LAYOUT
from primitives import get_spec
from primitives.export.parity import record_observations
from primitives.learners import Actor
from primitives.learners.actor_file import save_actor
from primitives.runs import RunLayout

PRIMITIVE = "forward-to-goal"


@functools.cache
def env_observations() -> np.ndarray:
    """(1000, 414) float32 observations recorded from the training world (once per test process)."""
    obs = record_observations(get_spec(PRIMITIVE), 1000, seed=0)
    obs.setflags(write=False)
    return obs


def lane_keeping(obs: np.ndarray) -> np.ndarray:
    """(B, 2) actions of a simple controller: steady throttle, steer back onto the +y axis."""
    x = obs[:, OBS_LAYOUT["position"]][:, 0]
    qx, qy, qz, qw = obs[:, OBS_LAYOUT["orientation"]].T
    heading = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)) - np.pi / 2
    steering = np.clip(-1.5 * x - 2.0 * heading, -1.0, 1.0)
    return np.stack([np.full_like(steering, 0.7), steering], axis=1).astype(np.float32)


@functools.cache
def _trained_state(normalize_obs: bool, steps: int) -> dict:
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # on a shared 2-core machine, two threads make this ten times slower
    try:
        return _fit(normalize_obs, steps)
    finally:
        torch.set_num_threads(threads)


def _fit(normalize_obs: bool, steps: int) -> dict:
    torch.manual_seed(0)
    actor = Actor(414, 2, normalize_obs=normalize_obs)
    obs = torch.from_numpy(env_observations().copy())
    target = torch.from_numpy(lane_keeping(env_observations()))
    actor.train()
    actor.update_normalizer(obs)
    optimizer = torch.optim.Adam(actor.parameters(), lr=1e-3)
    generator = torch.Generator().manual_seed(0)
    for _ in range(steps):
        batch = torch.randint(0, len(obs), (128,), generator=generator)
        loss = torch.nn.functional.mse_loss(actor(obs[batch]), target[batch])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    return copy.deepcopy(actor.eval().state_dict())


def small_trained_actor(normalize_obs: bool = True, steps: int = 300) -> Actor:
    """A thesis-sized actor fitted for ``steps`` Adam steps to imitate ``lane_keeping`` (cached)."""
    actor = Actor(414, 2, normalize_obs=normalize_obs)
    actor.load_state_dict(_trained_state(normalize_obs, steps))
    return actor.eval()


def _build_run_dir(tmp_path: Path, *, name: str = "run", actor: Actor | None = None, **overrides) -> Path:
    """A finished run directory in the trainer's layout; ``overrides`` replace config keys, or
    ``state`` (status.json) and ``evaluation`` (merged into best/evaluation.json)."""
    layout = RunLayout(tmp_path / name)
    state = overrides.pop("state", "finished")
    evaluation = {
        "step": 2000,
        "mean_reward": 123.5,
        "std_reward": 4.25,
        "episode_rewards": [120.0, 127.0],
        "success_rate": 0.5,
        "collision_rate": 0.0,
        **overrides.pop("evaluation", {}),
    }
    config = {
        "primitive": PRIMITIVE,
        "algo": "td3",
        "preset": "thesis",
        "seed": 7,
        "total_steps": 2000,
        "world": "training",
        "hyperparameters": {"batch_size": 100, "gamma": 0.99},
        **overrides,
    }
    layout.best.mkdir(parents=True)
    layout.config.write_text(json.dumps(config))
    layout.status.write_text(json.dumps({"state": state, "step": config["total_steps"]}))
    layout.best_evaluation.write_text(json.dumps(evaluation))
    save_actor(actor if actor is not None else small_trained_actor(), layout.best_actor)
    return layout.root
