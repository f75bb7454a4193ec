import json

import numpy as np
import pytest

import primitives
from primitives.cli import main


def test_train_algo_ppo_writes_a_run_that_exports_and_drives(tmp_path):
    run, store = tmp_path / "run", tmp_path / "store"
    code = main([
        "train", "--algo", "ppo", "--steps", "256", "--num-envs", "2", "--num-steps-per-env", "64",
        "--eval-every", "128", "--eval-episodes", "1", "--max-episode-steps", "60",
        "--out", str(run), "--no-progress", "--register", "--store", str(store),
    ])
    assert code == 0
    config = json.loads((run / "config.json").read_text())
    assert config["algo"] == "ppo" and config["total_steps"] == 256
    assert json.loads((run / "status.json").read_text())["state"] == "finished"
    policy = primitives.load("forward-to-goal", store=store)
    assert policy.manifest["algorithm"] == "ppo"
    obs, _ = primitives.get_spec("forward-to-goal").make().reset(seed=0)
    action = policy.act(obs)
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)


def test_flags_of_the_other_learner_are_refused(tmp_path, capsys):
    assert main(["train", "--algo", "td3", "--clip-param", "0.3", "--out", str(tmp_path / "r")]) == 2
    assert "--clip-param" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["train", "--algo", "sac"])
