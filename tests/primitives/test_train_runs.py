"""Training runs: the run directory, exact resume, interrupts, and refusing bad checkpoints."""

import filecmp
import json
import shutil

import numpy as np
import pytest
import torch
from _rrd import entity_times, entity_values, tracked_entities
from _run_support import StopAt
from rerun.chunk import RrdReader

from primitives.learners import OffPolicyTrainer, resolve_config, resume, train
from primitives.learners.actor_file import load_actor
from primitives.learners.checkpoint import checkpoint_files
from primitives.learners.eval_worker import EvaluationWorker
from primitives.learners.networks import Actor
from primitives.outcome import OUTCOMES
from primitives.runs import RunLayout
from primitives.runs.evaluation_trace import EvaluationTrace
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
        "world": "varied-blocked-rolling"}
    assert config["env_kwargs"] == {"reward": "arrive", "effort_weight": 0.5, "yaw_rate_scale": 0.1,
                                    "approach_time": 0.15, "approach_deceleration": 1.0, "stop_clearance": 0.45,
                                    "wall_approach_time": 0.5, "collision_penalty": 5.0}
    assert config["hyperparameters"]["demonstrator"] == "slow_radius=0.7"
    assert config["hyperparameters"]["shield"] == "front-clearance"
    assert config["hyperparameters"]["select_by"] == "arrive-latest"
    assert config["hyperparameters"]["encoder"] == "goal-clearance-line"
    assert config["hyperparameters"]["warmup"] == "scripted" and config["hyperparameters"]["prior_fraction"] == 0.5
    assert config["hyperparameters"]["prior_bc_weight"] == 0.4
    assert config["hyperparameters"]["actor_lr"] == 1e-3
    assert json.loads(layout.status.read_text())["state"] == "finished"
    evaluation = json.loads(layout.best_evaluation.read_text())
    assert {"step", "mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate"} <= set(evaluation)
    metrics = read_metrics(layout.metrics)
    assert metrics["steps"]["step"].tolist() == list(range(1, 401))
    assert metrics["evaluations"]["step"].tolist() == [100, 200, 300, 400]
    rows = metrics["evaluations"]
    scores = rows["success_rate"] - rows["collision_rate"]
    latest = np.flatnonzero(scores == scores.max())[-1]  # arrive-latest: the latest of the most arrivals
    assert evaluation["step"] == rows["step"][latest]
    assert evaluation["mean_reward"] == pytest.approx(rows["mean_reward"][latest], abs=1e-5)
    assert load_actor(layout.best_actor).hidden_dims == (32, 32)
    assert checkpoint_files(layout)
    assert {p.name for p in layout.plots.glob("*.png")} >= {
        "actor_loss.png", "critic_loss.png", "average_reward.png", "evaluation_reward.png", "episode_reward.png",
        "step_reward.png"}
    summary = str(RrdReader(layout.recording).store().summary())
    for entity in ("metrics/loss/actor", "metrics/loss/critic", "metrics/reward/evaluation", "metrics/reward/step"):
        assert f"/{entity} " in summary
    assert "/metrics/reward/step rows=400" in summary


def test_the_training_recording_shows_every_evaluations_behaviour_and_its_first_episode_in_full(straight_run):
    steps = [int(s) for s in read_metrics(straight_run.metrics)["evaluations"]["step"]]
    assert steps == [100, 200, 300, 400]
    times, _, timelines = entity_times(straight_run.recording)
    assert {"step", "evaluation", "evaluation_step"} <= timelines
    for step in steps:
        trace = EvaluationTrace.load(straight_run.evaluation_trace(step))
        assert trace.step == step and len(trace.outcomes) == 1 and trace.outcomes[0] in OUTCOMES
        length = len(trace.scene["car_position"])
        assert len(trace.paths[0]) == length + 1  # the start, then after every step
        assert step in times["/evaluation/paths/episode_0"] and step in times["/evaluation/goals"]
        frames = set(range(step + 1, step + length + 1))  # the scene laid on the step timeline after S
        for entity in ("/evaluation/scene/car", "/evaluation/scene/car/left_front_wheel",
                       "/evaluation/scene/car/right_steering_hinge", "/evaluation/scene/lidar/rays",
                       "/evaluation/reward/total", "/evaluation/reward/arrival"):
            assert frames <= times[entity], (entity, step)
    assert "evaluation/scene/car" in tracked_entities(straight_run.recording)


