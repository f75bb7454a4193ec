"""Rerun recordings of composer runs: one .rrd per compose or evaluate run, open with ``rerun OUT.rrd``.

Entity paths, by role (``ROOT`` is ``world``, or ``world/<world name>`` when one recording holds
several worlds, each shifted sideways so they lie side by side):

| Path                                  | Archetype       | When                                         |
|---------------------------------------|-----------------|----------------------------------------------|
| ``ROOT/walls``                        | Boxes3D         | once, static                                 |
| ``ROOT/goal``, ``ROOT/goal/radius``   | Boxes3D, LineStrips3D | when a step starts and when the goal moves |
| ``ROOT/car`` (+ ``ROOT/car/body``)    | Transform3D (+ Boxes3D) | every env step (the box once)        |
| ``ROOT/trajectory/episode_K``         | LineStrips3D    | every few env steps and at each step's end   |
| ``ROOT/lidar/rays``                   | LineStrips3D    | every env step; red = hit, grey = miss       |
| ``ROOT/lidar/hits``                   | Points3D        | every env step                               |
| ``metrics/reward/{total,collision,closeness,linear_velocity,angular_velocity}`` | Scalars | every env step |
| ``metrics/action/{throttle,steering}`` (applied), ``metrics/policy/...`` (asked) | Scalars | every env step |
| ``metrics/guard/{time_to_collision,clearance}``, ``metrics/goal_distance`` | Scalars | every env step |
| ``metrics/episode/reward``            | Scalars         | at each episode's end                        |
| ``composer/active_primitive``, ``composer/outcome``, ``composer/guard``, ``composer/episode`` | TextLog | events |

Timelines: ``step`` (``STEP_TIMELINE``, env steps since the run began, so episodes follow each
other) and ``episode`` (``EPISODE_TIMELINE``, the episode's index in the run). Wall-clock
``log_time`` is off, so the same run gives the same data. Nothing goes over the network unless
``connect`` is given; analytics are off.
"""

from __future__ import annotations

import math
import os
import uuid
from pathlib import Path

import numpy as np

os.environ.setdefault("RERUN_ANALYTICS", "0")

import rerun as rr  # noqa: E402  (analytics must be off before the import)
import rerun.blueprint as rrb  # noqa: E402

from composer.events import EpisodeStart, RunObserver, StepStart, Tick  # noqa: E402
from composer.results import EpisodeResult, StepOutcome  # noqa: E402
from envs import World  # noqa: E402

STEP_TIMELINE = "step"
"""The one sequence timeline every per-step log is on."""
EPISODE_TIMELINE = "episode"
"""Index of the episode within the run, set beside ``step``."""
APPLICATION_ID = "diffdrive_composer"

HIT, MISS = (230, 60, 60, 255), (150, 150, 150, 60)
WALL, GOAL, CAR, TRAIL = (140, 140, 155, 255), (40, 200, 80, 255), (50, 110, 230, 255), (240, 170, 40, 255)
CAR_BOX = ((-0.08, 0.0, 0.05), (0.23, 0.16, 0.05))
"""Centre and half sizes (m) of the car's box in its body frame (nose along +x)."""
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


def default_blueprint(scenes: int = 1) -> rrb.Blueprint:
    """The layout the viewer opens on: the 3D world beside reward, actions, guard and the event log.

    The 3D view looks up the path from behind the start, centred on ``scenes`` worlds side by side.
    """
    centre = (scenes - 1) * SCENE_SPACING / 2
    eye = rrb.EyeControls3D(position=[centre - 1.5, -4.0, 3.5], look_target=[centre, 4.0, 0.0], eye_up=[0.0, 0.0, 1.0])
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name="World", origin="world", eye_controls=eye),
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


