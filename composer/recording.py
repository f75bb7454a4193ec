"""Rerun recordings of composer runs: one .rrd per compose or evaluate run, open with ``rerun OUT.rrd``.

Entity paths, by role (``ROOT`` is ``world``, or ``world/<world name>`` when one recording holds
several worlds, each shifted sideways so they lie side by side):

| Path                                  | Archetype       | When                                         |
|---------------------------------------|-----------------|----------------------------------------------|
| ``ROOT/walls``                        | Boxes3D         | once, static                                 |
| ``ROOT/goal``, ``ROOT/goal/radius``   | Boxes3D, LineStrips3D | when a step starts and when the goal moves |
| ``ROOT/car``                          | Transform3D     | every env step: the base's pose              |
| ``ROOT/car/<link>``                   | Asset3D, Transform3D | mesh once; pose in the base frame every env step |
| ``ROOT/trajectory/episode_K``         | LineStrips3D    | every few env steps; one strip per task step     |
| ``ROOT/handoffs/episode_K``           | Points3D        | where each later task step took over, labelled   |
| ``ROOT/lidar/rays``                   | LineStrips3D    | every env step; red = hit, grey = miss       |
| ``ROOT/lidar/hits``                   | Points3D        | every env step                               |
| ``metrics/reward/{total,collision,closeness,linear_velocity,angular_velocity}`` | Scalars | every env step |
| ``metrics/action/{throttle,steering}`` (applied), ``metrics/policy/...`` (asked) | Scalars | every env step |
| ``metrics/guard/{time_to_collision,clearance}``, ``metrics/goal_distance`` | Scalars | every env step |
| ``metrics/episode/reward``            | Scalars         | at each episode's end                        |
| ``composer/active_primitive``, ``composer/outcome``, ``composer/guard``, ``composer/episode`` | TextLog | events |

``<link>`` is each drawn URDF link (``envs.car_parts``: chassis, steering hinges, wheels, lidar); a
trajectory's strips are coloured by the primitive that drove them (``primitive_color``: forward-to-goal,
reverse, stop and turn each their own) and labelled with the step's number, name and skill; each
hand-off point carries the next step's label in its colour, and ``composer/active_primitive`` marks it
on the timeline.

Timelines: ``step`` (``STEP_TIMELINE``, env steps since the run began, so episodes follow each
other) and ``episode`` (``EPISODE_TIMELINE``, the episode's index in the run), both on every row.
The viewer opens on a 3D view whose eye follows the car (``track``), named after the run
(``title``), above a top-down map of every episode's path, beside the reward, action and guard
plots. Wall-clock ``log_time`` is off, so the same run gives the same data. Nothing goes over the network unless
``connect`` is given; analytics are off.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Sequence
from pathlib import Path

import numpy as np

os.environ.setdefault("RERUN_ANALYTICS", "0")

import rerun as rr  # noqa: E402  (analytics must be off before the import)
import rerun.blueprint as rrb  # noqa: E402

from composer.events import EpisodeStart, RunObserver, StepStart, Tick  # noqa: E402
from composer.results import EpisodeResult, StepOutcome  # noqa: E402
from primitives import primitive_names  # noqa: E402
from primitives.runs.rerun_scene import (  # noqa: E402
    STEP_COLORS,
    chase_view,
    log_car_model,
    log_car_pose,
    log_goal,
    log_lidar,
    log_walls,
    map_view,
)

STEP_TIMELINE = "step"
"""The one sequence timeline every per-step log is on."""
EPISODE_TIMELINE = "episode"
"""Index of the episode within the run, set beside ``step``."""
APPLICATION_ID = "diffdrive_composer"

SCENE_SPACING = 4.0
"""Metres between the worlds of one recording, side by side along x."""
TTC_CAP = 5.0
"""Seconds: the plotted time to collision is capped here (it is infinite when nothing is in the way)."""
FLUSH_TIMEOUT = 30.0
"""Seconds ``close`` waits for the sinks to take the last data."""
CLEARANCE_CAP = 3.0
"""Metres: the plotted clearance is capped here."""
_SERIES = {
    "metrics/reward/total": "reward", "metrics/action/throttle": "throttle", "metrics/action/steering": "steering",
    "metrics/policy/throttle": "asked throttle", "metrics/policy/steering": "asked steering",
    "metrics/guard/time_to_collision": "time to collision (s)", "metrics/guard/clearance": "clearance (m)",
    "metrics/goal_distance": "goal distance (m)",
}


def default_blueprint(scenes: int | Sequence[str] = 1, track: str | None = None, title: str = "World") -> rrb.Blueprint:
    """The layout the viewer opens on: the car's view and a map beside reward, actions, guard and events.

    ``scenes``: how many worlds lie side by side, or their keys (``RunRecorder.scene``). The 3D view's eye
    follows ``track`` (default: the car of the first scene) from behind; the map looks down on every
    world, every episode's path drawn, without the lidar's rays where the scenes' keys are known.
    """
    keys = [] if isinstance(scenes, int) else list(scenes)
    count = scenes if isinstance(scenes, int) else max(len(keys), 1)
    roots = [f"world/{key}" for key in keys] or ["world"]
    track = track or f"{roots[0]}/car"
    centre = (count - 1) * SCENE_SPACING / 2
    map_contents = ["+ world/**", *(f"- {root}/lidar/**" for root in roots)]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                chase_view(track, title),
                map_view("Map: every episode's path", centre=(centre, 4.0), height=12.0 + 3.0 * count,
                         contents=map_contents),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="Reward and its components", origin="metrics/reward"),
                rrb.TimeSeriesView(
                    name="Actions: applied and asked", contents=["metrics/action/**", "metrics/policy/**"]
                ),
                rrb.TimeSeriesView(name="Guard and goal", contents=["metrics/guard/**", "metrics/goal_distance"]),
                rrb.TextLogView(name="Composer", origin="composer"),
                row_shares=[3, 2, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=STEP_TIMELINE, fps=25.0),
        collapse_panels=False,
    )


def primitive_color(skill_ref: str) -> tuple[int, int, int, int]:
    """The colour of a primitive's path segments (``"turn@3"`` or ``"turn"``), the same in every recording."""
    names = sorted(primitive_names())
    name = skill_ref.split("@", 1)[0]
    index = names.index(name) if name in names else len(names)
    return STEP_COLORS[index % len(STEP_COLORS)]