def test_the_scene_rows_hold_each_steps_pose_and_lidar_hits(straight_run):
    step = 200
    scene = EvaluationTrace.load(straight_run.evaluation_trace(step)).scene
    poses = entity_values(straight_run.recording, "/evaluation/scene/car", "Transform3D:translation")
    hits = entity_values(straight_run.recording, "/evaluation/scene/lidar/hits", "Points3D:positions")
    rays = entity_values(straight_run.recording, "/evaluation/scene/lidar/rays", "LineStrips3D:strips")
    for t in range(len(scene["car_position"])):
        np.testing.assert_allclose(poses[step + t + 1][0], scene["car_position"][t], atol=1e-6)
        np.testing.assert_allclose(np.array(hits[step + t + 1] or np.zeros((0, 3))).reshape(-1, 3),
                                   scene["lidar_points"][t][scene["lidar_hit"][t]], atol=1e-6)
        assert len(rays[step + t + 1]) == scene["lidar_hit"].shape[1]


def test_a_live_update_sends_only_what_came_after_the_last_one(straight_run, tmp_path):
    import rerun as rr

    from primitives.runs.recording import log_run

    rec = rr.RecordingStream("test_live")
    rec.save(tmp_path / "live.rrd")
    assert log_run(rec, straight_run, after=200) == 400 and log_run(rec, straight_run, after=400) == 400
    rec.flush()
    rec.disconnect()
    times, _, _ = entity_times(tmp_path / "live.rrd")
    assert min(times["/metrics/loss/critic"]) == 201 and max(times["/metrics/loss/critic"]) == 400
    assert times["/evaluation/paths/episode_0"] == {300, 400}


def test_a_damaged_evaluation_trace_is_refused_naming_it(tmp_path):
    path = tmp_path / "step-000000100.npz"
    path.write_bytes(b"not an npz")
    with pytest.raises(ValueError, match=r"evaluation trace .*step-000000100.npz cannot be read"):
        EvaluationTrace.load(path)


def test_interrupt_keeps_the_last_checkpoint_and_marks_the_run_interrupted(interrupted_run):
    status = json.loads(interrupted_run.status.read_text())
    assert status["state"] == "interrupted" and status["interrupted_at"] == INTERRUPT_AT
    (step, path), *_ = reversed(checkpoint_files(interrupted_run))
    assert step == status["step"] and step < INTERRUPT_AT
    assert torch.load(path, weights_only=True)["step"] == step
    assert read_metrics(interrupted_run.metrics)["steps"]["step"].max() == step


def test_resume_continues_exactly_as_if_never_stopped(straight_run, interrupted_run, tmp_path):
    _assert_resumes_exactly(straight_run, interrupted_run, tmp_path)


@pytest.mark.parametrize("overrides", [{"matmul_dtype": "bfloat16"}, {"prior_bc_weight": 0.0},
                                       {"average_actors_over": 0.5}, {"shield": "none", "select_by": "reward"},
                                       {"demonstrator": "slow_radius=0.3"}],
                         ids=["bfloat16 updates", "no cloning of the scripted prior", "averaged actors",
                              "no shield, the best reward kept", "a changed demonstrator"])
def test_resume_with_other_updates_continues_exactly_as_if_never_stopped(overrides, tmp_path):
    straight = RunLayout(tmp_path / "straight")
    train(_build_config(**overrides), straight.root, progress=False)
    interrupted = _interrupted_run(tmp_path / "interrupted", **overrides)
    _assert_resumes_exactly(straight, interrupted, tmp_path)


def _assert_resumes_exactly(straight_run: RunLayout, interrupted_run: RunLayout, tmp_path) -> None:
    resumed = RunLayout(tmp_path / "resumed")
    shutil.copytree(interrupted_run.root, resumed.root)
    resume(resumed.root, progress=False)
    assert json.loads(resumed.status.read_text())["state"] == "finished"
    assert _same_metrics(straight_run, resumed)
    assert json.loads(resumed.best_evaluation.read_text()) == json.loads(straight_run.best_evaluation.read_text())
    traces = [sorted(p.name for p in r.evaluations.glob("*.npz")) for r in (straight_run, resumed)]
    assert traces[0] == traces[1] and traces[0]
    for name in traces[0]:  # the evaluations repeat exactly: same outcomes, same paths
        a, b = (EvaluationTrace.load(r.evaluations / name) for r in (straight_run, resumed))
        assert a.outcomes == b.outcomes and all(np.array_equal(p, q) for p, q in zip(a.paths, b.paths, strict=True))
    final = [torch.load(checkpoint_files(r)[-1][1], weights_only=True)["algorithm"] for r in (straight_run, resumed)]
    for name in ("actor", "critic_target"):
        for key, value in final[0][name].items():
            assert torch.equal(value, final[1][name][key]), f"{name}.{key}"


