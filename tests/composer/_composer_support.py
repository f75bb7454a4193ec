"""Shared helpers of the composer tests: stand-in skills and small task builders (no export needed)."""

import math

import numpy as np

from composer import NullObserver, Skill, parse_task
from envs import OBS_LAYOUT
from primitives import get_spec

SPEC = get_spec("forward-to-goal")


class Seek:
    """Scripted stand-in: steer at the goal on the task frame's +y axis, slow down near it."""

    def __init__(self, throttle=1.0, slow_radius=0.8):
        self.throttle, self.slow_radius = throttle, slow_radius

    def act(self, obs):
        x, y = obs[OBS_LAYOUT["position"]][:2]
        qx, qy, qz, qw = obs[OBS_LAYOUT["orientation"]]
        d = float(obs[OBS_LAYOUT["goal_distance"]][0])
        yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        ahead = math.sqrt(max(d * d - x * x, 0.0))
        bearing = (math.atan2(ahead, -x) - yaw + math.pi) % (2 * math.pi) - math.pi
        throttle = self.throttle * min(1.0, d / self.slow_radius)
        return np.array([throttle, np.clip(2.0 * bearing, -1, 1)], dtype=np.float32)


class Constant:
    """Scripted stand-in: the same action every step."""

    def __init__(self, throttle, steering=0.0):
        self.action = np.array([throttle, steering], dtype=np.float32)

    def act(self, obs):
        return self.action.copy()


class Spy:
    """Wraps a policy and keeps every observation it was given."""

    def __init__(self, policy):
        self.policy, self.seen = policy, []

    def act(self, obs):
        self.seen.append(np.array(obs))
        return self.policy.act(obs)


class Ticks(NullObserver):
    """Keeps every tick and step start the runner reports."""

    def __init__(self):
        self.ticks, self.starts = [], []

    def ticked(self, tick):
        self.ticks.append(tick)

    def step_started(self, event):
        self.starts.append(event)


def make_skill(policy, version="standin", initiation=None):
    return Skill("forward-to-goal", version, policy, "standin",
                 SPEC.initiation if initiation is None else tuple(initiation), SPEC.success)


def task_toml(world="continuous-path", steps=(), extra=""):
    """A task file's text: ``steps`` are (goal, until, more) TOML snippets."""
    lines = [f'name = "t"\n{extra}\n[world]\nname = "{world}"\n']
    for goal, until, more in steps:
        lines.append(f'[[step]]\nprimitive = "forward-to-goal"\ngoal = {goal}\nuntil = {until}\n{more}\n')
    return "\n".join(lines)


def build_task(world="continuous-path", steps=(), extra=""):
    return parse_task(task_toml(world, steps, extra), "task.toml")


def two_leg_task():
    return build_task(steps=[
        ("{ ahead = 2.0 }", "{ reached = 0.5, timeout = 150 }", 'name = "leg-1"'),
        ("{ point = [0.3, 4.0] }", "{ reached = 0.5, timeout = 150 }", 'name = "leg-2"'),
    ])
