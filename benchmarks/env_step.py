"""Env steps per second of the training world beside a raw PyBullet loop doing the same physics.

The raw loop drives the very same PyBullet world (the env's own client, car and walls): per step one
motor command, ``physics_substeps`` ``stepSimulation`` calls and one 100-ray ``rayTestBatch``. The
difference is what the env adds: action checks, contact checks, task-frame transforms, the
observation, the reward and gymnasium's wrappers.

    .venv/bin/python benchmarks/env_step.py [--steps 3000] [--rounds 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import primitives  # noqa: F401  (registers the ids)


def env_rate(env, actions) -> float:
    env.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return len(actions) / (time.perf_counter() - start)


def raw_rate(env, actions) -> float:
    base = env.unwrapped
    p, car, lidar = base.arena.client, base.car.body, base.lidar
    substeps = base.physics_substeps
    directions = np.stack([np.cos(lidar.angles), np.sin(lidar.angles), np.zeros_like(lidar.angles)], axis=1)
    starts = (lidar.min_range * directions).tolist()
    ends = (lidar.max_range * directions).tolist()
    env.reset(seed=0)
    start = time.perf_counter()
    for throttle, steering in actions:
        for joint in (8, 15):
            p.setJointMotorControl2(car, joint, p.VELOCITY_CONTROL, targetVelocity=20 * throttle, force=20)
        for joint in (0, 2):
            p.setJointMotorControl2(car, joint, p.POSITION_CONTROL, targetPosition=0.5 * steering)
        for _ in range(substeps):
            p.stepSimulation()
        p.rayTestBatch(starts, ends, parentObjectUniqueId=car, parentLinkIndex=base.car.lidar_link)
    return len(actions) / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    env = gym.make("DiffDrive/ForwardToGoal-v1")
    actions = np.random.default_rng(0).uniform(-1, 1, (args.steps, 2)).astype(np.float32)
    env_rates, raw_rates = [], []
    for _ in range(args.rounds):  # interleaved, so machine noise hits both alike
        raw_rates.append(raw_rate(env, actions))
        env_rates.append(env_rate(env, actions))
    env_sps, raw_sps = statistics.median(env_rates), statistics.median(raw_rates)
    print(f"{'':28s}{'steps/s':>10s}")
    print(f"{'raw PyBullet loop':28s}{raw_sps:10.0f}")
    print(f"{'DiffDrive/ForwardToGoal-v1':28s}{env_sps:10.0f}")
    overhead = 100 * (raw_sps / env_sps - 1)
    print(f"ratio env/raw = {env_sps / raw_sps:.3f}  (env overhead {overhead:.1f}% of the raw step time)")


if __name__ == "__main__":
    main()
