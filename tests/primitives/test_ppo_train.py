"""PPO runs: the shared run layout, interrupt and resume, registering like TD3, learning on a cheap task."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch

from primitives import OnnxPolicy, get_spec
from primitives.export import register_run
from primitives.export.parity import PARITY_ATOL, record_observations
from primitives.learners.actor_file import load_actor
from primitives.learners.evaluation import evaluate
from primitives.learners.ppo import (
    PPOConfig,
    PPORunConfig,
    PPOTrainer,
    evaluation_seeds,
    resolve_ppo_config,
    resume_ppo,
    train_ppo,
)
from primitives.learners.ppo.config import parse_value
from primitives.runs import RunLayout
from primitives.runs.metrics import read_metrics

PRIMITIVE = "forward-to-goal"
NEAR_GOAL = {"goal_distance": [1.5, 2.0]}
"""The cheap task: the training world with the goal 1.5 to 2 m ahead."""
TINY = {"num_envs": 2, "num_steps_per_env": 32, "num_mini_batches": 2, "num_learning_epochs": 2,
        "eval_every": 128, "eval_episodes": 1, "vectorization": "sync", "total_steps": 256, "seed": 3}
"""4 iterations of 64 steps, an evaluation every 2."""


def _build_config(**overrides) -> PPORunConfig:
    return resolve_ppo_config(PRIMITIVE, "thesis", env_kwargs=NEAR_GOAL, max_episode_steps=200, **{**TINY, **overrides})


def _read_jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    run = RunLayout(tmp_path_factory.mktemp("ppo") / "run")
    train_ppo(_build_config(), run.root, progress=False)
    return run


def test_a_run_writes_the_shared_layout(tiny_run):
    config = json.loads(tiny_run.config.read_text())
    assert {k: config[k] for k in ("primitive", "algo", "preset", "seed", "total_steps", "world")} == {
        "primitive": PRIMITIVE, "algo": "ppo", "preset": "thesis", "seed": 3, "total_steps": 256, "world": "training"}
    assert PPORunConfig.from_dict(config) == _build_config()
    status = json.loads(tiny_run.status.read_text())
    assert status["state"] == "finished" and status["step"] == 256

    best = json.loads(tiny_run.best_evaluation.read_text())
    assert {"step", "mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate"} <= set(best)
    assert best["seeds"] == evaluation_seeds(3, 1)  # the off-policy loop's rule: same starts as TD3 and DDPG
    metrics = read_metrics(tiny_run.metrics)
    assert metrics["evaluations"]["step"].tolist() == [0, 128, 256]
    assert best["mean_reward"] == pytest.approx(metrics["evaluations"]["mean_reward"].max(), rel=1e-8)
    steps = metrics["steps"]
    rewards = ~np.isnan(steps["reward"])
    assert steps["step"][rewards].tolist() == list(range(1, 257))
    assert steps["step"][~rewards].tolist() == [64, 128, 192, 256]  # one loss row per iteration
    assert np.isfinite(steps["critic_loss"][~rewards]).all() and np.isfinite(steps["actor_loss"][~rewards]).all()

    iterations = _read_jsonl(tiny_run.metrics / "iterations.jsonl")
    assert [r["iteration"] for r in iterations] == [0, 1, 2, 3] and [r["step"] for r in iterations] == [64, 128,
                                                                                                          192, 256]
    assert all("Loss/entropy" in r and "Model/mean_policy_std" in r for r in iterations)
    assert "Learning iteration 3/4" in (tiny_run.metrics / "rsl_rl.log").read_text()

    actor = load_actor(tiny_run.best_actor)
    assert (actor.obs_dim, actor.action_dim, actor.normalize_obs) == (414, 2, True)
    assert sorted(p.name for p in tiny_run.checkpoints.glob("model_*.pt")) == ["model_1.pt", "model_3.pt"]
    saved = torch.load(tiny_run.checkpoints / "model_3.pt", weights_only=False)
    assert saved["iter"] == 3 and {k: saved["infos"][k] for k in ("iterations", "steps")} == {
        "iterations": 4, "steps": 256}
    assert (tiny_run.plots / "overview.png").stat().st_size > 0 and tiny_run.recording.stat().st_size > 0


def test_an_interrupted_run_resumes_from_its_newest_checkpoint(tmp_path):
    run = RunLayout(tmp_path / "run")

    def stop_after_three_iterations(trainer):
        if trainer.iterations == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_ppo(_build_config(), run.root, progress=False, callback=stop_after_three_iterations)
    status = json.loads(run.status.read_text())
    assert status["state"] == "interrupted" and status["step"] == 128 and status["interrupted_at"] == 192

    trainer = PPOTrainer.resume(run.root)
    assert (trainer.step, trainer.iterations, trainer.checkpoint_step) == (128, 2, 128)
    trainer.run(progress=False)
    assert json.loads(run.status.read_text())["state"] == "finished"
    assert [r["iteration"] for r in _read_jsonl(run.metrics / "iterations.jsonl")] == [0, 1, 2, 3]
    assert read_metrics(run.metrics)["evaluations"]["step"].tolist() == [0, 128, 256]
    with pytest.raises(ValueError, match="already finished"):
        resume_ppo(run.root)


def test_runs_refuse_what_they_cannot_do(tiny_run, tmp_path):
    with pytest.raises(FileExistsError, match="already holds a run"):
        train_ppo(_build_config(), tiny_run.root, progress=False)
    with pytest.raises(FileNotFoundError, match="not a run directory"):
        PPOTrainer.resume(tmp_path / "missing")
    shutil.copytree(tiny_run.root, tmp_path / "td3")
    config = json.loads((tmp_path / "td3" / "config.json").read_text())
    (tmp_path / "td3" / "config.json").write_text(json.dumps({**config, "algo": "td3"}))
    with pytest.raises(ValueError, match="not a PPO one"):
        PPOTrainer.resume(tmp_path / "td3")
    shutil.copytree(tiny_run.root, tmp_path / "corrupt")
    (tmp_path / "corrupt" / "status.json").write_text(json.dumps({"state": "interrupted", "step": 256}))
    (tmp_path / "corrupt" / "checkpoints" / "model_3.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="model_3.pt is corrupt or not a PPO checkpoint"):
        PPOTrainer.resume(tmp_path / "corrupt")
    with pytest.raises(ValueError, match="no PPO preset 'fast'"):
        resolve_ppo_config(PRIMITIVE, "fast")
    with pytest.raises(ValueError, match="no world 'moon'"):
        resolve_ppo_config(PRIMITIVE, world="moon")
    with pytest.raises(ValueError, match="unknown PPO hyperparameter"):
        resolve_ppo_config(PRIMITIVE, learning_rat=1e-3)
    with pytest.raises(ValueError, match="num_mini_batches must be <= num_envs x num_steps_per_env = 8"):
        PPOConfig(num_envs=1, num_steps_per_env=8, num_mini_batches=16)
    assert parse_value("critic_hidden_dims", "256,128,64") == (256, 128, 64)
    assert parse_value("total_steps", "2e5") == 200_000 and parse_value("normalize_obs", "no") is False


def test_a_ppo_run_registers_and_its_onnx_actor_matches_torch(tiny_run, tmp_path):
    obs = record_observations(get_spec(PRIMITIVE), 200, seed=5)
    manifest = register_run(tiny_run.root, tmp_path / "store", env_observations=obs)
    assert manifest["algorithm"] == "ppo" and manifest["training_steps"] == manifest["evaluation"]["step"]
    assert max(manifest["onnx"]["parity"].values()) <= PARITY_ATOL
    policy = OnnxPolicy(tmp_path / "store" / PRIMITIVE / str(manifest["version"]))
    with torch.no_grad():
        expected = load_actor(tiny_run.best_actor)(torch.from_numpy(obs)).numpy()
    assert np.abs(policy.act(obs) - expected).max() <= PARITY_ATOL
    assert np.abs(policy.act(obs[0]) - expected[0]).max() <= PARITY_ATOL


class _RandomActor(torch.nn.Module):
    """Uniform actions in [-1, 1], seeded: the baseline a learner must beat."""

    def __init__(self, seed: int):
        super().__init__()
        self.generator = torch.Generator().manual_seed(seed)

    def forward(self, obs):
        return torch.rand(obs.shape[0], 2, generator=self.generator) * 2 - 1


CHEAP = {"num_envs": 2, "num_steps_per_env": 256, "eval_every": 4096, "eval_episodes": 3, "vectorization": "sync",
         "total_steps": 8192, "seed": 0}
"""16 iterations of 512 steps on the cheap task, an evaluation (3 episodes) every 8."""


def test_a_short_ppo_run_beats_a_random_policy_and_its_own_start(tmp_path):
    config = resolve_ppo_config(PRIMITIVE, "thesis", env_kwargs=NEAR_GOAL, **CHEAP)
    best = train_ppo(config, tmp_path / "run", progress=False)
    start = read_metrics(RunLayout(tmp_path / "run").metrics)["evaluations"]["mean_reward"][0]
    env = get_spec(PRIMITIVE).make(**NEAR_GOAL)
    try:
        baseline = evaluate(_RandomActor(0), env, evaluation_seeds(0, 3), step=0)
    finally:
        env.close()
    assert best["step"] > 0
    assert best["mean_reward"] > baseline.mean_reward + 30.0, (best, baseline)
    assert best["mean_reward"] > start + 30.0, (best, start)
