"""The run as a Rerun recording (``RUN/training.rrd``): its scalars and what every evaluation's episodes did.

| Entity path                               | Archetype     | Logged at (``step``)                         |
|-------------------------------------------|---------------|----------------------------------------------|
| ``metrics/loss/{actor,critic}``           | Scalars       | every env step with that update              |
| ``metrics/reward/{step,episode,average,evaluation}`` | Scalars | every step / episode / evaluation     |
| ``evaluation/paths/episode_K``            | LineStrips3D  | each evaluation S: episode K's path in its task frame, coloured by outcome |
| ``evaluation/goals``, ``evaluation/ends`` | Points3D      | S: every episode's goal and where it ended   |
| ``evaluation/summary``                    | TextLog       | S: how many episodes arrived, passed through, collided |
| ``evaluation/scene/{walls,goal,car,car/<link>,lidar/*,trail}`` | 3D | S + t: the first episode's step t, world frame |
| ``evaluation/reward/<component>``         | Scalars       | S + t: that episode's reward and its components |

Timelines: ``step`` (environment steps of training) on every row; ``evaluation`` (the evaluation's
training step S) and ``evaluation_step`` (t) on the evaluation rows. The scene of the evaluation at S
is laid on ``step`` from S to S + its length, so scrubbing the one timeline plays it beside the losses
and rewards of that moment; the paths and goals hold from S until the next evaluation.

The file is written from the run's files (``RUN/metrics``, ``RUN/evaluations``), so a resumed run's
recording is whole. ``LiveRecording`` streams the same rows to a viewer while the run trains.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

os.environ.setdefault("RERUN_ANALYTICS", "0")

import rerun as rr  # noqa: E402  (analytics must be off before the import)
import rerun.blueprint as rrb  # noqa: E402

from primitives.runs.evaluation_trace import EvaluationTrace  # noqa: E402
from primitives.runs.layout import RunLayout  # noqa: E402
from primitives.runs.metrics import MetricsTail  # noqa: E402
from primitives.runs.rerun_scene import (  # noqa: E402
    OUTCOME_COLORS,
    TRAIL,
    chase_view,
    log_car_model,
    log_car_pose,
    log_goal,
    log_lidar,
    log_walls,
    map_view,
    send_car_poses,
    send_lidar,
)

TIMELINE = "step"
"""The main timeline: environment steps of training."""
EVALUATION_TIMELINE = "evaluation"
"""The training step of the evaluation a row belongs to."""
EVALUATION_STEP_TIMELINE = "evaluation_step"
"""The step within the evaluation's scene episode."""
APPLICATION_ID = "primitives_train"

SERIES = {
    "metrics/loss/actor": ("steps", "actor_loss"),
    "metrics/loss/critic": ("steps", "critic_loss"),
    "metrics/reward/step": ("steps", "reward"),
    "metrics/reward/episode": ("episodes", "reward"),
    "metrics/reward/average": ("episodes", "average_reward"),
    "metrics/reward/evaluation": ("evaluations", "mean_reward"),
}
"""Entity path -> (metrics stream, column)."""
TRAIL_EVERY = 20
"""The scene's trail is re-logged every this many steps (and at its end)."""


