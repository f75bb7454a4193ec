"""Environment steps per second of PPO collection with 1, 2 and 4 worlds: sync, async and fleet.

Collection is what rsl-rl-lib's ``OnPolicyRunner.learn`` times as ``collect_time``: every step the
policy samples actions for all worlds, the worlds step (``WorldVecEnv``) and PPO records the
transition. The worlds are stepped three ways (``PPOConfig.vectorization``): single envs in this
process ("sync"), single envs one subprocess each ("async") and every car in one PyBullet world
("fleet", ``DiffDriveVectorEnv``). Each iteration collects ``--steps`` steps in all (``--steps /
worlds`` per world); the first iteration is a warm-up, the median of the next ``--rounds`` is
reported. The reference is the bare env loop: one world, random actions, no policy, no PPO.

``--preset`` picks the world, reward and networks: "thesis" (the training world, 400x300 nets) or
"tuned" (the ``varied-blocked-35`` distribution, the arrive reward, a 64x64 actor, a 256x256 critic).

    .venv/bin/python benchmarks/ppo_collection.py [--steps 2048] [--rounds 3] [--worlds 1 2 4] [--preset thesis]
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
from primitives.learners.ppo import ActorMeanModel, PPORunConfig, make_world_vec_env, resolve_ppo_config

PRIMITIVE = "forward-to-goal"
KINDS = ("sync", "async", "fleet")
"""The vectorizations compared, in column order."""


class _CollectTimes(LogWriter):
    def __init__(self, sink: list[float]):
        self.sink = sink

    def add_scalar(self, tag, scalar_value, global_step):
        if tag == "Performance/collection_time":
            self.sink.append(float(scalar_value))


def _run_config(preset: str, worlds: int, steps: int) -> PPORunConfig:
    return resolve_ppo_config(PRIMITIVE, preset, num_envs=worlds, num_steps_per_env=max(1, steps // worlds),
                              num_mini_batches=4)


def collection_rate(preset: str, worlds: int, vectorization: str, steps: int, rounds: int, log_dir: str) -> float:
    """Median steps/s of ``rounds`` PPO collections of ``steps`` steps over ``worlds`` worlds."""
    run = _run_config(preset, worlds, steps)
    config = run.hyperparameters
    cfg = config.runner_cfg(ActorMeanModel, GaussianDistribution, PPO, MLPModel)
    times: list[float] = []
    cfg["logger"] = {"class_name": lambda log_dir: _CollectTimes(times)}
    env = make_world_vec_env(PRIMITIVE, worlds, world=run.world, max_episode_steps=run.max_episode_steps, seed=0,
                             vectorization=vectorization, env_kwargs=run.env_kwargs)
    try:
        torch.manual_seed(0)
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints every iteration
            runner = OnPolicyRunner(env, cfg, log_dir=log_dir, device="cpu")
            runner.learn(rounds + 1)
    finally:
        env.close()
    return config.steps_per_iteration / statistics.median(times[1:])


def bare_env_rate(preset: str, steps: int) -> float:
    """Steps/s of one world stepped with random actions, resets included."""
    run = _run_config(preset, 1, steps)
    env = get_spec(PRIMITIVE).make(run.world, run.max_episode_steps, **run.env_kwargs)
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
    parser.add_argument("--preset", default="thesis", choices=["thesis", "tuned"],
                        help="world, reward and networks of this PPO preset")
    args = parser.parse_args()
    torch.set_num_threads(1)
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as log_dir:
        reference = bare_env_rate(args.preset, args.steps)
        rows = []
        for worlds in args.worlds:
            rates = {kind: collection_rate(args.preset, worlds, kind, args.steps, args.rounds, log_dir)
                     if kind != "async" or worlds > 1 else float("nan") for kind in KINDS}
            rows.append((worlds, rates))
    run = _run_config(args.preset, 1, args.steps)
    print(f"PPO collection, {PRIMITIVE} {args.preset} preset ({run.world} world), {args.steps} steps per iteration, "
          f"median of {args.rounds}; {os.cpu_count()} CPUs, load average at start "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, at end {os.getloadavg()[0]:.2f}")
    print(f"reference: bare env loop, 1 world, random actions: {reference:7.0f} steps/s")
    print(f"{'worlds':>6} | {'sync':>7} | {'async':>7} | {'fleet':>7} | {'fleet / sync':>12} | "
          f"{'fleet / async':>13} | {'best':>5} | {'best / reference':>16}")
    for worlds, rates in rows:
        cells = [f"{rates[k]:7.0f}" if np.isfinite(rates[k]) else f"{'-':>7}" for k in KINDS]
        vs_async = rates["fleet"] / rates["async"]
        vs_async_text = f"{vs_async:13.2f}" if np.isfinite(vs_async) else f"{'-':>13}"
        best = max((k for k in KINDS if np.isfinite(rates[k])), key=rates.get)
        print(f"{worlds:>6} | {' | '.join(cells)} | {rates['fleet'] / rates['sync']:12.2f} | {vs_async_text} | "
              f"{best:>5} | {rates[best] / reference:16.2f}")


if __name__ == "__main__":
    main()
