"""``benchmarks/report.py`` keeps the runs whose directories are gone, from the JSON it wrote before."""

import json
from dataclasses import asdict, replace

import pytest

from primitives.runs.metrics import MetricsLog


def write_run(directory, state, evaluation_rewards):
    """A run directory as ``benchmarks/learning_curve.py`` leaves it, with 5000-step evaluations."""
    directory.mkdir(parents=True)
    steps = 5000 * len(evaluation_rewards)
    (directory / "config.json").write_text(json.dumps({"total_steps": steps}))
    (directory / "status.json").write_text(json.dumps({"state": state}))
    log = MetricsLog(directory / "metrics")
    for k, reward in enumerate(evaluation_rewards, start=1):
        log.log("steps", 5000 * k, k, 0.5, 1.0, -20.0)
        log.log("episodes", k, 5000 * k, 400, reward, reward, 0, 1, 1, 0)
        log.log("evaluations", 5000 * k, reward, 1.0, reward - 1, reward + 1, 1.0, 0.0, 400, 1)
    log.flush()
    return directory


@pytest.fixture
def archived(report):
    """An archive holding one finished run, as the report's JSON keeps it."""
    summary = report.TrainingSummary(
        name="ddpg-thesis-s3", algo="ddpg", preset="thesis", seed=3, state="finished", steps_done=250000,
        total_steps=250000, max_avg_reward=57.0, max_episode_reward=220.0, best_eval_reward=223.4, best_step=85000,
        final_actor_loss=-40.0, final_critic_loss=2.0, drove_to_goal=True, collided_share=0.8)
    return report.Archive(summaries={summary.name: summary},
                          curves={summary.name: {"step": [5000.0], "mean_reward": [90.0], "success_rate": [0.0],
                                                 "collision_rate": [1.0]}})


def test_an_archived_run_without_a_directory_keeps_its_figures_and_curve(report, archived):
    runs = report.gather_runs({}, archived)
    assert runs.summaries == list(archived.summaries.values())
    assert runs.curves == archived.curves
    assert runs.directories == {}


def test_a_finished_run_directory_replaces_its_archived_record(report, archived, tmp_path):
    directory = write_run(tmp_path / "ddpg-thesis-s3", "finished", [100.0, 180.0, 150.0])
    runs = report.gather_runs({directory.name: directory}, archived)
    (summary,) = runs.summaries
    assert (summary.best_eval_reward, summary.best_step) == (180.0, 10000)
    assert runs.curves[directory.name]["mean_reward"] == [100.0, 180.0, 150.0]
    assert runs.directories == {directory.name: directory}


def test_a_run_still_training_leaves_the_archived_record_in_the_tables(report, archived, tmp_path):
    directory = write_run(tmp_path / "ddpg-thesis-s3", "running", [100.0])
    runs = report.gather_runs({directory.name: directory}, archived)
    assert runs.summaries == list(archived.summaries.values())
    assert runs.directories == {}
    assert runs.in_progress == ["ddpg-thesis-s3 (running at step 5000 of 5000)"]


def test_the_archive_reads_back_what_the_report_writes(report, archived, tmp_path):
    path = tmp_path / "forward_to_goal.json"
    transfer = {"rows": [], "physics": "abc"}
    path.write_text(json.dumps({"training": [asdict(s) for s in archived.summaries.values()],
                                "curves": archived.curves, "transfer": {"ddpg-thesis-s3": transfer},
                                "baseline": transfer, "shift": {"ddpg-thesis-s3": None}}))
    loaded = report.Archive.load(path)
    assert loaded == replace(archived, transfers={"ddpg-thesis-s3": transfer}, baseline=transfer,
                             shifts={"ddpg-thesis-s3": None})


def test_a_corrupt_archive_is_refused_with_what_was_expected(report, tmp_path):
    path = tmp_path / "forward_to_goal.json"
    path.write_text('{"training": [{"name": "td3-thesis-s0"}]')
    with pytest.raises(SystemExit, match=r"cannot read the archive .*forward_to_goal\.json.*--archive none"):
        report.Archive.load(path)


def test_an_archived_transfer_result_stands_only_for_the_same_simulator_and_settings(report):
    worlds = report.Study.of("forward-to-goal").worlds
    key = report.transfer_key(worlds, episodes=50, best_step=85000, physics="abc")
    assert report.still_valid(dict(key, rows=[]), key)
    assert not report.still_valid(dict(key, physics="other"), key)
    assert not report.still_valid(dict(key, best_step=90000), key)
    assert not report.still_valid(None, key)


def test_run_names_of_the_benchmark_and_of_the_cli_default_are_both_read(report):
    short = report.RUN_NAME.match("td3-tuned_smooth02-s3")
    assert (short["primitive"], short["algo"], short["preset"], short["seed"]) == (None, "td3", "tuned_smooth02", "3")
    full = report.RUN_NAME.match("forward-to-goal-ppo-thesis-s12")
    assert (full["primitive"], full["algo"], full["preset"], full["seed"]) == ("forward-to-goal", "ppo", "thesis", "12")
    assert report.RUN_NAME.match("forward-to-goal-sac-tuned-s0") is None


def test_the_study_takes_its_worlds_from_the_spec_and_the_thesis_figures_only_where_the_thesis_has_them(
        report, archived):
    from study.tables import table4, table5

    study = report.Study.of("forward-to-goal")
    assert study.worlds == ("training", "dynamic-goal", "boundary-free", "continuous-path")
    assert study.stem == "forward_to_goal" and study.table5[("dynamic-goal", "td3")] == 241.38
    without = report.Study("forward-to-goal", study.worlds)  # as for a primitive the thesis never trained
    summaries = list(archived.summaries.values())
    assert "165.26" in table4(study, summaries) and "165.26" not in table4(without, summaries)
    rows = [{"world": w, "average_reward": 200.0, "reward_std": 1.0, "arrive_rate": 1.0, "collision_rate": 0.0,
             "mean_steps_to_arrive": 150.0} for w in study.worlds]
    transfers, baseline = {"ddpg-thesis-s3": {"rows": rows}}, {"rows": rows}
    assert "217.58" in table5(study, summaries, transfers, baseline)
    assert "217.58" not in table5(without, summaries, transfers, baseline)
    with pytest.raises(ValueError, match="unknown primitive 'no-such-skill'"):
        report.Study.of("no-such-skill")
