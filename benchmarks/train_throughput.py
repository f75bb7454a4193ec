"""Training throughput: env steps per second of ``primitives train`` beside Stable-Baselines3's TD3.

Both learners run on the same world (``DiffDrive/ForwardToGoal-v1``, 400-step episodes) with the
same networks (400/300 actor and twin critics), batch size, learning rates, discount, tau,
exploration and target noise, policy delay and update schedule (one gradient step per env step
after the same warm-up), in the same process, in interleaved rounds so that machine noise hits
both alike. Only the steps after the warm-up are timed (each one is an env step plus an update);
no evaluation falls inside the timed window. SB3 gets no observation normalisation (its TD3 has
none; a ``tuned`` run normalises inside the actor).

With ``--num-envs N`` both collect from N cars at once with one update per car-step: ours with
``num_envs=N`` (``envs.DiffDriveVectorEnv``, one simulator), SB3 with ``make_vec_env`` of N worlds
(its ``DummyVecEnv``) and ``gradient_steps=N`` per vector step.

    .venv/bin/python benchmarks/train_throughput.py [--presets tuned thesis] [--warmup 300]
                                                   [--steps 1000] [--rounds 3] [--threads 1] [--num-envs 1]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time

import numpy as np
import torch

import primitives
from primitives.learners import OffPolicyTrainer, resolve_config


def ours_rate(preset: str, warmup: int, steps: int, overrides: dict, async_env: bool) -> float:
    config = resolve_config(
        "forward-to-goal", "td3", preset, total_steps=warmup + steps, learning_starts=warmup,
        eval_every=10 * (warmup + steps), eval_episodes=1, **overrides,
    )
    marks: dict[int, float] = {}

    def clock(trainer: OffPolicyTrainer) -> None:
        for mark in (warmup, warmup + steps):  # a fleet's step grows by num_envs: the first step past each mark
            if trainer.step >= mark and mark not in marks:
                marks[mark] = (trainer.step, time.perf_counter())

    run_dir = tempfile.mkdtemp(prefix="throughput-")
    try:
        trainer = OffPolicyTrainer.create(config, run_dir, async_env=async_env)
        trainer._report = lambda: None  # plots and recording are outside the timed window anyway
        trainer.run(progress=False, callback=clock)
    finally:
        shutil.rmtree(run_dir, ignore_errors=True)
    return _rate(marks, warmup, steps)


def _rate(marks: dict[int, tuple[int, float]], warmup: int, steps: int) -> float:
    (first, start), (last, end) = marks[warmup], marks[warmup + steps]
    return (last - first) / (end - start)


def sb3_rate(preset: str, warmup: int, steps: int, overrides: dict, num_envs: int = 1) -> float:
    from stable_baselines3 import TD3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise

    hp = primitives.get_spec("forward-to-goal").presets[preset]["td3"].replace(**overrides)
    marks: dict[int, float] = {}

    class Clock(BaseCallback):
        def _on_step(self) -> bool:
            for mark in (warmup, warmup + steps):
                if self.num_timesteps >= mark and mark not in marks:
                    marks[mark] = (self.num_timesteps, time.perf_counter())
            return True

    spec = primitives.get_spec("forward-to-goal")
    if num_envs == 1:
        env = spec.make()
    else:
        from stable_baselines3.common.env_util import make_vec_env

        env = make_vec_env(lambda: spec.make(), n_envs=num_envs, seed=hp.seed)
    model = TD3(
        "MlpPolicy", env, learning_rate=hp.actor_lr, buffer_size=hp.buffer_size, learning_starts=warmup,
        batch_size=hp.batch_size, tau=hp.tau, gamma=hp.gamma, train_freq=1, gradient_steps=num_envs,
        action_noise=NormalActionNoise(np.zeros(2), hp.exploration_noise * np.ones(2)),
        policy_delay=hp.policy_delay, target_policy_noise=hp.policy_noise, target_noise_clip=hp.noise_clip,
        policy_kwargs={"net_arch": {"pi": list(hp.hidden_dims), "qf": list(hp.hidden_dims)}, "n_critics": hp.n_critics},
        seed=hp.seed, device="cpu",
    )
    model.learn(warmup + steps + num_envs, callback=Clock())
    env.close()
    return _rate(marks, warmup, steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", nargs="+", default=["tuned", "thesis"])
    parser.add_argument("--warmup", type=int, default=300, help="random steps before the timed window")
    parser.add_argument("--steps", type=int, default=1000, help="timed steps (env step + update each)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="torch threads for both")
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE", help="override our config fields")
    parser.add_argument("--sync-env", action="store_true", help="step our env in-process (default: a child process)")
    parser.add_argument("--num-envs", type=int, default=1, help="cars collecting at once, for both")
    args = parser.parse_args()
    from primitives.learners.config import parse_value

    overrides = {k: parse_value(k, v) for k, v in (pair.split("=", 1) for pair in args.set)}
    overrides["torch_threads"] = args.threads
    if args.num_envs > 1:
        overrides["num_envs"] = args.num_envs
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} thread(s); {args.steps} timed steps after {args.warmup} warm-up; "
          f"{args.num_envs} car(s) collecting")
    print(f"{'preset':8s} {'ours steps/s':>13s} {'SB3 steps/s':>12s} {'ratio':>6s}   per round (ours / SB3)")
    for preset in args.presets:
        ours, sb3 = [], []
        for _ in range(args.rounds):
            ours.append(ours_rate(preset, args.warmup, args.steps, overrides, not args.sync_env))
            sb3.append(sb3_rate(preset, args.warmup, args.steps, {k: v for k, v in overrides.items()
                                                                    if k in ("seed",)}, args.num_envs))
        o, s = statistics.median(ours), statistics.median(sb3)
        rounds = ", ".join(f"{a:.0f}/{b:.0f}" for a, b in zip(ours, sb3, strict=True))
        print(f"{preset:8s} {o:13.1f} {s:12.1f} {o / s:6.2f}   {rounds}")


if __name__ == "__main__":
    main()
