"""Environment steps per second of PPO collection with 1, 2 and 4 worlds, in one process and in subprocesses.

Collection is what rsl-rl-lib's ``OnPolicyRunner.learn`` times as ``collect_time``: every step the
policy samples actions for all worlds, the worlds step (``WorldVecEnv``) and PPO records the
transition. Each iteration collects ``--steps`` steps in all (``--steps / worlds`` per world); the
first iteration is a warm-up, the median of the next ``--rounds`` is reported. The reference is the
bare env loop: one world, random actions, no policy, no PPO.

    .venv/bin/python benchmarks/ppo_collection.py [--steps 2048] [--rounds 3] [--worlds 1 2 4]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import tempfile
import time

import numpy as np
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import GaussianDistribution
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils import LogWriter

from primitives import get_spec
from primitives.learners.ppo import ActorMeanModel, PPOConfig, make_world_vec_env

PRIMITIVE = "forward-to-goal"


class _CollectTimes(LogWriter):
    def __init__(self, sink: list[float]):
        self.sink = sink

    def add_scalar(self, tag, scalar_value, global_step):
        if tag == "Performance/collection_time":
            self.sink.append(float(scalar_value))


def collection_rate(worlds: int, subprocesses: bool, steps: int, rounds: int, log_dir: str) -> float:
    """Median steps/s of ``rounds`` PPO collections of ``steps`` steps over ``worlds`` worlds."""
    config = PPOConfig(num_envs=worlds, num_steps_per_env=max(1, steps // worlds), num_mini_batches=4)
    cfg = config.runner_cfg(ActorMeanModel, GaussianDistribution, PPO, MLPModel)
    times: list[float] = []
    cfg["logger"] = {"class_name": lambda log_dir: _CollectTimes(times)}
    env = make_world_vec_env(PRIMITIVE, worlds, seed=0, subprocesses=subprocesses)
    try:
        torch.manual_seed(0)
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints every iteration
            runner = OnPolicyRunner(env, cfg, log_dir=log_dir, device="cpu")
            runner.learn(rounds + 1)
    finally:
        env.close()
    return config.steps_per_iteration / statistics.median(times[1:])


def bare_env_rate(steps: int) -> float:
    """Steps/s of one world stepped with random actions, resets included."""
    env = get_spec(PRIMITIVE).make()
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 2)).astype(np.float32)
    env.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2048, help="steps per iteration, all worlds together")
    parser.add_argument("--rounds", type=int, default=3, help="timed iterations after the warm-up one")
    parser.add_argument("--worlds", type=int, nargs="+", default=[1, 2, 4])
    args = parser.parse_args()
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as log_dir:
        reference = bare_env_rate(args.steps)
        rows = []
        for worlds in args.worlds:
            in_process = collection_rate(worlds, False, args.steps, args.rounds, log_dir)
            sub = collection_rate(worlds, True, args.steps, args.rounds, log_dir) if worlds > 1 else float("nan")
            rows.append((worlds, in_process, sub))
    print(f"PPO collection, {PRIMITIVE} training world, {args.steps} steps per iteration, "
          f"median of {args.rounds}; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}")
    print(f"reference: bare env loop, 1 world, random actions: {reference:7.0f} steps/s")
    print(f"{'worlds':>6} | {'in-process':>10} | {'subprocesses':>12} | {'best / reference':>16}")
    for worlds, in_process, sub in rows:
        best = np.nanmax([in_process, sub])
        sub_text = f"{sub:12.0f}" if np.isfinite(sub) else f"{'-':>12}"
        print(f"{worlds:>6} | {in_process:10.0f} | {sub_text} | {best / reference:16.2f}")


if __name__ == "__main__":
    main()