class RunRecorder(RunObserver):
    """Writes everything a runner reports to one recording (``path``), optionally also to a viewer.

    Use as a context manager, or call ``close()``: the .rrd is complete (with its footer) only then.
    ``connect`` is a viewer's gRPC URL (e.g. ``rerun+http://127.0.0.1:9876/proxy``) to stream to;
    ``scenes`` is how many worlds the run will show side by side, or their keys (for the map; see
    ``default_blueprint``); ``track`` is the car entity the 3D view follows (default: the first scene's);
    ``title`` names that view (the agent and the world, say).
    """

    wants_car_parts = True

    def __init__(
        self, path: str | Path | None, *, connect: str | None = None, name: str = "run",
        scenes: int | Sequence[str] = 1, trail_every: int = 4, track: str | None = None, title: str | None = None,
    ):
        if path is None and connect is None:
            raise ValueError("a recording needs a file path or a viewer URL to connect to")
        self.path = None if path is None else Path(path)
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
        self.rec.set_log_time_enabled(False)
        sinks = []
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            sinks.append(rr.FileSink(str(self.path)))
        if connect is not None:
            sinks.append(rr.GrpcSink(connect))
        self.rec.set_sinks(*sinks, default_blueprint=default_blueprint(scenes, track, title or name))
        self.rec.send_recording_name(name)
        self.trail_every = trail_every
        self._time = 0
        self._episode = -1
        self._root = "world"
        self._label = ""
        self._scenes: dict[str, int] = {}
        self._walls_logged: set[str] = set()
        self._cars_logged: set[str] = set()
        self._run_episode = 0
        self._last_goal: np.ndarray | None = None
        self._trail: list[np.ndarray] = []
        self._segments: list[tuple[int, str, int]] = []  # (task step index, its skill, first trail point)
        self._handoffs: list[tuple[np.ndarray, str]] = []
        self._parts: tuple = ()
        self._braking = False
        self._closed = False
        self.stream_error: str | None = None
        """Why streaming to ``connect`` failed, once closed (None: it did not, or there was none)."""
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for path_, name_ in _SERIES.items():
            self.rec.log(path_, rr.SeriesLines(names=name_), static=True)

    # -- scenes -----------------------------------------------------------------------------------
    def scene(self, key: str | None = None, label: str = "") -> None:
        """Log the following episodes under ``world/<key>`` (None: ``world``), captioned ``label``.

        Each new key is placed ``SCENE_SPACING`` metres further along x; its walls are logged once.
        """
        self._root = "world" if key is None else f"world/{key}"
        self._label = f"{label}: " if label else ""
        if key is not None and key not in self._scenes:
            self._scenes[key] = len(self._scenes)
            offset = [self._scenes[key] * SCENE_SPACING, 0.0, 0.0]
            self.rec.log(self._root, rr.Transform3D(translation=offset), static=True)

    # -- observer ---------------------------------------------------------------------------------
    def episode_started(self, event: EpisodeStart) -> None:
        """A new episode: walls (once per scene), the car's start, an empty trail."""
        self._episode += 1
        self._run_episode = event.episode
        if self._root not in self._walls_logged:
            self._walls_logged.add(self._root)
            log_walls(self.rec, f"{self._root}/walls", event.world.walls)
        self._set_time()
        if self._root not in self._cars_logged:
            self._cars_logged.add(self._root)
            log_car_model(self.rec, f"{self._root}/car", event.car_parts)
        self._parts = event.car_parts
        self._trail, self._last_goal, self._braking = [], None, False
        self._segments, self._handoffs = [], []
        self.rec.log("composer/episode", rr.TextLog(
            f"{self._label}episode {event.episode} (seed {event.seed}) of {event.task_name!r} in {event.world.name} "
            f"starts at ({event.start[0]:.2f}, {event.start[1]:.2f})"))

    def step_started(self, event: StepStart) -> None:
        """The active primitive changes: log it and the step's goal."""
        self._set_time()
        self.rec.log("composer/active_primitive", rr.TextLog(
            f"{self._label}episode {self._run_episode} step {event.index + 1} "
            f"{event.name!r}: {event.skill_ref} ({event.algorithm}) toward ({event.goal[0]:.2f}, {event.goal[1]:.2f})"))
        log_goal(self.rec, f"{self._root}/goal", event.goal, event.reached_radius)
        self._last_goal = np.asarray(event.goal, dtype=np.float64).copy()
        self._log_trail()
        if self._trail and self._segments:
            self._handoffs.append((self._trail[-1], f"{event.name}: {event.skill_ref}"))
            points, labels = zip(*self._handoffs, strict=True)
            colors = [primitive_color(label.split(": ", 1)[1]) for label in labels]
            self.rec.log(f"{self._root}/handoffs/episode_{self._episode}", rr.Points3D(
                np.stack(points), labels=list(labels), colors=colors, radii=0.06))
        label = f"{event.index + 1} {event.name}: {event.skill_ref}"
        self._segments.append((event.index, label, max(len(self._trail) - 1, 0)))

    def ticked(self, tick: Tick) -> None:
        """One env step: car, lidar, goal if it moved, the scalar series, a guard event if it starts braking."""
        self._time += 1
        self._set_time()
        root = self._root
        log_car_pose(self.rec, f"{root}/car", tick.car_position, tick.car_orientation, self._parts,
                     tick.car_part_poses if self._parts else None)
        self._trail.append(np.asarray(tick.car_position, dtype=np.float64))
        if len(self._trail) % self.trail_every == 0:
            self._log_trail()
        log_lidar(self.rec, f"{root}/lidar", tick.lidar_origin, tick.lidar_points, tick.lidar_hit)
        if self._last_goal is None or not np.allclose(self._last_goal, tick.goal):
            log_goal(self.rec, f"{root}/goal", tick.goal)
            self._last_goal = np.asarray(tick.goal, dtype=np.float64).copy()
        self.rec.log("metrics/reward/total", rr.Scalars(tick.reward))
        for name, value in tick.reward_components.items():
            self.rec.log(f"metrics/reward/{name}", rr.Scalars(value))
        for i, name in enumerate(("throttle", "steering")):
            self.rec.log(f"metrics/action/{name}", rr.Scalars(tick.action[i]))
            self.rec.log(f"metrics/policy/{name}", rr.Scalars(tick.policy_action[i]))
        self.rec.log("metrics/guard/time_to_collision", rr.Scalars(min(tick.guard.time_to_collision, TTC_CAP)))
        self.rec.log("metrics/guard/clearance", rr.Scalars(min(tick.guard.clearance, CLEARANCE_CAP)))
        self.rec.log("metrics/goal_distance", rr.Scalars(tick.goal_distance))
        if tick.guard.brake and not self._braking:
            self.rec.log("composer/guard", rr.TextLog(f"{self._label}guard brakes: {tick.guard.reason}", level="WARN"))
        self._braking = tick.guard.brake

    def step_ended(self, outcome: StepOutcome) -> None:
        """The step's outcome as text, and the trail so far."""
        self._log_trail()
        waited = f", waited {outcome.wait_steps}" if outcome.wait_steps else ""
        failed = f" ({'; '.join(outcome.failed_conditions)})" if outcome.failed_conditions else ""
        self.rec.log("composer/outcome", rr.TextLog(
            f"{self._label}step {outcome.index + 1} {outcome.name!r} ({outcome.skill_ref}): {outcome.outcome}{failed} "
            f"after {outcome.steps} steps{waited}, reward {outcome.reward:.2f}, guard brakes {outcome.guard_brakes}",
            level="INFO" if outcome.success else "WARN"))

    def episode_ended(self, result: EpisodeResult) -> None:
        """The episode's total reward as a scalar and a line of text."""
        self.rec.log("metrics/episode/reward", rr.Scalars(result.reward))
        self.rec.log("composer/episode", rr.TextLog(
            f"{self._label}episode {result.episode}: {'success' if result.success else 'failed'}, "
            f"{result.total_steps} steps, reward {result.reward:.2f}", level="INFO" if result.success else "WARN"))

    # -- helpers ----------------------------------------------------------------------------------
    def _set_time(self) -> None:
        self.rec.set_time(STEP_TIMELINE, sequence=self._time)
        self.rec.set_time(EPISODE_TIMELINE, sequence=max(self._episode, 0))

    def _log_trail(self) -> None:
        """The episode's path so far, one strip per task step in that step's colour."""
        if len(self._trail) < 2:
            return
        trail = np.stack(self._trail)
        segments = self._segments or [(0, "", 0)]
        ends = [start + 1 for _, _, start in segments[1:]] + [len(trail)]
        strips, colors, labels = [], [], []
        for (_, label, start), end in zip(segments, ends, strict=True):
            if end - start >= 2:
                strips.append(trail[start:end])
                colors.append(primitive_color(label.split(": ", 1)[-1]))
                labels.append(label)
        self.rec.log(f"{self._root}/trajectory/episode_{self._episode}",
                     rr.LineStrips3D(strips, colors=colors, radii=0.015,
                                     labels=labels if len(segments) > 1 else None))

    def close(self) -> None:
        """Flush and close every sink; the .rrd is complete after this.

        A viewer that cannot be reached does not lose the file: the error is kept in ``stream_error``.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self.rec.flush(timeout_sec=FLUSH_TIMEOUT)
        except RuntimeError as error:  # the gRPC sink could not deliver; the file sink is still fine
            self.stream_error = str(error)
        finally:
            self.rec.disconnect()

    def __enter__(self) -> RunRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["EPISODE_TIMELINE", "STEP_TIMELINE", "RunRecorder", "default_blueprint", "primitive_color"]
