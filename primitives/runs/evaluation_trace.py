"""What an evaluation's episodes did, kept for the training recording: every episode's path, the first in full.

``EvaluationTracer`` rides along ``primitives.learners.evaluation.evaluate`` and builds an
``EvaluationTrace``; the trainers save it as ``RUN/evaluations/step-<step>.npz`` (a resumed run
rewrites the same files, as it repeats the same evaluations), and ``primitives.runs.recording``
draws them. Paths are in each episode's task frame (start near the origin, goal on +y), so that all
episodes of an evaluation lie on one map; the first episode (the scene) is in the world frame, with
its walls, the car's links, the lidar and the reward's components at every step.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from envs import OBS_LAYOUT
from envs.car_parts import CarPart
from primitives.atomic import atomic_write_bytes

SCENE_ARRAYS = ("car_position", "car_orientation", "part_poses", "lidar_origin", "lidar_points", "lidar_hit", "goal",
                "reward", "components")
"""The scene episode's per-step arrays (``EvaluationTrace.scene``)."""


@dataclass
class EvaluationTrace:
    """One evaluation's behaviour.

    Attributes:
        step: environment steps of training when the evaluation ran.
        seeds: each episode's reset seed.
        outcomes: each episode's outcome (``primitives.outcome``: arrived, passed-through, collided, short).
        paths: each episode's ``(T + 1, 2)`` base positions in its task frame, the start first.
        goals: ``(episodes, 2)`` each episode's goal at its end, task frame.
        scene: the first episode in the world frame, ``SCENE_ARRAYS`` over its T steps: ``car_position
            (T, 3)``, ``car_orientation (T, 4)``, ``part_poses (T, parts, 7)`` (base frame),
            ``lidar_origin (T, 3)``, ``lidar_points (T, rays, 3)``, ``lidar_hit (T, rays)``, ``goal (T, 2)``,
            ``reward (T,)``, ``components (T, len(component_names))``; plus ``walls (n, 2, 3)`` (centres, half
            sizes). Empty when the env cannot show its car.
        component_names: the reward components' names, in ``scene["components"]`` order.
        parts: the car's drawn links, in ``scene["part_poses"]`` order.
    """

    step: int
    seeds: list[int] = field(default_factory=list)
    outcomes: list[str] = field(default_factory=list)
    paths: list[np.ndarray] = field(default_factory=list)
    goals: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    scene: dict[str, np.ndarray] = field(default_factory=dict)
    component_names: list[str] = field(default_factory=list)
    parts: tuple[CarPart, ...] = ()

    def save(self, path: str | Path) -> None:
        """Write the trace as one compressed ``.npz`` (atomically)."""
        meta = {"step": self.step, "seeds": self.seeds, "outcomes": self.outcomes,
                "component_names": self.component_names,
                "parts": [[p.name, p.link, str(p.mesh), list(p.scale), list(p.color)] for p in self.parts]}
        arrays = {f"path_{i}": p for i, p in enumerate(self.paths)}
        arrays.update({f"scene_{k}": v for k, v in self.scene.items()})
        buffer = io.BytesIO()
        np.savez_compressed(buffer, meta=np.array(json.dumps(meta)), goals=self.goals, **arrays)
        atomic_write_bytes(Path(path), buffer.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> EvaluationTrace:
        """Read a trace ``save`` wrote; a damaged file is a ValueError naming it."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                paths = [data[f"path_{i}"] for i in range(len(meta["outcomes"]))]
                scene = {k.removeprefix("scene_"): data[k] for k in data.files if k.startswith("scene_")}
                goals = data["goals"]
        except (OSError, ValueError, KeyError, EOFError) as error:
            raise ValueError(f"evaluation trace {path} cannot be read ({error}); delete it or rerun the run") from None
        parts = tuple(CarPart(n, int(link), Path(mesh), tuple(scale), tuple(color))
                      for n, link, mesh, scale, color in meta["parts"])
        return cls(int(meta["step"]), meta["seeds"], meta["outcomes"], paths, goals, scene, meta["component_names"],
                   parts)


class EvaluationTracer:
    """Collects an ``EvaluationTrace`` while ``evaluate`` runs (``begin``, ``observe`` each step, ``end``)."""

    def __init__(self) -> None:
        self.trace = EvaluationTrace(step=0)
        self._path: list[np.ndarray] = []
        self._scene: dict[str, list] | None = None
        self._goals: list[np.ndarray] = []

    def begin(self, env, seed: int, obs: np.ndarray) -> None:
        """An episode was reset to ``obs`` (``env`` is the evaluation env, wrapped or not)."""
        sim = env.unwrapped
        self.trace.seeds.append(int(seed))
        self._path = [np.asarray(obs[:2], dtype=np.float32)]  # the observation's base position, task frame
        drawable = all(hasattr(sim, name) for name in ("car_pose", "car_part_poses", "wall_boxes", "task_frame"))
        if not self.trace.paths and drawable:
            self._scene = {name: [] for name in SCENE_ARRAYS}
            self.trace.scene["walls"] = sim.wall_boxes()
            self.trace.parts = tuple(sim.car_parts)

    def observe(self, env, obs: np.ndarray, reward: float, info: dict) -> None:
        """After one env step."""
        sim = env.unwrapped
        self._path.append(np.asarray(obs[:2], dtype=np.float32))
        if self._scene is None:
            return
        frame = sim.task_frame
        position, orientation = sim.car_pose()
        components = {k.removeprefix("reward_"): float(v) for k, v in info.items() if k.startswith("reward_")}
        if not self.trace.component_names:
            self.trace.component_names = list(components)
        goal = np.asarray(info.get("goal", sim.goal), dtype=np.float64)
        row = {
            "car_position": position, "car_orientation": orientation, "part_poses": sim.car_part_poses(),
            "lidar_origin": sim.lidar_origin(),
            "lidar_points": frame.points_to_world(np.asarray(obs[OBS_LAYOUT["lidar_hit_point"]]).reshape(-1, 3)),
            "lidar_hit": np.asarray(obs[OBS_LAYOUT["lidar_hit_fraction"]]) < 1.0,
            "goal": frame.points_to_world(np.array([goal[0], goal[1], 0.0]))[:2],
            "reward": float(reward),
            "components": [components.get(name, np.nan) for name in self.trace.component_names],
        }
        for name, value in row.items():
            self._scene[name].append(value)

    def end(self, env, outcome: str) -> None:
        """The episode ended with ``outcome``."""
        self.trace.outcomes.append(outcome)
        self.trace.paths.append(np.array(self._path, dtype=np.float32))
        self._goals.append(np.asarray(env.unwrapped.goal, dtype=np.float64))
        if self._scene is not None:
            dtypes = {"lidar_points": np.float32, "part_poses": np.float32, "lidar_hit": bool}
            self.trace.scene.update({k: np.asarray(v, dtype=dtypes.get(k, np.float64)) for k, v in self._scene.items()})
            self._scene = None

    def finish(self, step: int) -> EvaluationTrace:
        """The trace of the evaluation at training step ``step``."""
        self.trace.step = int(step)
        self.trace.goals = np.array(self._goals, dtype=np.float64).reshape(-1, 2)
        return self.trace
