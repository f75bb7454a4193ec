"""Env steps per second: the single-car env beside raw PyBullet, the vectorised world beside gymnasium's.

Part 1, the single-car env against a raw PyBullet loop driving the very same PyBullet world (the env's
own client, car and walls): per step one motor command, ``physics_substeps`` ``stepSimulation`` calls
and one 100-ray ``rayTestBatch``. The difference is what the env adds: action checks, contact checks,
task-frame transforms, the observation, the reward and gymnasium's wrappers.

Part 2, N cars for N in ``--fleet-sizes`` (1, 4, 16, 64), stepped three ways, each with random actions
in [-1, 1] and gymnasium's NEXT_STEP autoreset, in the training world:

- ``DiffDriveVectorEnv``: all N cars in one PyBullet world, in this process (1 core);
- ``SyncVectorEnv`` of N single-car envs (``gym.make("DiffDrive/ForwardToGoal-v1")``), in this process (1 core);
- ``AsyncVectorEnv`` with 2 worker processes holding N/2 single-car envs each (2 cores). gymnasium's
  ``AsyncVectorEnv`` runs one env per process, so each worker's env is a ``SyncVectorEnv`` of N/2
  envs (NEXT_STEP autoreset inside it) seen as one env with ``(N/2, ...)`` spaces (``_HalfOfTheCars``),
  and the outer ``AsyncVectorEnv`` runs with autoreset DISABLED (the inner one resets the cars). N = 1
  has no async row.

Rates are car-steps per second (vector steps x N), the median of ``--rounds`` timings of
``--fleet-car-steps`` car-steps each (resets inside the timing, ``reset`` itself outside, after an
untimed warm-up of a few steps), the three ways interleaved so that machine noise hits them alike.
"per core" divides by the cores each uses (1, 1, 2); "/ single" is that per-core rate over part 1's
single-car env rate. The results go to ``--out`` with the command, the date and the load average.

    .venv/bin/python benchmarks/env_step.py [--steps 1000] [--rounds 3] [--fleet-sizes 1 4 16 64]
        [--fleet-car-steps 768] [--out benchmarks/results/env_step_vector.md]
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import shlex
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv
from gymnasium.vector.utils import batch_space

import primitives  # noqa: F401  (registers the ids)
from envs.spaces import action_space, observation_space

ENV_ID = "DiffDrive/ForwardToGoal-v1"
ASYNC_WORKERS = 2
"""Worker processes of the async vector env."""
WARM_UP_STEPS = 4
"""Untimed vector steps of each env before its timings."""
RESULTS = Path(__file__).parent / "results" / "env_step_vector.md"
"""Where part 2's table is written (with the command and the date)."""


# -- part 1: the single-car env and the raw PyBullet loop ---------------------------------------------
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


def single_env_rates(steps: int, rounds: int) -> tuple[float, float]:
    """Median steps/s of the single-car env and of the raw loop, interleaved over ``rounds``."""
    env = gym.make(ENV_ID)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 2)).astype(np.float32)
    env_rates, raw_rates = [], []
    for _ in range(rounds):  # interleaved, so machine noise hits both alike
        raw_rates.append(raw_rate(env, actions))
        env_rates.append(env_rate(env, actions))
    env.close()
    return statistics.median(env_rates), statistics.median(raw_rates)


# -- part 2: N cars ------------------------------------------------------------------------------------
class _Infos:
    """The inner vector env's ``info`` (arrays over cars), boxed.

    The outer ``AsyncVectorEnv`` batches each info value over its workers: it cannot put an array in one
    slot, but keeps any other object as it is.
    """

    __slots__ = ("info",)

    def __init__(self, info: dict) -> None:
        self.info = info

    def __getstate__(self):
        return self.info

    def __setstate__(self, info) -> None:
        self.info = info


