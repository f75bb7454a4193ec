"""TD3 collecting from many cars at once: the updates-per-step ratio and exact resume mid-episode."""

import json

import numpy as np
import pytest
import torch
from _run_support import StopAt

from primitives.learners import OffPolicyTrainer, resolve_config, resume, train
from primitives.learners.checkpoint import checkpoint_files
from primitives.learners.fleet_loop import FleetTrainer
from primitives.runs import RunLayout
from primitives.runs.metrics import read_metrics


def _config(**overrides):
    base = dict(total_steps=420, learning_starts=60, eval_every=160, eval_episodes=1, batch_size=16,
                hidden_dims=(32, 32), buffer_size=1000, actor_lr=1e-3, critic_lr=1e-3, num_envs=3,
                updates_per_step=0.5, average_actors_over=0.5)
    return resolve_config("forward-to-goal", "td3", "tuned", max_episode_steps=50, **{**base, **overrides})


@pytest.fixture(scope="module")
def straight_fleet_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("fleet") / "straight"
    train(_config(), path, progress=False)
    return RunLayout(path)


def test_three_cars_fill_the_buffer_and_half_an_update_runs_per_car_step(straight_fleet_run):
    metrics = read_metrics(straight_fleet_run.metrics)
    steps = metrics["steps"]
    assert steps["step"].tolist() == list(range(1, 421))
    updated = steps["step"][~np.isnan(steps["critic_loss"])]
    assert updated[0] == 61  # the first iteration once 60 steps are stored: its steps 61-63
    assert len(metrics["episodes"]["step"]) >= 3 * (420 // 3 // 50)  # every car's 50-step episodes are logged
    final = torch.load(checkpoint_files(straight_fleet_run)[-1][1], weights_only=True)
    assert final["algorithm"]["updates"] == (420 - 60) // 2  # 120 iterations of 3 car-steps, 1.5 updates each


def test_a_fleet_run_resumes_mid_episode_exactly_as_if_never_stopped(straight_fleet_run, tmp_path):
    interrupted = RunLayout(tmp_path / "interrupted")
    with pytest.raises(KeyboardInterrupt):
        train(_config(), interrupted.root, progress=False, callback=StopAt(300))
    blob = torch.load(checkpoint_files(interrupted)[-1][1], weights_only=True)
    assert any(len(car["actions"]) > 0 for car in blob["loop"]["fleet"]["cars"])  # cars were mid-episode
    trainer = OffPolicyTrainer.resume(interrupted.root)
    assert isinstance(trainer, FleetTrainer)
    trainer.close()
    resume(interrupted.root, progress=False, async_env=True)  # the cars in a child process: the same steps
    for stream in ("steps", "episodes", "evaluations"):
        assert (interrupted.metrics / f"{stream}.csv").read_text() == (
            straight_fleet_run.metrics / f"{stream}.csv").read_text(), stream
    best = json.loads(interrupted.best_evaluation.read_text())
    assert best == json.loads(straight_fleet_run.best_evaluation.read_text())
    assert best["averaged_steps"] == [321, 420]  # the evaluations in the second half (a fleet steps 3 cars at once)
    final = [torch.load(checkpoint_files(r)[-1][1], weights_only=True)["algorithm"]
             for r in (straight_fleet_run, interrupted)]
    for key, value in final[0]["actor"].items():
        assert torch.equal(value, final[1]["actor"][key]), key


def test_a_replay_that_does_not_end_where_the_checkpoint_did_is_refused(tmp_path, monkeypatch):
    run = RunLayout(tmp_path / "run")
    with pytest.raises(KeyboardInterrupt):
        train(_config(), run.root, progress=False, callback=StopAt(201))
    monkeypatch.setattr("envs.racecar.STEERING_ANGLE", 0.45)  # the simulator changed since the checkpoint
    with pytest.raises(ValueError, match="replayed episode does not end where the checkpoint's did"):
        OffPolicyTrainer.resume(run.root)


def test_the_cli_trains_with_many_cars_in_a_child_process_and_says_so_in_the_config(tmp_path, capsys):
    from primitives.cli import main

    out = tmp_path / "run"
    assert main(["train", "--algo", "td3", "--preset", "tuned", "--num-envs", "4", "--updates-per-step", "0.25",
                 "--steps", "240", "--learning-starts", "80", "--eval-every", "120", "--eval-episodes", "1",
                 "--hidden-dims", "16,16", "--batch-size", "8", "--buffer-size", "500", "--max-episode-steps", "30",
                 "--no-progress", "--out", str(out)]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["hyperparameters"]["num_envs"] == 4 and config["hyperparameters"]["updates_per_step"] == 0.25
    assert json.loads((out / "status.json").read_text())["state"] == "finished"
    final = torch.load(checkpoint_files(RunLayout(out))[-1][1], weights_only=True)
    assert final["algorithm"]["updates"] == (240 - 80) // 4  # a quarter of an update per car-step
