"""Training runs: the run directory, exact resume, interrupts, and refusing bad checkpoints."""

import filecmp
import json
import shutil

import pytest
import torch
from _run_support import StopAt
from rerun.chunk import RrdReader

from primitives.learners import OffPolicyTrainer, resolve_config, resume, train
from primitives.learners.actor_file import load_actor
from primitives.learners.checkpoint import checkpoint_files
from primitives.runs import RunLayout
from primitives.runs.metrics import STREAMS, read_metrics

INTERRUPT_AT = 250


def _build_config(**overrides):
    base = dict(
        total_steps=400, learning_starts=60, eval_every=100, eval_episodes=1, batch_size=16, hidden_dims=(32, 32),
        buffer_size=1000, actor_lr=1e-3, critic_lr=1e-3,
    )
    return resolve_config("forward-to-goal", "td3", "tuned", max_episode_steps=50, **{**base, **overrides})


def _interrupted_run(path, **overrides):
    with pytest.raises(KeyboardInterrupt):
        train(_build_config(**overrides), path, progress=False, callback=StopAt(INTERRUPT_AT))
    return RunLayout(path)


def _same_metrics(a: RunLayout, b: RunLayout) -> bool:
    return all(filecmp.cmp(a.metrics / f"{s}.csv", b.metrics / f"{s}.csv", shallow=False) for s in STREAMS)


@pytest.fixture(scope="module")
def straight_run(tmp_path_factory):
    layout = RunLayout(tmp_path_factory.mktemp("runs") / "straight")
    train(_build_config(), layout.root, progress=False)
    return layout


@pytest.fixture(scope="module")
def interrupted_run(tmp_path_factory):
    return _interrupted_run(tmp_path_factory.mktemp("runs") / "interrupted")


def test_run_directory_holds_config_metrics_checkpoints_best_plots_and_recording(straight_run):
    layout = straight_run
    config = json.loads(layout.config.read_text())
    assert {k: config[k] for k in ("primitive", "algo", "preset", "seed", "total_steps", "world")} == {
        "primitive": "forward-to-goal", "algo": "td3", "preset": "tuned", "seed": 0, "total_steps": 400,
        "world": "varied"}
    assert config["env_kwargs"] == {"reward": "arrive", "effort_weight": 0.5, "yaw_rate_scale": 0.1}
    assert config["hyperparameters"]["warmup"] == "scripted" and config["hyperparameters"]["prior_fraction"] == 0.5
    assert config["hyperparameters"]["actor_lr"] == 1e-3
    assert json.loads(layout.status.read_text())["state"] == "finished"
    evaluation = json.loads(layout.best_evaluation.read_text())
    assert {"step", "mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate"} <= set(evaluation)
    metrics = read_metrics(layout.metrics)
    assert metrics["steps"]["step"].tolist() == list(range(1, 401))
    assert metrics["evaluations"]["step"].tolist() == [100, 200, 300, 400]
    assert evaluation["mean_reward"] == pytest.approx(max(metrics["evaluations"]["mean_reward"]))
    assert load_actor(layout.best_actor).hidden_dims == (32, 32)
    assert checkpoint_files(layout)
    assert {p.name for p in layout.plots.glob("*.png")} >= {
        "actor_loss.png", "critic_loss.png", "average_reward.png", "evaluation_reward.png", "episode_reward.png",
        "step_reward.png"}
    summary = str(RrdReader(layout.recording).store().summary())
    for entity in ("metrics/loss/actor", "metrics/loss/critic", "metrics/reward/evaluation", "metrics/reward/step"):
        assert f"/{entity} " in summary
    assert "/metrics/reward/step rows=400" in summary


def test_interrupt_keeps_the_last_checkpoint_and_marks_the_run_interrupted(interrupted_run):
    status = json.loads(interrupted_run.status.read_text())
    assert status["state"] == "interrupted" and status["interrupted_at"] == INTERRUPT_AT
    (step, path), *_ = reversed(checkpoint_files(interrupted_run))
    assert step == status["step"] and step < INTERRUPT_AT
    assert torch.load(path, weights_only=True)["step"] == step
    assert read_metrics(interrupted_run.metrics)["steps"]["step"].max() == step


