"""Sweep scaling: the same 4-trial sweep with 1 and with 2 workers, wall time of each and the speed-up.

One Ray instance (``--cpus``, default 2) runs both sweeps, one after the other, into a temporary
storage path: first with at most one trial at a time, then with two. Each trial is a short TD3 run
(``--steps``, default 2,000; 100-step episodes, evaluated twice). The wall time is the Tuner's, from
its start to its last trial's end, so Ray's own start-up is left out of both.

    .venv/bin/python benchmarks/sweep_scaling.py [--steps 2000] [--cpus 2] [--out benchmarks/results/sweep_scaling.md]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
from pathlib import Path

SWEEP = """\
name = "{name}"
primitive = "forward-to-goal"
algos = ["td3"]
presets = ["thesis"]
seeds = [0, 1, 2, 3]

[overrides]
total_steps = {steps}
learning_starts = {starts}
eval_every = {every}
eval_episodes = 1

[run]
max_episode_steps = 100
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2_000, help="environment steps per trial")
    parser.add_argument("--cpus", type=int, default=2, help="CPUs of the local Ray")
    parser.add_argument("--out", type=Path, default=None, help="also write the table here (Markdown)")
    args = parser.parse_args()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    from primitives.sweep import parse_sweep
    from primitives.sweep.runner import SweepOptions, require_ray, run_sweep

    ray = require_ray()
    load = os.getloadavg()[0]
    ray.init(num_cpus=args.cpus, include_dashboard=False, logging_level="WARNING")
    walls = {}
    with tempfile.TemporaryDirectory() as storage:
        for workers in (1, 2):
            text = SWEEP.format(name=f"scaling-{workers}", steps=args.steps, starts=args.steps // 4,
                                every=args.steps // 2)
            outcome = run_sweep(parse_sweep(text, "sweep_scaling.py"),
                                SweepOptions(storage=storage, max_concurrent=workers, progress_interval=1e6))
            if not outcome.complete:
                raise SystemExit(f"the {workers}-worker sweep did not finish: {outcome.errors or outcome.trial_states}")
            walls[workers] = outcome.wall_s
    ray.shutdown()
    lines = [
        f"4 TD3 trials of {args.steps} steps each (thesis preset, 100-step episodes, 2 one-episode evaluations), "
        f"one Ray with {args.cpus} CPUs on {platform.machine()} ({os.cpu_count()} cores seen, 1-minute load average "
        f"{load:.1f} before it started).",
        "",
        "| workers | wall time (s) | speed-up |",
        "|---------|---------------|----------|",
        f"| 1 | {walls[1]:.1f} | 1.00x |",
        f"| 2 | {walls[2]:.1f} | {walls[1] / walls[2]:.2f}x |",
    ]
    table = "\n".join(lines) + "\n"
    print(table)
    if args.out is not None:
        args.out.write_text(table)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