def test_same_seed_gives_the_same_run_with_the_env_and_the_evaluations_in_child_processes(straight_run, tmp_path):
    again = RunLayout(tmp_path / "again")
    trainer = OffPolicyTrainer.create(_build_config(), again.root, async_env=True)
    assert trainer.evaluator is not None
    trainer.run(progress=False)
    assert _same_metrics(straight_run, again)  # the evaluations' rows included
    assert json.loads(again.best_evaluation.read_text()) == json.loads(straight_run.best_evaluation.read_text())
    for name in sorted(p.name for p in straight_run.evaluations.glob("*.npz")):  # traces written by the worker
        a, b = (EvaluationTrace.load(r.evaluations / name) for r in (straight_run, again))
        assert a.outcomes == b.outcomes and all(np.array_equal(p, q) for p, q in zip(a.paths, b.paths, strict=True))
    best = [load_actor(r.best_actor).state_dict() for r in (straight_run, again)]
    assert all(torch.equal(value, best[1][key]) for key, value in best[0].items())


def test_a_run_stopped_while_its_evaluation_runs_in_the_worker_resumes_exactly(straight_run, tmp_path):
    stopped = RunLayout(tmp_path / "stopped")
    with pytest.raises(KeyboardInterrupt):  # one step after the evaluation of step 200 was handed over
        train(_build_config(), stopped.root, progress=False, callback=StopAt(201), async_env=True)
    resume(stopped.root, progress=False, async_env=True)
    assert _same_metrics(straight_run, stopped)
    assert json.loads(stopped.best_evaluation.read_text()) == json.loads(straight_run.best_evaluation.read_text())


def test_an_evaluation_that_fails_in_the_worker_is_raised_with_its_step_and_traceback():
    worker = EvaluationWorker(_build_config(), [0])
    try:
        worker.submit(Actor(10, 2, (8, 8)), 7, None)  # reads 10 values where the env gives 414
        with pytest.raises(RuntimeError, match=r"(?s)evaluation at step 7 failed in the evaluation worker.*Traceback"):
            worker.results(wait=True)
        assert worker.pending == 0
    finally:
        worker.close()


def test_a_different_seed_gives_different_metrics(straight_run, tmp_path):
    train(_build_config(seed=1, total_steps=100), tmp_path / "other", progress=False)
    other = read_metrics(tmp_path / "other" / "metrics")["steps"]["reward"]
    assert not (other == read_metrics(straight_run.metrics)["steps"]["reward"][:100]).all()


def test_keeping_the_evaluated_actors_keeps_one_per_evaluation_and_changes_nothing_else(straight_run, tmp_path):
    assert not list(straight_run.evaluations.glob("step-*.pt"))  # off by default
    layout = RunLayout(tmp_path / "kept")
    train(_build_config(keep_evaluated_actors=True), layout.root, progress=False)
    assert _same_metrics(straight_run, layout)
    kept = {int(p.stem.split("-")[1]): p for p in layout.evaluations.glob("step-*.pt")}
    assert sorted(kept) == [100, 200, 300, 400]
    best = load_actor(layout.best_actor).state_dict()
    same = {step: all(torch.equal(v, best[k]) for k, v in load_actor(path).state_dict().items())
            for step, path in kept.items()}
    assert same[json.loads(layout.best_evaluation.read_text())["step"]]
    assert not all(same.values())  # the actor moved between evaluations, and each kept its own