def blueprint(title: str = "training") -> rrb.Blueprint:
    """The evaluations' paths and their first episode beside losses, rewards and that episode's reward."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                map_view("Evaluation paths (task frame; green arrived, orange passed through, red collided)",
                         centre=(0.0, 5.0), height=16.0, origin="evaluation",
                         contents=["evaluation/paths/**", "evaluation/goals", "evaluation/ends"]),
                chase_view("evaluation/scene/car", f"{title}: first evaluation episode",
                           origin="evaluation/scene"),
                row_shares=[1, 1],
            ),
            rrb.Grid(
                rrb.TimeSeriesView(origin="metrics/reward/evaluation", name="evaluation reward"),
                rrb.TimeSeriesView(
                    origin="metrics/reward", contents=["metrics/reward/episode", "metrics/reward/average"],
                    name="episode reward",
                ),
                rrb.TimeSeriesView(origin="metrics/loss/critic", name="critic loss"),
                rrb.TimeSeriesView(origin="metrics/loss/actor", name="actor loss"),
                rrb.TimeSeriesView(origin="evaluation/reward", name="first evaluation episode: reward components"),
                rrb.TextLogView(origin="evaluation/summary", name="evaluations"),
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(timeline=TIMELINE, play_state="paused"),
        collapse_panels=True,
    )


def log_run(rec: rr.RecordingStream, layout: RunLayout, after: int = -1, metrics: MetricsTail | None = None) -> int:
    """Log the run's metric rows and evaluations with a step past ``after``; returns the last step logged.

    ``metrics`` reads only the rows appended since its last call (a live recording's); without it every row
    is read."""
    last = after
    streams = (metrics or MetricsTail(layout.metrics)).read()
    for entity, (stream, column) in SERIES.items():
        steps, values = streams[stream]["step"], streams[stream][column]
        keep = ~np.isnan(values) & (steps > after)
        if keep.any():
            rec.send_columns(
                entity,
                indexes=[rr.TimeColumn(TIMELINE, sequence=steps[keep].astype(np.int64))],
                columns=rr.Scalars.columns(scalars=values[keep]),
            )
            last = max(last, int(steps[keep].max()))
    for path in sorted(layout.evaluations.glob("step-*.npz")):
        step = int(path.stem.removeprefix("step-"))
        if step > after:
            log_evaluation(rec, EvaluationTrace.load(path))
            last = max(last, step)
    return last


def log_evaluation(rec: rr.RecordingStream, trace: EvaluationTrace) -> None:
    """One evaluation: every episode's path, goal and end at its step, then its scene episode step by step."""
    s = trace.step
    _at(rec, s, s)
    for k, (path, outcome, seed) in enumerate(zip(trace.paths, trace.outcomes, trace.seeds, strict=True)):
        points = np.column_stack([path, np.full(len(path), 0.02)])
        rec.log(f"evaluation/paths/episode_{k}", rr.LineStrips3D(
            [points], colors=[_outcome_color(outcome)], radii=0.03, labels=[f"seed {seed}: {outcome}"]))
    colors = [_outcome_color(o) for o in trace.outcomes]
    if len(trace.goals):
        rec.log("evaluation/goals", rr.Points3D(np.column_stack([trace.goals, np.full(len(trace.goals), 0.05)]),
                                                colors=colors, radii=0.12))
        ends = np.array([p[-1] for p in trace.paths])
        rec.log("evaluation/ends", rr.Points3D(np.column_stack([ends, np.full(len(ends), 0.05)]), colors=colors,
                                               radii=0.06))
    counts = {o: trace.outcomes.count(o) for o in dict.fromkeys(trace.outcomes)}
    text = ", ".join(f"{n} {o}" for o, n in counts.items())
    rec.log("evaluation/summary", rr.TextLog(f"step {s}: {len(trace.outcomes)} episodes: {text}"))
    scene = trace.scene
    if "car_position" not in scene:
        return
    log_walls(rec, "evaluation/scene/walls", [_Box(c, h) for c, h in scene.get("walls", np.zeros((0, 2, 3)))])
    log_car_model(rec, "evaluation/scene/car", trace.parts)
    n = len(scene["car_position"])
    indexes = _scene_times(s, np.arange(1, n + 1))
    send_car_poses(rec, "evaluation/scene/car", indexes, scene["car_position"], scene["car_orientation"], trace.parts,
                   scene["part_poses"])
    send_lidar(rec, "evaluation/scene/lidar", indexes, scene["lidar_origin"], scene["lidar_points"],
               scene["lidar_hit"])
    moved = np.flatnonzero(np.r_[True, np.any(~np.isclose(scene["goal"][1:], scene["goal"][:-1]), axis=1)])
    for k in moved:
        _at(rec, s + k + 1, s, k + 1)
        log_goal(rec, "evaluation/scene/goal", scene["goal"][k])
    trail = np.unique(np.r_[np.arange(TRAIL_EVERY, n + 1, TRAIL_EVERY), n])  # the steps t it is re-logged at
    rec.send_columns(
        "evaluation/scene/trail", indexes=_scene_times(s, trail),
        columns=rr.LineStrips3D.columns(strips=[scene["car_position"][:k] for k in trail],
                                        colors=np.tile(TRAIL, (len(trail), 1)), radii=np.full(len(trail), 0.015)))
    rec.send_columns("evaluation/reward/total", indexes=indexes, columns=rr.Scalars.columns(scalars=scene["reward"]))
    for k, name in enumerate(trace.component_names):
        rec.send_columns(f"evaluation/reward/{name}", indexes=indexes,
                         columns=rr.Scalars.columns(scalars=scene["components"][:, k]))


def write_recording(layout: RunLayout, path: str | Path | None = None) -> Path:
    """Write the whole run (``log_run``) to ``path`` (default ``RUN/training.rrd``)."""
    path = Path(path or layout.recording)
    rec = _stream(layout)
    rec.save(path, default_blueprint=blueprint(layout.root.name))
    _setup(rec)
    log_run(rec, layout)
    rec.flush()
    rec.disconnect()
    return path


class LiveRecording:
    """Streams a run to a Rerun viewer while it trains: ``update`` sends what was written since the last call.

    ``connect`` is a viewer's gRPC URL (``rerun+http://HOST:9876/proxy``); without it a viewer is spawned.
    The trainers call ``update`` after every checkpoint (the metric files then hold the rows up to it),
    so the viewer lags the run by at most one evaluation interval. ``RUN/training.rrd`` is still written
    from the files at the end.
    """

    def __init__(self, layout: RunLayout, connect: str | None = None) -> None:
        self.rec = _stream(layout)
        if connect is None:
            self.rec.spawn(default_blueprint=blueprint(layout.root.name))
        else:
            self.rec.connect_grpc(connect, default_blueprint=blueprint(layout.root.name))
        _setup(self.rec)
        self.sent = -1
        self.metrics = MetricsTail(layout.metrics)

    def update(self, layout: RunLayout) -> None:
        """Send the metric rows and evaluations past the last step sent."""
        self.sent = log_run(self.rec, layout, self.sent, self.metrics)

    def close(self) -> None:
        """Flush and disconnect; a viewer that went away is not an error."""
        try:
            self.rec.flush(timeout_sec=10.0)
        except RuntimeError:
            pass
        finally:
            self.rec.disconnect()


class _Box:
    """A wall as ``log_walls`` reads it, from a centre and half sizes."""

    def __init__(self, centre: np.ndarray, half: np.ndarray) -> None:
        self.center, self.half_extents, self.height = centre[:2], half[:2], 2.0 * half[2]


def _outcome_color(outcome: str):
    return OUTCOME_COLORS.get(outcome, OUTCOME_COLORS["short"])


def _stream(layout: RunLayout) -> rr.RecordingStream:
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=layout.root.name)
    rec.set_log_time_enabled(False)
    return rec


def _setup(rec: rr.RecordingStream) -> None:
    rec.log("evaluation", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)


def _scene_times(step: int, t: np.ndarray) -> list[rr.TimeColumn]:
    """The three timelines of the evaluation at ``step``'s scene rows at its steps ``t`` (1-based)."""
    t = np.asarray(t, dtype=np.int64)
    return [rr.TimeColumn(TIMELINE, sequence=step + t), rr.TimeColumn(EVALUATION_TIMELINE, sequence=np.full(len(t), step)),
            rr.TimeColumn(EVALUATION_STEP_TIMELINE, sequence=t)]


def _at(rec: rr.RecordingStream, step: int, evaluation: int, evaluation_step: int = 0) -> None:
    rec.set_time(TIMELINE, sequence=step)
    rec.set_time(EVALUATION_TIMELINE, sequence=evaluation)
    rec.set_time(EVALUATION_STEP_TIMELINE, sequence=evaluation_step)
