"""Learning curves: evaluation reward against environment steps, TD3 and DDPG, tuned and thesis presets.

Each (algorithm, preset, seed) is one ordinary training run (``primitives.learners.train``) on the
forward-to-goal training world with 400-step episodes; its ``metrics/evaluations.csv`` gives the
curve. The script writes ``OUT/learning_curve.png`` (mean and min-max band over seeds), and
``OUT/learning_curve.md`` (a table: best and final evaluation reward per run, and the first step at
which the evaluation reward reached the thesis's best, 235 per episode, table 4), and prints the
table. Runs already finished in OUT are reused, so an interrupted benchmark continues.

    .venv/bin/python benchmarks/learning_curve.py [--steps 30000] [--seeds 0 1 2] [--algos td3 ddpg ppo]
        [--presets tuned thesis] [--eval-every 2500] [--eval-episodes 5] [--jobs 1] [--out runs/learning-curve]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from primitives.assignments import parse_key_values
from primitives.learners.catalog import LEARNERS, learner
from primitives.runs.metrics import read_metrics

THESIS_BEST = 235.0
"""The thesis's best TD3 evaluation reward per 400-step episode (table 4: 235.27)."""


def run_one(job: tuple[str, str, int, dict, str]) -> str:
    algo, preset, seed, overrides, out = job
    run_dir = Path(out) / f"{algo}-{preset}-s{seed}"
    status = run_dir / "status.json"
    if status.is_file() and json.loads(status.read_text()).get("state") == "finished":
        return str(run_dir)
    algorithm = learner(algo)  # rsl-rl-lib's PPO writes the same run layout and metrics as TD3 and DDPG
    trainer_type = algorithm.trainer_type()
    if run_dir.exists():
        trainer = trainer_type.resume(run_dir, **algorithm.options(False))
    else:
        config = algorithm.resolve("forward-to-goal", preset, **{"seed": seed, **overrides})
        trainer = trainer_type.create(config, run_dir, **algorithm.options(False))
    trainer.run(progress=False)
    return str(run_dir)


def first_reaching(steps: np.ndarray, rewards: np.ndarray, level: float) -> str:
    reached = np.nonzero(rewards >= level)[0]
    return f"{int(steps[reached[0]])}" if len(reached) else "not reached"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=30_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--algos", nargs="+", default=list(LEARNERS), choices=list(LEARNERS))
    parser.add_argument("--presets", nargs="+", default=["tuned", "thesis"])
    parser.add_argument("--eval-every", type=int, default=2_500)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE",
                        help="override hyperparameters (each must exist for every algorithm in --algos)")
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (each uses one core)")
    parser.add_argument("--out", type=Path, default=Path("runs/learning-curve"))
    args = parser.parse_args()
    overrides = parse_key_values(args.set, "--set")
    for algo in args.algos:  # refused before any run starts, as `primitives train` does
        learner(algo).config_type()().replace(**overrides)
    overrides.update(total_steps=args.steps, eval_every=args.eval_every, eval_episodes=args.eval_episodes)
    jobs = [(a, p, s, overrides, str(args.out)) for a in args.algos for p in args.presets for s in args.seeds]
    args.out.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        run_dirs = list(pool.map(run_one, jobs))

    lines = [
        f"Evaluation reward ({args.eval_episodes} deterministic episodes of 400 steps) over {args.steps} steps.",
        "",
        "| algo | preset | seed | best (step) | final | first step >= 235 |",
        "|------|--------|------|-------------|-------|-------------------|",
    ]
    fig = Figure(figsize=(9, 5))
    ax = fig.add_subplot()
    for algo in args.algos:
        for preset in args.presets:
            curves = []
            for (a, p, seed, _, _), run_dir in zip(jobs, run_dirs, strict=True):
                if (a, p) != (algo, preset):
                    continue
                ev = read_metrics(Path(run_dir) / "metrics")["evaluations"]
                steps, rewards = ev["step"], ev["mean_reward"]
                curves.append(rewards)
                best = int(np.argmax(rewards))
                lines.append(
                    f"| {algo} | {preset} | {seed} | {rewards[best]:.1f} ({int(steps[best])}) | {rewards[-1]:.1f} "
                    f"| {first_reaching(steps, rewards, THESIS_BEST)} |"
                )
            stacked = np.stack(curves)
            ax.plot(steps, stacked.mean(axis=0), label=f"{algo} {preset} (mean of {len(curves)})")
            ax.fill_between(steps, stacked.min(axis=0), stacked.max(axis=0), alpha=0.2)
    ax.axhline(THESIS_BEST, color="k", linestyle="--", linewidth=1, label="thesis best (235)")
    ax.set_xlabel("environment step")
    ax.set_ylabel("evaluation reward per episode")
    ax.set_title("forward-to-goal: evaluation reward")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.savefig(args.out / "learning_curve.png", dpi=100)
    table = "\n".join(lines) + "\n"
    (args.out / "learning_curve.md").write_text(table)
    print(table)
    print(f"wrote {args.out / 'learning_curve.png'} and {args.out / 'learning_curve.md'}")


if __name__ == "__main__":
    main()
