"""``primitives train``: flags, defaults, resume from the command line, SIGTERM."""

import json
from pathlib import Path

from _run_support import sigterm_once_checkpointed

from primitives.cli import main
from primitives.cli.train import default_run_dir

SMALL = [
    "--steps", "120", "--learning-starts", "40", "--eval-every", "60", "--eval-episodes", "1",
    "--hidden-dims", "16,16", "--batch-size", "8", "--buffer-size", "500", "--max-episode-steps", "30",
    "--no-progress", "--sync-env",
]


def test_train_writes_a_run_with_the_flags_as_its_config_and_registers_it(tmp_path, capsys):
    out, store = tmp_path / "run", tmp_path / "store"
    assert main(["train", "--algo", "ddpg", "--preset", "thesis", "--seed", "3", "--actor-lr", "5e-4",
                 "--env", "goal_distance=2.5", "--out", str(out), "--register", "--store", str(store), *SMALL]) == 0
    config = json.loads((out / "config.json").read_text())
    assert (config["algo"], config["preset"], config["seed"], config["total_steps"]) == ("ddpg", "thesis", 3, 120)
    assert config["hyperparameters"]["actor_lr"] == 5e-4
    assert config["hyperparameters"]["critic_lr"] == 1e-2  # the thesis's DDPG value, not overridden
    assert config["env_kwargs"] == {"goal_distance": 2.5} and config["max_episode_steps"] == 30
    assert json.loads((out / "status.json").read_text())["state"] == "finished"
    printed = capsys.readouterr().out
    assert "best evaluation at step" in printed and "registered forward-to-goal@1" in printed
    manifest = json.loads((store / "forward-to-goal" / "1" / "manifest.json").read_text())
    assert (manifest["algorithm"], manifest["seed"]) == ("ddpg", 3)


def test_default_run_directory_names_primitive_algo_preset_and_seed():
    assert default_run_dir("forward-to-goal", "td3", "tuned", 0) == Path("runs/forward-to-goal-td3-tuned-s0")


def test_user_errors_exit_2_with_one_line(tmp_path, capsys):
    assert main(["train", "--preset", "fast", "--out", str(tmp_path / "x"), *SMALL]) == 2
    assert "no preset 'fast'" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "y"), *SMALL, "--gamma", "2"]) == 2
    assert "gamma must be in [0, 1], got 2.0" in capsys.readouterr().err
    assert main(["train", "--resume", str(tmp_path / "nothing"), "--steps", "5"]) == 2
    assert "drop --steps" in capsys.readouterr().err


def test_sigterm_leaves_an_interrupted_run_that_resumes_to_the_end(tmp_path):
    out = tmp_path / "run"
    flags = list(SMALL)
    flags[flags.index("--steps") + 1] = "500"
    flags[flags.index("--eval-every") + 1] = "30"
    returncode, stderr = sigterm_once_checkpointed(out, flags, 60)
    assert returncode == 130, stderr
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "interrupted" and 60 <= status["step"] < 500
    assert f"primitives train --resume {out}" in stderr

    assert main(["train", "--resume", str(out), "--no-progress", "--sync-env"]) == 0
    assert json.loads((out / "status.json").read_text())["state"] == "finished"


def test_an_unknown_env_argument_or_an_infinite_rate_is_refused_before_any_run_exists(tmp_path, capsys):
    assert main(["train", "--out", str(tmp_path / "x"), *SMALL, "--env", "bogus=1"]) == 2
    assert "unknown env argument(s) ['bogus']; known: " in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "y"), *SMALL, "--actor-lr", "inf"]) == 2
    assert "actor_lr must be a finite number, got inf" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_unwritable_run_or_store_directories_are_refused_before_training(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    assert main(["train", "--out", str(blocker / "run"), *SMALL]) == 2
    assert f"cannot write to {blocker / 'run'}" in capsys.readouterr().err
    out = tmp_path / "run"
    assert main(["train", "--out", str(out), "--register", "--store", str(blocker / "store"), *SMALL]) == 2
    assert f"cannot write to {blocker / 'store'}" in capsys.readouterr().err
    assert not out.exists()  # refused before a run directory was made
