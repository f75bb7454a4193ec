"""Runs a task: each step's skill in its own task frame, with the hand-off rules and the safety guard.

Per env step the runner (1) re-expresses the env's episode-frame observation in the step's task
frame (``composer.frames``), (2) asks the skill for an action, (3) passes it through the switch's
rate limit (``composer.switch``) and the guard (``composer.guard``), (4) steps the env, and (5)
computes the step's reward with that step's primitive's measure (``PrimitiveSpec.measure``;
forward-to-goal's is the thesis's equations 1-5) in the step's task frame, so a leg that runs along
any direction is scored as its primitive is. The env's own objective is used only for a primitive
without a measure. The env is reached through its public methods (``car_pose``, ``lidar_origin``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from composer.events import EpisodeStart, NullObserver, RunObserver, StepStart, Tick
from composer.frames import goal_in_frame, quantities, step_frame, step_observation
from composer.guard import CLEAR, SafetyGuard
from composer.results import EpisodeResult, StepOutcome
from composer.skill import Skill
from composer.switch import ActionSwitch
from composer.task import RouteCursor, Task, TaskStep
from envs import OBS_LAYOUT, TOP_SPEED, DiffDriveEnv, Objective, Situation
from envs.frame import yaw_of
from primitives import get_spec
from primitives.outcome import ArrivalTracker


class TaskEnvObjective(Objective):
    """The task env's own objective: it never ends an episode and pays nothing.

    Each step is scored by its primitive's measure in the step's frame, and steps end as the task
    declares (``until``), so the env must not end the episode on its own (a turn's objective would,
    when its heading in the episode's frame happened to match).
    """

    def reward(self, s: Situation) -> tuple[float, dict[str, float]]:
        """Nothing: the runner scores each step with its primitive's measure."""
        return 0.0, {}

    def terminated(self, s: Situation) -> bool:
        """Never."""
        return False

    def goal_feature(self, s: Situation) -> float:
        """Planar distance to the goal (m); the runner rewrites it for each step's primitive."""
        return s.goal_distance


def make_task_env(task: Task) -> DiffDriveEnv:
    """The env a task runs in: the task's world with ``TaskEnvObjective``, its env options applied.

    No time limit: the steps' timeouts bound the episode.
    """
    return DiffDriveEnv(task.world, TaskEnvObjective(), **dict(task.env_options))


class TaskRunner:
    """Runs ``task`` with one skill per step, episode after episode, telling ``observer`` everything."""

    def __init__(self, task: Task, skills: Sequence[Skill], *, observer: RunObserver | None = None, env=None):
        if len(skills) != len(task.steps):
            raise ValueError(f"task {task.name!r} has {len(task.steps)} steps but {len(skills)} skills were given")
        for step, skill in zip(task.steps, skills, strict=True):
            if skill.primitive != step.primitive:
                raise ValueError(f"step {step.name!r} runs {step.primitive!r} but was given skill {skill.ref!r}")
        self.task, self.skills = task, tuple(skills)
        self.observer = observer or NullObserver()
        self._owns_env = env is None
        self.env = make_task_env(task) if env is None else env
        self.guard = SafetyGuard(task.guard)
        self.switch = ActionSwitch(task.switch)
        self.measures = [_measure(step.primitive, self.env) for step in task.steps]

    def run(self, episodes: int, seed: int = 0) -> list[EpisodeResult]:
        """``episodes`` episodes; episode ``k`` is reset with seed ``seed + k``."""
        if episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {episodes}")
        return [self.run_episode(k, seed + k) for k in range(episodes)]

    def run_episode(self, episode: int, seed: int) -> EpisodeResult:
        """One episode of the task from a reset with ``seed``."""
        return _Episode(self, episode, seed).run()

    def close(self) -> None:
        """Close the env if the runner made it."""
        if self._owns_env:
            self.env.close()

    def __enter__(self) -> TaskRunner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _measure(primitive: str, env):
    """The objective that scores ``primitive``'s steps: its spec's ``measure``, else the env's own (which pays 0)."""
    make = get_spec(primitive).measure
    return make() if make is not None else env.unwrapped.objective


class _Episode:
    """The state of one running episode."""

    def __init__(self, runner: TaskRunner, episode: int, seed: int) -> None:
        self.runner, self.episode, self.seed = runner, episode, seed
        self.env = runner.env.unwrapped
        self.observer = runner.observer
        self.obs, _ = runner.env.reset(seed=seed)
        self.world_goal = self.env.goal
        self.cursor = RouteCursor()
        self.episode_step = 0
        self.collided_any = False
        self.last_collided = False
        self.goals_reached = 0

    def run(self) -> EpisodeResult:
        frame = self.env.task_frame
        self.observer.episode_started(
            EpisodeStart(self.episode, self.seed, self.env.world, self.runner.task.name, frame.origin,
                         self.env.car_parts if self.observer.wants_car_parts else ())
        )
        self.runner.switch.reset()
        outcomes: list[StepOutcome] = []
        for i, (step, skill) in enumerate(zip(self.runner.task.steps, self.runner.skills, strict=True)):
            outcome = self._run_step(i, step, skill)
            outcomes.append(outcome)
            self.observer.step_ended(outcome)
            if not outcome.success and step.on_failure == "stop":
                break
        success = len(outcomes) == len(self.runner.task.steps) and all(o.success for o in outcomes)
        result = EpisodeResult(
            self.episode, self.seed, tuple(outcomes), self.episode_step, sum(o.reward for o in outcomes),
            success, self.collided_any, self.goals_reached,
        )
        self.observer.episode_ended(result)
        return result

    # -- one task step ----------------------------------------------------------------------------
    def _run_step(self, i: int, step: TaskStep, skill: Skill) -> StepOutcome:
        world = step.goal.kind == "world"
        goal = self._place_step(step)
        goal_world = self.env.task_frame.points_to_world(np.array([goal[0], goal[1], 0.0]))[:2]
        self.observer.step_started(
            StepStart(i, step.name, skill.ref, skill.algorithm, goal_world, step.until.reached, self.episode_step)
        )
        if i > 0:
            self.runner.switch.begin_switch()
        self.totals = {"reward": 0.0, "brakes": 0}
        self.components: dict[str, float] = {}
        self.objective = self.runner.measures[i]
        self.step_steps = 0

        conditions = tuple(skill.initiation) + tuple(step.start_when)
        waited, failing = 0, self._failing(conditions, goal)
        while failing and waited < self.runner.task.switch.max_wait:
            self._advance(np.zeros(2), goal, i, "wait")
            waited += 1
            failing = self._failing(conditions, goal)
        tolerance = self.objective.finish_tolerance if step.until.finished else None
        self.arrival = ArrivalTracker(tolerance or step.until.reached or self.env.goal_radius)
        if failing:
            return self._outcome(i, step, skill, "not-started", False, 0, waited, None, failing)
        if waited:  # the primitive starts where the car stopped waiting
            goal = self._place_step(step)

        steps, first_success = 0, None
        while True:
            goal_now = self.env.goal if world else goal
            obs = step_observation(self.obs, self.frame, goal_now, skill.goal_feature, self.target_heading)
            action = skill.act(obs)
            q, info, terminated, (error, settled) = self._advance(action, goal_now, i, "run")
            self.arrival.update(error, q["speed"], bool(info["collided"]), settled)
            steps += 1
            if first_success is None and skill.success and all(c.holds(q[c.quantity]) for c in skill.success):
                first_success = steps
            until = step.until
            if info["collided"] and until.collision:
                outcome, success = "collided", False
            elif until.reached is not None and q["goal_distance"] <= until.reached:
                outcome, success = "reached", True
            elif until.finished and self.arrival.arrived:
                outcome, success = "finished", True
            elif steps >= until.timeout:
                outcome, success = "timeout", until.reached is None and not until.finished
            elif terminated:
                outcome, success = "terminated", False
            else:
                continue
            break
        if self.maneuver is not None:
            self.cursor.advance_maneuver(self.obs[OBS_LAYOUT["position"]], self.maneuver.heading_out)
        else:
            self.cursor.advance(goal_now)
        return self._outcome(i, step, skill, outcome, success, steps, waited, first_success, ())

    def _place_step(self, step: TaskStep) -> np.ndarray:
        """The step's task frame and goal (episode frame, (2,)) from where the car is now; the env's goal moved."""
        self.maneuver, self.target_heading = None, None
        if step.goal.kind == "maneuver":
            position = self.obs[OBS_LAYOUT["position"]]
            self.maneuver = self.cursor.maneuver_for(step.goal, position, yaw_of(self.obs[OBS_LAYOUT["orientation"]]))
            self.frame, self.target_heading = self.maneuver.target.frame, self.maneuver.target.target_heading
            goal = self.maneuver.goal_episode
            self.start_distance = max(math.hypot(*self.maneuver.target.goal), 1e-6)
        else:
            goal = self.cursor.goal_for(step.goal, self.world_goal)
            self._place_frame(goal)
        self.env.set_goal((float(goal[0]), float(goal[1])))
        return goal

    def _place_frame(self, goal: np.ndarray) -> None:
        """The step's task frame at the car now, +y toward ``goal``, and the goal distance from here."""
        self.frame = step_frame(self.obs, goal)
        position = self.obs[OBS_LAYOUT["position"]]
        self.start_distance = max(math.hypot(goal[0] - position[0], goal[1] - position[1]), 1e-6)

    def _failing(self, conditions, goal: np.ndarray) -> tuple[str, ...]:
        """The start conditions that do not hold now, as lines like ``"speed <= 0.6 (is 0.91)"``."""
        step_obs = step_observation(self.obs, self.frame, goal)
        q = quantities(step_obs, goal_in_frame(self.frame, goal), collided=self.last_collided, steps=self.step_steps,
                       target_heading=self.target_heading)
        return tuple(
            f"{c.quantity} {c.op} {c.value:g} (is {q[c.quantity]:.2f})"
            for c in conditions
            if not c.holds(q[c.quantity])
        )

    def _outcome(self, i, step, skill, outcome, success, steps, waited, first, failing) -> StepOutcome:
        a = self.arrival
        return StepOutcome(
            i, step.name, skill.ref, outcome, success, steps, waited, self.totals["reward"], dict(self.components),
            first, self.totals["brakes"], tuple(failing), a.outcome, a.arrived_at, a.final_distance,
        )

    # -- one env step -----------------------------------------------------------------------------
    def _advance(self, policy_action: np.ndarray, goal: np.ndarray, index: int, phase: str):
        """Apply the switch and the guard, step the env, score it in the step frame, tell the observer."""
        runner = self.runner
        if phase == "run":
            decision = runner.guard.check(self.obs)
            action, _ = runner.switch.filter(policy_action)
            action = runner.guard.apply(action, decision)
        else:
            decision, action = CLEAR, np.zeros(2)
        runner.switch.commit(action)
        self.obs, _, terminated, _, info = runner.env.step(np.asarray(action, dtype=np.float32))
        self.episode_step += 1
        self.step_steps += 1
        collided = bool(info["collided"])
        self.last_collided = collided
        self.collided_any |= collided
        self.goals_reached = int(info.get("goals_reached", self.goals_reached))

        step_obs = step_observation(self.obs, self.frame, goal)
        local_goal = goal_in_frame(self.frame, goal)
        q = quantities(step_obs, local_goal, collided=collided, steps=self.step_steps,
                       target_heading=self.target_heading)
        situation = self._situation(step_obs, local_goal, collided, q["goal_distance"], action)
        reward, components = self.objective.reward(situation)
        reward, components = float(reward), {k: float(v) for k, v in components.items()}
        finish = (float(self.objective.finish_error(situation)), bool(self.objective.settled(situation)))
        self.totals["reward"] += reward
        self.totals["brakes"] += int(decision.brake)
        for k, v in components.items():
            self.components[k] = self.components.get(k, 0.0) + v
        self.observer.ticked(self._tick(index, phase, goal, reward, components, policy_action, action, decision,
                                        collided, q["goal_distance"]))
        return q, info, terminated, finish

    def _situation(self, step_obs, local_goal, collided, distance, action) -> Situation:
        """What the step's primitive's measure scores: this env step in the step's task frame."""
        obs = np.asarray(step_obs, dtype=np.float64)
        return Situation(
            position=obs[OBS_LAYOUT["position"]],
            orientation=obs[OBS_LAYOUT["orientation"]],
            linear_velocity=obs[OBS_LAYOUT["linear_velocity"]],
            angular_velocity=obs[OBS_LAYOUT["angular_velocity"]],
            goal=local_goal,
            start_goal_distance=self.start_distance,
            top_speed=TOP_SPEED,
            collided=collided,
            goal_reached=distance <= self.env.goal_radius,
            action=np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0),
            target_heading=math.nan if self.target_heading is None else self.target_heading,
        )

    def _tick(self, index, phase, goal, reward, components, policy_action, action, decision, collided, distance):
        position, orientation = self.env.car_pose()
        lidar_origin = self.env.lidar_origin()
        episode_frame = self.env.task_frame
        points = episode_frame.points_to_world(self.obs[OBS_LAYOUT["lidar_hit_point"]].reshape(-1, 3))
        goal_world = episode_frame.points_to_world(np.array([goal[0], goal[1], 0.0]))[:2]
        return Tick(
            self.episode_step - 1, index, phase,
            position, orientation, lidar_origin,
            points, self.obs[OBS_LAYOUT["lidar_hit_fraction"]] < 1.0, goal_world, reward, components,
            np.asarray(policy_action, dtype=np.float64), np.asarray(action, dtype=np.float64), decision, collided,
            distance, self.env.car_part_poses() if self.observer.wants_car_parts else None,
        )


__all__ = ["TaskRunner", "make_task_env"]