def test_resume_continues_exactly_as_if_never_stopped(straight_run, interrupted_run, tmp_path):
    _assert_resumes_exactly(straight_run, interrupted_run, tmp_path)


def test_resume_with_bfloat16_updates_continues_exactly_as_if_never_stopped(tmp_path):
    straight = RunLayout(tmp_path / "straight")
    train(_build_config(matmul_dtype="bfloat16"), straight.root, progress=False)
    interrupted = _interrupted_run(tmp_path / "interrupted", matmul_dtype="bfloat16")
    _assert_resumes_exactly(straight, interrupted, tmp_path)


def _assert_resumes_exactly(straight_run: RunLayout, interrupted_run: RunLayout, tmp_path) -> None:
    resumed = RunLayout(tmp_path / "resumed")
    shutil.copytree(interrupted_run.root, resumed.root)
    resume(resumed.root, progress=False)
    assert json.loads(resumed.status.read_text())["state"] == "finished"
    assert _same_metrics(straight_run, resumed)
    assert json.loads(resumed.best_evaluation.read_text()) == json.loads(straight_run.best_evaluation.read_text())
    final = [torch.load(checkpoint_files(r)[-1][1], weights_only=True)["algorithm"] for r in (straight_run, resumed)]
    for name in ("actor", "critic_target"):
        for key, value in final[0][name].items():
            assert torch.equal(value, final[1][name][key]), f"{name}.{key}"


def test_same_seed_gives_the_same_metrics_with_the_env_in_a_child_process(straight_run, tmp_path):
    train(_build_config(), tmp_path / "again", progress=False, async_env=True)
    assert _same_metrics(straight_run, RunLayout(tmp_path / "again"))


def test_a_different_seed_gives_different_metrics(straight_run, tmp_path):
    train(_build_config(seed=1, total_steps=100), tmp_path / "other", progress=False)
    other = read_metrics(tmp_path / "other" / "metrics")["steps"]["reward"]
    assert not (other == read_metrics(straight_run.metrics)["steps"]["reward"][:100]).all()


def test_a_corrupt_checkpoint_is_a_clear_error_and_is_left_untouched(interrupted_run, tmp_path):
    layout = RunLayout(tmp_path / "run")
    shutil.copytree(interrupted_run.root, layout.root)
    _, latest = checkpoint_files(layout)[-1]
    latest.write_bytes(latest.read_bytes()[:1000])
    damaged, status = latest.read_bytes(), layout.status.read_text()
    with pytest.raises(ValueError, match=rf"checkpoint .*{latest.name} is corrupt or unreadable"):
        OffPolicyTrainer.resume(layout.root)
    assert latest.read_bytes() == damaged and layout.status.read_text() == status


def test_a_checkpoint_of_another_config_is_refused(interrupted_run, tmp_path):
    layout = RunLayout(tmp_path / "run")
    shutil.copytree(interrupted_run.root, layout.root)
    config = json.loads(layout.config.read_text())
    config["hyperparameters"]["critic_lr"] = 0.5
    layout.config.write_text(json.dumps(config))
    before = {p: p.read_bytes() for p in layout.checkpoints.iterdir() if p.is_file()}
    with pytest.raises(ValueError, match=r"another config .*differs in \['hyperparameters'\]"):
        OffPolicyTrainer.resume(layout.root)
    assert {p: p.read_bytes() for p in before} == before


def test_a_finished_run_is_not_resumed_and_a_run_directory_is_not_reused(straight_run):
    with pytest.raises(ValueError, match="already finished at step 400"):
        OffPolicyTrainer.resume(straight_run.root)
    with pytest.raises(FileExistsError, match="already holds a run"):
        OffPolicyTrainer.create(_build_config(), straight_run.root)
