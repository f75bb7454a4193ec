import argparse
import json
import re

import pytest
from _composer_support import Seek, make_skill, task_toml
from rerun.chunk import RrdReader

from composer import cli

ROUTE = [
    ("{ ahead = 2.0 }", "{ reached = 0.5, timeout = 150 }", 'name = "a"'),
    ("{ point = [0.3, 4.0] }", "{ reached = 0.5, timeout = 150 }", 'name = "b"'),
]


def run(*argv):
    parser = argparse.ArgumentParser(prog="primitives")
    cli.add_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    return args.func(args)


def test_compose_prints_step_and_task_outcomes_and_writes_the_recording(tmp_path, capsys):
    task = tmp_path / "route.toml"
    task.write_text(task_toml(steps=ROUTE))
    rrd, out = tmp_path / "run.rrd", tmp_path / "out.json"
    assert run("compose", str(task), "--scripted", "--seed", "1", "--rrd", str(rrd), "--json", str(out)) == 0
    text = capsys.readouterr().out
    assert "chaining: 3 of 4 start conditions hold, 1 checked at run time, 0 cannot hold" in text
    assert "episode 0 (seed 1): success" in text and "task: 1/1 episodes succeeded, 0 collided" in text
    assert text.count("forward-to-goal@scripted  reached") == 2
    assert f"open it with: {cli.viewer_command(rrd)}" in text and "rerun " in cli.viewer_command(rrd)
    assert RrdReader(rrd).recordings()
    outcomes = json.loads(out.read_text())["episodes"][0]["steps"]
    assert [s["outcome"] for s in outcomes] == ["reached", "reached"]


def test_compose_refuses_a_task_that_cannot_chain_before_running(tmp_path):
    task = tmp_path / "turn.toml"
    task.write_text(task_toml(steps=[ROUTE[0], ("{ point = [3.0, 2.0] }", "{ reached = 0.5, timeout = 50 }", "")]))
    with pytest.raises(ValueError, match="cannot chain: step 2 'step-2': goal_bearing <= 0.8"):
        run("compose", str(task), "--scripted", "--rrd", str(tmp_path / "x.rrd"))
    assert not (tmp_path / "x.rrd").exists()


def test_compose_reports_a_version_that_cannot_load_with_its_line(tmp_path, monkeypatch):
    monkeypatch.setenv("PRIMITIVES_STORE", str(tmp_path / "empty-store"))
    task = tmp_path / "t.toml"
    task.write_text(task_toml(steps=ROUTE[:1]))
    with pytest.raises(ValueError, match=r"t.toml:\d+: step 1 'a': cannot load 'forward-to-goal'"):
        run("compose", str(task))


def test_evaluate_writes_json_markdown_and_recording(tmp_path, capsys):
    assert run("evaluate", "forward-to-goal@scripted", "--worlds", "boundary-free", "--episodes", "1",
               "--episode-steps", "30", "--out", str(tmp_path)) == 0
    text = capsys.readouterr().out
    assert "Average Reward" in text and re.search(r"^boundary-free +scripted", text, re.M)
    assert {p.name for p in tmp_path.iterdir()} >= {"transfer.json", "transfer.md", "transfer.rrd"}


def test_demo_falls_back_to_the_scripted_controller_and_prints_how_to_open_the_recording(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PRIMITIVES_STORE", str(tmp_path / "empty-store"))
    assert run("demo", "--episodes", "1", "--out", str(tmp_path / "demo")) == 0
    text = capsys.readouterr().out
    assert "using the scripted controller" in text
    for world in ("dynamic-goal", "boundary-free", "continuous-path"):
        assert re.search(rf"^{world} +scripted +forward-to-goal@scripted +400 +1 ", text, re.M), world
    assert text.strip().splitlines()[-1] == f"open it with: {cli.viewer_command(tmp_path / 'demo' / 'transfer.rrd')}"


def test_demo_prefers_the_latest_td3_export_over_a_newer_ddpg_one(tmp_path, monkeypatch):
    store = tmp_path / "store"
    store.mkdir()
    entries = {"1": {"algorithm": "td3"}, "2": {"algorithm": "td3"}, "3": {"algorithm": "ddpg"}}
    (store / "index.json").write_text(json.dumps({"format": 1, "primitives": {"forward-to-goal": entries}}))
    monkeypatch.setenv("PRIMITIVES_STORE", str(store))
    asked = []

    def fake_load(name, version=None):
        asked.append(version)
        return make_skill(Seek(), version=version)

    monkeypatch.setattr(cli, "load_skill", fake_load)
    skill, note = cli.demo_skill()
    assert asked == ["2"] and skill.ref == "forward-to-goal@2" and note.startswith("using the exported primitive")
    assert cli.latest_version_by("forward-to-goal", "ddpg") == "3"
    assert cli.latest_version_by("forward-to-goal", "ppo") is None


def test_evaluate_refuses_an_unknown_variation_before_running(tmp_path):
    with pytest.raises(ValueError, match="known keys: goal_distance"):
        run("evaluate", "forward-to-goal@scripted", "--set", "walls=none", "--out", str(tmp_path / "ev"))
    assert not (tmp_path / "ev").exists()


def test_evaluate_applies_variations_from_set_and_a_file(tmp_path, capsys):
    variations = tmp_path / "v.toml"
    variations.write_text("goal_distance = 2.0\n")
    out = tmp_path / "ev"
    assert run("evaluate", "forward-to-goal@scripted", "--worlds", "boundary-free", "--episodes", "1",
               "--episode-steps", "150", "--variations", str(variations), "--set", "wheel_friction=0.8",
               "--out", str(out)) == 0
    data = json.loads((out / "transfer.json").read_text())
    assert data["config"]["variations"] == {"goal_distance": 2.0, "wheel_friction": 0.8}
    assert data["rows"][0]["arrive_rate"] == 1.0 and data["episodes"][0]["final_distance"] < 0.2


def test_unwritable_outputs_are_refused_before_any_episode_runs(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    task = tmp_path / "route.toml"
    task.write_text(task_toml(steps=ROUTE))
    monkeypatch.setattr(cli, "TaskRunner", None)  # would fail loudly if a run started
    monkeypatch.setattr(cli, "evaluate", None)
    with pytest.raises(PermissionError, match=f"cannot write to {blocker}/out"):
        run("compose", str(task), "--scripted", "--json", str(blocker / "out" / "o.json"))
    with pytest.raises(PermissionError, match=f"cannot write to {blocker}"):
        run("compose", str(task), "--scripted", "--rrd", str(blocker / "r.rrd"))
    with pytest.raises(PermissionError, match=f"cannot write to {blocker}/ev"):
        run("evaluate", "forward-to-goal@scripted", "--out", str(blocker / "ev"))


def test_guard_flags_read_the_same_in_compose_and_evaluate():
    parser = argparse.ArgumentParser(prog="primitives")
    cli.add_parsers(parser.add_subparsers(dest="command", required=True))
    assert parser.parse_args(["compose", "route"]).guard is None  # the task file decides
    assert parser.parse_args(["compose", "route", "--no-guard"]).guard is False
    assert parser.parse_args(["evaluate", "forward-to-goal"]).guard is False
    assert parser.parse_args(["evaluate", "forward-to-goal", "--guard"]).guard is True
