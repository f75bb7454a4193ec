"""Sweep files: a good one parses; a bad one is refused with its line and the expected value."""

import sys

import pytest
from _sweep_support import TINY

from primitives.cli import main
from primitives.sweep import SweepError, load_sweep, parse_sweep


def _error(text: str) -> str:
    with pytest.raises(SweepError) as info:
        parse_sweep(text, "bad.toml")
    return str(info.value)


def test_the_tiny_sweep_parses():
    sweep = parse_sweep(TINY.format(name="tiny"), "tiny.toml")
    assert (sweep.algos, sweep.presets, sweep.seeds, sweep.trial_count()) == (("td3",), ("thesis",), (0, 1), 2)
    assert sweep.overrides["hidden_dims"] == (64, 64) and sweep.is_reproduction


def test_search_space_counts_grid_points_and_samples():
    text = TINY.format(name="s") + '\n[search]\nactor_lr = { grid = [1e-4, 3e-4] }\n' \
        'critic_lr = { loguniform = [1e-5, 1e-3] }\n[scheduler]\ngrace_period = 600\n'
    sweep = parse_sweep(text.replace("seeds = [0, 1]", "seeds = [0, 1]\nnum_samples = 3"), "s.toml")
    assert sweep.trial_count() == 2 * 2 * 3 and sweep.has_random and sweep.scheduler.grace_period == 600


@pytest.mark.parametrize(("old", "new", "line", "expected"), [
    ('algos = ["td3"]', 'algos = ["td4"]', 3, "expected one of: td3, ddpg, ppo"),
    ('presets = ["thesis"]', 'presets = ["fast"]', 4, "expected one of: thesis, tuned"),
    ("seeds = [0, 1]", 'seeds = [0, "1"]', 5, "distinct integers >= 0"),
    ("batch_size = 32", "batch_size = 32.5", 13, "batch_size must be an integer"),
    ("batch_size = 32", "batch_sise = 32", 13, "unknown hyperparameter 'batch_sise'"),
    ("eval_episodes = 1", "eval_episodes = true", 11, "eval_episodes must be an integer"),
    ("max_episode_steps = 100", "max_episode_steps = 0", 16, "max_episode_steps must be an integer >= 1"),
    ("[run]", "[runs]", 15, "unknown key 'runs'"),
    ("seeds = [0, 1]", "seeds = [0, 1]\n[scheduler]\nkind = \"asha\"", 6, "expected no [scheduler]"),
    ("[run]", '[search]\nactor_lr = { grid = "fast" }\n[run]', 16, "must be a non-empty array"),
    ("[run]", "[search]\npolicy_delay = { uniform = [1, 3] }\n[run]", 16, "expected grid or choice"),
    ("[run]", "[search]\nactor_lr = { loguniform = [0, 1e-3] }\n[run]", 16, "low > 0"),
])
def test_bad_sweep_file_names_line_and_expected_value(old, new, line, expected):
    message = _error(TINY.format(name="tiny").replace(old, new))
    assert f"bad.toml:{line}:" in message and expected in message, message


def test_not_toml_and_missing_file_are_refused(tmp_path):
    assert "not valid TOML" in _error("algos = [")
    with pytest.raises(FileNotFoundError, match="sweeps/tuned_seeds.toml"):
        load_sweep(tmp_path / "missing.toml")


def test_cli_refuses_a_bad_file_before_ray_starts(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(TINY.format(name="tiny").replace('algos = ["td3"]', 'algos = "td3"'))
    assert main(["sweep", str(path)]) == 2
    assert f"{path}:3: bad field 'algos'; expected algos = a non-empty array of" in capsys.readouterr().err


def test_cli_names_the_extra_without_ray(tmp_path, capsys, monkeypatch):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.format(name="tiny"))
    monkeypatch.setitem(sys.modules, "ray", None)
    assert main(["sweep", str(path), "--storage", str(tmp_path)]) == 2
    assert "install the 'sweep' extra" in capsys.readouterr().err


def test_shipped_sweep_files_parse():
    from pathlib import Path

    files = sorted(Path(__file__).parents[2].joinpath("sweeps").glob("*.toml"))
    assert files
    for path in files:
        assert load_sweep(path).trial_count() >= 1