class _HalfOfTheCars(gym.Env):
    """A ``SyncVectorEnv`` of ``n`` single-car envs (NEXT_STEP autoreset) seen as one env: one async worker's share.

    Its spaces are the batched ``(n, ...)`` ones; ``step`` returns arrays over its cars and their ``info``
    as ``{"cars": _Infos(info)}``. The cars are built by the first ``reset``: ``AsyncVectorEnv`` builds one
    env in the parent process only to read its spaces.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.cars: SyncVectorEnv | None = None
        self.observation_space = batch_space(observation_space(), n)
        self.action_space = batch_space(action_space(), n)

    def reset(self, *, seed=None, options=None):
        if self.cars is None:
            self.cars = SyncVectorEnv([lambda: gym.make(ENV_ID)] * self.n, autoreset_mode=AutoresetMode.NEXT_STEP)
        obs, info = self.cars.reset(seed=seed, options=options)
        return obs, {"cars": _Infos(info)}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.cars.step(action)
        return obs, reward, terminated, truncated, {"cars": _Infos(info)}

    def close(self):
        if self.cars is not None:
            self.cars.close()


class _Half:
    """A picklable ``() -> _HalfOfTheCars(n)``."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self) -> _HalfOfTheCars:
        return _HalfOfTheCars(self.n)