class RunRecorder(RunObserver):
    """Writes everything a runner reports to one recording (``path``), optionally also to a viewer.

    Use as a context manager, or call ``close()``: the .rrd is complete (with its footer) only then.
    ``connect`` is a viewer's gRPC URL (e.g. ``rerun+http://127.0.0.1:9876/proxy``) to stream to;
    ``scenes`` is how many worlds the run will show side by side (for the 3D view's camera).
    """

    def __init__(
        self, path: str | Path | None, *, connect: str | None = None, name: str = "run", scenes: int = 1,
        trail_every: int = 4,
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
        self.rec.set_sinks(*sinks, default_blueprint=default_blueprint(scenes))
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

    def _log_walls(self, world: World) -> None:
        walls = world.walls
        if walls:
            self.rec.log(f"{self._root}/walls", rr.Boxes3D(
                centers=[[w.center[0], w.center[1], w.height / 2] for w in walls],
                half_sizes=[[w.half_extents[0], w.half_extents[1], w.height / 2] for w in walls],
                colors=[WALL] * len(walls), fill_mode="solid",
            ), static=True)

    # -- observer ---------------------------------------------------------------------------------
    def episode_started(self, event: EpisodeStart) -> None:
        """A new episode: walls (once per scene), the car's start, an empty trail."""
        self._episode += 1
        self._run_episode = event.episode
        if self._root not in self._walls_logged:
            self._walls_logged.add(self._root)
            self._log_walls(event.world)
        self._set_time()
        if self._root not in self._cars_logged:  # from the scene's first episode on, not before
            self._cars_logged.add(self._root)
            centre, half = CAR_BOX
            self.rec.log(f"{self._root}/car/body", rr.Boxes3D(centers=[centre], half_sizes=[half], colors=[CAR],
                                                              fill_mode="solid"))
        self._trail, self._last_goal, self._braking = [], None, False
        self.rec.log("composer/episode", rr.TextLog(
            f"{self._label}episode {event.episode} (seed {event.seed}) of {event.task_name!r} in {event.world.name} "
            f"starts at ({event.start[0]:.2f}, {event.start[1]:.2f})"))

    def step_started(self, event: StepStart) -> None:
        """The active primitive changes: log it and the step's goal."""
        self._set_time()
        self.rec.log("composer/active_primitive", rr.TextLog(
            f"{self._label}episode {self._run_episode} step {event.index + 1} "
            f"{event.name!r}: {event.skill_ref} ({event.algorithm}) toward ({event.goal[0]:.2f}, {event.goal[1]:.2f})"))
        self._log_goal(event.goal, event.reached_radius)
        self._log_trail()

    def ticked(self, tick: Tick) -> None:
        """One env step: car, lidar, goal if it moved, the scalar series, a guard event if it starts braking."""
        self._time += 1
        self._set_time()
        root = self._root
        self.rec.log(f"{root}/car", rr.Transform3D(translation=tick.car_position,
                                                   quaternion=rr.Quaternion(xyzw=tick.car_orientation)))
        self._trail.append(np.asarray(tick.car_position, dtype=np.float64))
        if len(self._trail) % self.trail_every == 0:
            self._log_trail()
        strips = np.stack([np.broadcast_to(tick.lidar_origin, tick.lidar_points.shape), tick.lidar_points], axis=1)
        self.rec.log(f"{root}/lidar/rays", rr.LineStrips3D(strips, colors=np.where(tick.lidar_hit[:, None], HIT, MISS),
                                                           radii=0.004))
        self.rec.log(f"{root}/lidar/hits", rr.Points3D(tick.lidar_points[tick.lidar_hit], colors=HIT, radii=0.02))
        if self._last_goal is None or not np.allclose(self._last_goal, tick.goal):
            self._log_goal(tick.goal, None)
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

    def _log_goal(self, goal: np.ndarray, radius: float | None) -> None:
        self._last_goal = np.asarray(goal, dtype=np.float64).copy()
        self.rec.log(f"{self._root}/goal", rr.Boxes3D(
            centers=[[goal[0], goal[1], 0.15]], half_sizes=[[0.08, 0.08, 0.15]], colors=[GOAL], fill_mode="solid"))
        if radius is not None:
            angles = np.linspace(0.0, 2.0 * math.pi, 33)
            ring = np.stack([goal[0] + radius * np.cos(angles), goal[1] + radius * np.sin(angles),
                             np.full_like(angles, 0.01)], axis=1)
            self.rec.log(f"{self._root}/goal/radius", rr.LineStrips3D([ring], colors=[GOAL], radii=0.01))

    def _log_trail(self) -> None:
        if len(self._trail) >= 2:
            self.rec.log(f"{self._root}/trajectory/episode_{self._episode}",
                         rr.LineStrips3D([np.stack(self._trail)], colors=[TRAIL], radii=0.015))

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


__all__ = ["EPISODE_TIMELINE", "STEP_TIMELINE", "RunRecorder", "default_blueprint"]
