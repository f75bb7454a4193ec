"""The run lifecycle both trainers share: one process per run directory, checksummed checkpoints,
recovery from kills at the worst moments, and PPO under SIGTERM."""

import dataclasses
import json
import os
import shutil
import subprocess

import pytest
from _run_support import CLI, ENV, StopAt, sigterm_once_checkpointed

from primitives.cli import main
from primitives.learners import OffPolicyTrainer, resolve_config, train
from primitives.learners.checkpoint import checkpoint_files
from primitives.learners.ppo import PPOTrainer, resolve_ppo_config
from primitives.runs import RunLayout
from primitives.runs.checksum import checksum_path
from primitives.runs.lifecycle import RunInUseError, RunLock


def _config(**overrides):
    base = dict(total_steps=130, learning_starts=40, eval_every=50, eval_episodes=1, batch_size=8,
                hidden_dims=(16, 16), buffer_size=500, keep_checkpoints=3)
    return resolve_config("forward-to-goal", "td3", "tuned", max_episode_steps=30, **{**base, **overrides})


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    layout = RunLayout(tmp_path_factory.mktemp("lifecycle") / "finished")
    train(_config(), layout.root, progress=False)
    return layout


def _copy(layout: RunLayout, to) -> RunLayout:
    shutil.copytree(layout.root, to)
    return RunLayout(to)


def test_a_second_process_cannot_train_into_a_run_directory_in_use(tmp_path):
    out = tmp_path / "run"
    holder = OffPolicyTrainer.create(_config(), out)
    try:
        with pytest.raises(RunInUseError, match=f"PID {os.getpid()}"):
            OffPolicyTrainer.resume(out)
        second = subprocess.run([*CLI, "train", "--out", str(out), "--steps", "60", "--no-progress", "--sync-env"],
                                env=ENV, capture_output=True, text=True, timeout=120)
        assert second.returncode == 2
        assert f"in use by another training process (PID {os.getpid()})" in second.stderr
    finally:
        holder.close()
    assert json.loads((out / "config.json").read_text())["total_steps"] == 130  # the holder's, untouched
    RunLock(out).release()  # released: the directory can be taken again


def test_a_checkpoint_with_flipped_bytes_is_refused_naming_the_last_good_one(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train(_config(total_steps=400), out, progress=False, callback=StopAt(200))
    layout = RunLayout(out)
    (old_step, old), (_, newest) = checkpoint_files(layout)[-2:]
    assert checksum_path(newest).is_file()
    data = bytearray(newest.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 64] = bytes(b ^ 0xFF for b in data[middle:middle + 64])
    newest.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=f"damaged.*the last good checkpoint is {old.name}"):
        OffPolicyTrainer.resume(out)
    assert newest.read_bytes() == bytes(data)  # left as it was
    newest.unlink()
    trainer = OffPolicyTrainer.resume(out)
    assert trainer.step == old_step
    trainer.close()


def test_a_truncated_replay_chunk_is_a_clear_error_naming_the_file(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        train(_config(total_steps=400), out, progress=False, callback=StopAt(200))
    chunk = sorted((out / "checkpoints" / "replay").glob("rows-*.npz"))[-1]
    chunk.write_bytes(chunk.read_bytes()[:100])
    checksum_path(chunk).unlink()  # no checksum to catch it: the file itself must be diagnosed
    with pytest.raises(ValueError, match=f"replay chunk {chunk} is corrupt"):
        OffPolicyTrainer.resume(out)


def test_resume_cleans_the_temporary_files_of_killed_writes(finished_run, tmp_path):
    layout = _copy(finished_run, tmp_path / "run")
    stale = [layout.checkpoints / ".step-000000100.pt.abc123.tmp", layout.metrics / ".steps.csv.x1.tmp"]
    for path in stale:
        path.write_bytes(b"\0" * 1000)
    layout.status.write_text(json.dumps({"state": "interrupted", "step": 100}))
    for path in checkpoint_files(layout)[-1:]:
        path[1].unlink()
    OffPolicyTrainer.resume(layout.root).close()
    assert not any(path.exists() for path in stale)


def test_a_kill_just_after_the_final_checkpoint_is_finished_by_resume(finished_run, tmp_path):
    layout = _copy(finished_run, tmp_path / "run")
    assert checkpoint_files(layout)[-1][0] == 130  # mid-episode: 130 is not a multiple of 30
    layout.status.write_text(json.dumps({"state": "running", "step": 130}))
    shutil.rmtree(layout.plots)
    layout.recording.unlink()
    assert main(["train", "--resume", str(layout.root), "--no-progress", "--sync-env"]) == 0
    status = json.loads(layout.status.read_text())
    assert status["state"] == "finished" and status["step"] == 130
    assert (layout.plots / "overview.png").is_file() and layout.recording.is_file()
    assert main(["export", str(layout.root), "--store", str(tmp_path / "store")]) == 0


def test_a_kill_after_finished_before_the_report_is_recovered_by_resume(finished_run, tmp_path, capsys):
    layout = _copy(finished_run, tmp_path / "run")
    shutil.rmtree(layout.plots)
    layout.recording.unlink()
    assert main(["train", "--resume", str(layout.root)]) == 0
    assert "wrote its missing plots and recording" in capsys.readouterr().err
    assert (layout.plots / "overview.png").is_file() and layout.recording.is_file()
    assert main(["train", "--resume", str(layout.root)]) == 2  # whole now: nothing to resume
    assert "already finished" in capsys.readouterr().err


def test_a_failed_setup_leaves_no_run_directory(tmp_path):
    with pytest.raises(ValueError, match="unknown env argument"):
        OffPolicyTrainer.create(dataclasses.replace(_config(), env_kwargs={"bogus": 1}), tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_ppo_under_sigterm_records_interrupted_and_resumes(tmp_path):
    out = tmp_path / "run"
    flags = ["--algo", "ppo", "--preset", "thesis", "--num-envs", "2", "--num-steps-per-env", "32",
             "--num-mini-batches", "2", "--num-learning-epochs", "1", "--eval-every", "64", "--eval-episodes", "1",
             "--vectorization", "sync", "--steps", "1280", "--max-episode-steps", "50", "--no-progress"]
    returncode, stderr = sigterm_once_checkpointed(out, flags, 128)
    assert returncode == 130, stderr
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted" and 128 <= status["step"] < 1280, status
    trainer = PPOTrainer.resume(out)
    assert trainer.step == status["step"]
    trainer.run(progress=False)
    assert json.loads((out / "status.json").read_text())["state"] == "finished"


def test_ppo_checkpoints_carry_checksums_that_resume_verifies(tmp_path):
    config = resolve_ppo_config("forward-to-goal", "thesis", max_episode_steps=50, num_envs=2, num_steps_per_env=32,
                                num_mini_batches=2, num_learning_epochs=1, eval_every=64, eval_episodes=1,
                                vectorization="sync", total_steps=256)

    def stop(trainer):
        if trainer.iterations == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        PPOTrainer.create(config, tmp_path / "run").run(progress=False, callback=stop)
    newest = sorted((tmp_path / "run" / "checkpoints").glob("model_*.pt"))[-1]
    assert checksum_path(newest).is_file()
    data = bytearray(newest.read_bytes())
    data[len(data) // 2] ^= 0xFF
    newest.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="damaged"):
        PPOTrainer.resume(tmp_path / "run")