def _build(kind: str, n: int) -> gym.vector.VectorEnv:
    if kind == "fleet":
        return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    if kind == "sync":
        return SyncVectorEnv([lambda: gym.make(ENV_ID)] * n, autoreset_mode=AutoresetMode.NEXT_STEP)
    if n % ASYNC_WORKERS:
        raise ValueError(f"the async vector env splits the cars over {ASYNC_WORKERS} workers; N={n} does not split")
    return AsyncVectorEnv([_Half(n // ASYNC_WORKERS)] * ASYNC_WORKERS, autoreset_mode=AutoresetMode.DISABLED)


def _vector_rate(kind: str, env: gym.vector.VectorEnv, n: int, actions: np.ndarray) -> float:
    """Car-steps/s of ``env`` under ``actions`` ``(steps, n, 2)``."""
    seeds: int | list[int] = 0
    if kind == "async":  # worker w's envs get seeds w * n/2 + k, as the others' car k gets k
        actions = actions.reshape(len(actions), ASYNC_WORKERS, n // ASYNC_WORKERS, 2)
        seeds = [w * (n // ASYNC_WORKERS) for w in range(ASYNC_WORKERS)]
    env.reset(seed=seeds)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return len(actions) * n / (time.perf_counter() - start)


CORES = {"fleet": 1, "sync": 1, "async": ASYNC_WORKERS}
"""Cores each way uses (its processes)."""
KINDS = ("fleet", "sync", "async")
LABELS = {"fleet": "DiffDriveVectorEnv (1 world)", "sync": "SyncVectorEnv of N envs",
          "async": f"AsyncVectorEnv, {ASYNC_WORKERS} workers x N/2"}


def vector_rates(sizes: list[int], car_steps: int, rounds: int) -> dict[tuple[str, int], float]:
    """``(kind, N) ->`` median car-steps/s; ``kind`` in ``KINDS``."""
    rates: dict[tuple[str, int], float] = {}
    for n in sizes:
        kinds = [k for k in KINDS if k != "async" or (n > 1 and n % ASYNC_WORKERS == 0)]
        envs = {kind: _build(kind, n) for kind in kinds}
        steps = max(1, math.ceil(car_steps / n))
        timings: dict[str, list[float]] = {kind: [] for kind in kinds}
        try:
            warm_up = np.zeros((min(steps, WARM_UP_STEPS), n, 2), dtype=np.float32)
            for kind in kinds:  # untimed: the first steps after construction are slower
                _vector_rate(kind, envs[kind], n, warm_up)
            for r in range(rounds):
                actions = np.random.default_rng(r).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
                for kind in kinds:  # interleaved, so machine noise hits them alike
                    timings[kind].append(_vector_rate(kind, envs[kind], n, actions))
        finally:
            for env in envs.values():
                env.close()
        for kind in kinds:
            rates[kind, n] = statistics.median(timings[kind])
        print(f"  N={n}: " + ", ".join(f"{k} {rates[k, n]:.0f}" for k in kinds), file=sys.stderr, flush=True)
    return rates


def vector_table(sizes: list[int], rates: dict[tuple[str, int], float], single: float) -> list[str]:
    """Markdown rows: per way and N, car-steps/s, per core, and per core over the single-car env."""
    lines = [f"| {'N':>3} | {'stepped by':<34} | {'cores':>5} | {'car-steps/s':>11} | {'per core':>8} | "
             f"{'/ single':>8} |", f"|{'-' * 5}|{'-' * 36}|{'-' * 7}|{'-' * 13}|{'-' * 10}|{'-' * 10}|"]
    lines.append(f"| {1:>3} | {'single-car env (part 1)':<34} | {1:>5} | {single:11.0f} | {single:8.0f} | "
                 f"{1.0:8.2f} |")
    for n in sizes:
        for kind in KINDS:
            if (kind, n) not in rates:
                continue
            rate = rates[kind, n]
            per_core = rate / CORES[kind]
            lines.append(f"| {n:>3} | {LABELS[kind]:<34} | {CORES[kind]:>5} | {rate:11.0f} | {per_core:8.0f} | "
                         f"{per_core / single:8.2f} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=1000, help="steps per timing of part 1")
    parser.add_argument("--rounds", type=int, default=3, help="timings per rate (the median is reported)")
    parser.add_argument("--fleet-sizes", type=int, nargs="*", default=[1, 4, 16, 64],
                        help="the N of part 2 (none: skip part 2)")
    parser.add_argument("--fleet-car-steps", type=int, default=768, help="car-steps per timing of part 2")
    parser.add_argument("--out", type=Path, default=RESULTS, help="where part 2's table is written ('-': nowhere)")
    args = parser.parse_args()
    load = os.getloadavg()
    print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} ({os.cpu_count()} CPUs)")
    started = time.perf_counter()
    env_sps, raw_sps = single_env_rates(args.steps, args.rounds)
    print(f"{'':28s}{'steps/s':>10s}")
    print(f"{'raw PyBullet loop':28s}{raw_sps:10.0f}")
    print(f"{ENV_ID:28s}{env_sps:10.0f}")
    overhead = 100 * (raw_sps / env_sps - 1)
    print(f"ratio env/raw = {env_sps / raw_sps:.3f}  (env overhead {overhead:.1f}% of the raw step time)")
    if not args.fleet_sizes:
        return
    rates = vector_rates(args.fleet_sizes, args.fleet_car_steps, args.rounds)
    table = vector_table(args.fleet_sizes, rates, env_sps)
    end_load = os.getloadavg()
    elapsed = time.perf_counter() - started
    print()
    print("\n".join(table))
    print(f"load average at end: {end_load[0]:.2f}; {elapsed:.0f} s in all")
    if str(args.out) == "-":
        return
    command = " ".join([".venv/bin/python", "benchmarks/env_step.py", *map(shlex.quote, sys.argv[1:])])
    busy = load[0] > 1.5
    note = (f"**The machine was loaded**: load average {load[0]:.2f} at the start (> 1.5, the machine is shared), "
            "so the rates are lower and noisier than on an idle machine; the ratios, measured interleaved, "
            "suffer less, except the async env's per-core rate: its 2 workers did not have 2 free cores."
            if busy else f"Load average {load[0]:.2f} at the start (<= 1.5).")
    text = [
        "# Env steps/s: the vectorised world beside gymnasium's vector envs",
        "",
        f"Command: `{command}`  ",
        f"Date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}  ",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start, {end_load[0]:.2f} at the end; "
        f"{elapsed:.0f} s in all.",
        "",
        note,
        "",
        f"Training world (`{ENV_ID}`), random actions in [-1, 1], NEXT_STEP autoreset; car-steps/s are vector "
        f"steps x N, the median of {args.rounds} interleaved timings of {args.fleet_car_steps} car-steps; "
        "\"per core\" divides by the processes each way runs (the async env: 2 workers, each a SyncVectorEnv "
        "of N/2 single-car envs, the parent only waiting); \"/ single\" is the per-core rate over the "
        f"single-car env's ({env_sps:.0f} steps/s, part 1: {args.steps} steps, median of {args.rounds}; the raw "
        f"PyBullet loop in the same world: {raw_sps:.0f} steps/s).",
        "",
        *table,
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(text), encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