def test_a_finished_run_is_reselected_by_another_rule_among_its_kept_actors(straight_run, interrupted_run, tmp_path):
    from primitives.learners.reselect import reselect

    layout = RunLayout(tmp_path / "kept")
    train(_build_config(keep_evaluated_actors=True, select_by="reward"), layout.root, progress=False)
    rows = read_metrics(layout.metrics)["evaluations"]
    scores = rows["success_rate"] - rows["collision_rate"]
    latest = int(rows["step"][np.flatnonzero(scores == scores.max())[-1]])
    started = layout.config.stat().st_mtime_ns
    result = reselect(layout.root, "arrive-latest")
    assert layout.config.stat().st_mtime_ns == started  # the run's start, which the reports time it from
    assert json.loads(layout.status.read_text())["best"]["step"] == latest
    assert result["step"] == latest and json.loads(layout.best_evaluation.read_text())["step"] == latest
    assert json.loads(layout.config.read_text())["hyperparameters"]["select_by"] == "arrive-latest"
    chosen, best = load_actor(layout.evaluated_actor(latest)).state_dict(), load_actor(layout.best_actor).state_dict()
    assert all(torch.equal(v, best[k]) for k, v in chosen.items())
    assert result["mean_reward"] == pytest.approx(float(rows["mean_reward"][rows["step"] == latest][0]), abs=1e-4)
    by_reward = reselect(layout.root, "reward")["step"]
    assert by_reward == int(rows["step"][np.argmax(rows["mean_reward"])])
    # a logged score the actor no longer gets is refused, and the run's best stays as it was
    csv = layout.metrics / "evaluations.csv"
    lines = csv.read_text().splitlines()
    for i, line in enumerate(lines[1:], 1):
        step, mean, *rest = line.split(",")
        if int(step) == by_reward:
            lines[i] = ",".join([step, str(float(mean) + 5.0), *rest])
    csv.write_text("\n".join(lines) + "\n")
    before = layout.best_actor.read_bytes()
    with pytest.raises(ValueError, match="the env or the code changed since; nothing was written"):
        reselect(layout.root, "reward")
    assert layout.best_actor.read_bytes() == before
    with pytest.raises(FileNotFoundError, match="--keep-evaluated-actors true"):
        reselect(straight_run.root, "reward")
    with pytest.raises(ValueError, match="is not finished"):
        reselect(interrupted_run.root, "reward")
    with pytest.raises(ValueError, match="select_by 'luck' is not one of reward, arrive, arrive-latest"):
        reselect(layout.root, "luck")


def test_the_averaged_actor_is_the_mean_of_the_evaluated_ones_and_changes_nothing_else(straight_run, tmp_path):
    layout = RunLayout(tmp_path / "averaged")
    train(_build_config(keep_evaluated_actors=True, average_actors_over=0.5), layout.root, progress=False)
    assert _same_metrics(straight_run, layout)
    record = json.loads(layout.best_evaluation.read_text())
    assert record["averaged_steps"] == [200, 300, 400] and record["step"] == 400
    kept = [load_actor(layout.evaluated_actor(step)) for step in record["averaged_steps"]]
    averaged = load_actor(layout.best_actor)
    for name, value in averaged.named_parameters():
        mean = torch.stack([dict(actor.named_parameters())[name] for actor in kept]).mean(0)
        assert torch.allclose(value, mean, atol=1e-6), name
        assert not torch.allclose(value, dict(kept[-1].named_parameters())[name]), name
    for name, value in averaged.named_buffers():  # the normaliser: the newest actor's
        assert torch.equal(value, dict(kept[-1].named_buffers())[name]), name


@pytest.mark.parametrize("share", [1.5, -0.1, float("nan")])
def test_averaging_over_other_than_a_share_of_the_run_is_refused(share):
    with pytest.raises(ValueError, match=r"average_actors_over must be a share of the run in \[0, 1\]"):
        _build_config(average_actors_over=share)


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


def test_tracing_an_evaluation_leaves_its_episodes_unchanged():
    from gymnasium.wrappers import TimeLimit

    from primitives.forward_to_goal import make_env
    from primitives.learners.evaluation import evaluate
    from primitives.learners.networks import Actor
    from primitives.runs.evaluation_trace import EvaluationTracer

    torch.manual_seed(0)
    actor = Actor(414, 2, (16, 16))
    plain = evaluate(actor, TimeLimit(make_env("varied", reward="arrive"), 60), [1, 2], 0)
    tracer = EvaluationTracer()
    traced = evaluate(actor, TimeLimit(make_env("varied", reward="arrive"), 60), [1, 2], 0, tracer)
    assert traced.episode_rewards == plain.episode_rewards
    trace = tracer.finish(0)
    assert [len(p) for p in trace.paths] == [n + 1 for n in plain.episode_lengths]
    assert trace.scene["lidar_points"].shape == (plain.episode_lengths[0], 100, 3)
