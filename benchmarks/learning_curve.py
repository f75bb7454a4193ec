"""Learning curves: evaluation reward against environment steps, TD3, DDPG and PPO, tuned and thesis presets.

A thin call of a sweep (``primitives.sweep``, Ray Tune): each (algorithm, preset, seed) is one
trial, an ordinary training run on the forward-to-goal training world, and its
``metrics/evaluations.csv`` gives the curve. With ``--sweep DIR`` it only reads a sweep that ran
already (``primitives sweep sweeps/learning_curve.toml`` or ``sweeps/thesis_td3_ddpg.toml``, from its
storage path ``STORAGE/NAME``, on any machine that mounts it); otherwise it runs the sweep the flags
describe as ``STORAGE/NAME`` first, continuing it if it was interrupted (finished runs are reused).

It writes ``DIR/learning_curve.png`` (mean and min-max band over seeds) and ``DIR/learning_curve.md``
(a table: best and final evaluation reward per run, and the first step at which the evaluation
reward reached the thesis's best, 235 per episode, table 4), and prints the table.

    .venv/bin/python benchmarks/learning_curve.py --sweep runs/sweeps/thesis-td3-ddpg
    .venv/bin/python benchmarks/learning_curve.py [--steps 30000] [--seeds 0 1 2] [--algos td3 ddpg ppo]
        [--presets tuned thesis] [--eval-every 2500] [--eval-episodes 5] [--set FIELD=VALUE ...] [--jobs N]
        [--storage runs/sweeps] [--name learning-curve] [--address auto|HOST:PORT]
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from primitives.assignments import parse_key_values
from primitives.learners.catalog import LEARNERS, learner
from primitives.runs.metrics import read_metrics
from primitives.sweep import SweepConfig, read_sweep_config, sweep_runs
from primitives.sweep.results import SWEEP_FILE

THESIS_BEST = 235.0
"""The thesis's best TD3 evaluation reward per 400-step episode (table 4: 235.27)."""


def first_reaching(steps: np.ndarray, rewards: np.ndarray, level: float) -> str:
    reached = np.nonzero(rewards >= level)[0]
    return f"{int(steps[reached[0]])}" if len(reached) else "not reached"


def run_flags_sweep(args: argparse.Namespace) -> Path:
    """Run (or continue) the sweep the flags describe; its directory."""
    from primitives.sweep.runner import SweepOptions, run_sweep

    overrides = parse_key_values(args.set, "--set")
    for algo in args.algos:  # refused before any run starts, as `primitives train` does
        learner(algo).config_type()().replace(**overrides)
    overrides.update(total_steps=args.steps, eval_every=args.eval_every, eval_episodes=args.eval_episodes)
    sweep = SweepConfig(args.name, "forward-to-goal", tuple(args.algos), tuple(args.presets), tuple(args.seeds),
                        overrides, source="benchmarks/learning_curve.py")
    sweep_dir = Path(args.storage) / args.name
    options = SweepOptions(storage=str(args.storage), address=args.address, resume=(sweep_dir / SWEEP_FILE).is_file(),
                           max_concurrent=args.jobs)
    outcome = run_sweep(sweep, options)
    if not outcome.complete:
        raise SystemExit(f"sweep {sweep_dir} did not finish ({outcome.errors or outcome.trial_states}); run this "
                         "again to continue it")
    return sweep_dir


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sweep", type=Path, default=None, metavar="DIR",
                        help="read the finished sweep in DIR (STORAGE/NAME) instead of running one")
    parser.add_argument("--steps", type=int, default=30_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--algos", nargs="+", default=list(LEARNERS), choices=list(LEARNERS))
    parser.add_argument("--presets", nargs="+", default=["tuned", "thesis"])
    parser.add_argument("--eval-every", type=int, default=2_500)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE",
                        help="override hyperparameters (each must exist for every algorithm in --algos)")
    parser.add_argument("--jobs", type=int, default=None, help="runs in parallel (default: one per core)")
    parser.add_argument("--storage", type=Path, default=Path("runs/sweeps"), help="the sweep's storage path")
    parser.add_argument("--name", default="learning-curve", help="the sweep's name (its directory in --storage)")
    parser.add_argument("--address", default=None, help="an existing Ray cluster (auto or HOST:PORT)")
    args = parser.parse_args()
    sweep_dir = args.sweep or run_flags_sweep(args)
    sweep = read_sweep_config(sweep_dir)
    runs = [run for run in sweep_runs(sweep_dir) if run.state == "finished"]
    hp = runs[0].config["hyperparameters"] if runs else {}

    lines = [
        f"Evaluation reward ({hp.get('eval_episodes', '?')} deterministic episodes) of sweep {sweep.name} "
        f"({sweep_dir}), {len(runs)} finished runs.",
        "",
        "| algo | preset | seed | steps | best (step) | final | first step >= 235 |",
        "|------|--------|------|-------|-------------|-------|-------------------|",
    ]
    groups: dict[tuple[str, str], list] = defaultdict(list)
    for run in runs:
        groups[(run.config["algo"], run.config["preset"])].append(run)
    fig = Figure(figsize=(9, 5))
    ax = fig.add_subplot()
    for (algo, preset), members in sorted(groups.items()):
        curves = []
        for run in sorted(members, key=lambda r: r.config["seed"]):
            ev = read_metrics(run.root / "metrics")["evaluations"]
            steps, rewards = ev["step"], ev["mean_reward"]
            curves.append(rewards)
            best = int(np.argmax(rewards))
            lines.append(
                f"| {algo} | {preset} | {run.config['seed']} | {run.total_steps} | {rewards[best]:.1f} "
                f"({int(steps[best])}) | {rewards[-1]:.1f} | {first_reaching(steps, rewards, THESIS_BEST)} |"
            )
        length = min(len(c) for c in curves)
        stacked = np.stack([c[:length] for c in curves])
        ax.plot(steps[:length], stacked.mean(axis=0), label=f"{algo} {preset} (mean of {len(curves)})")
        ax.fill_between(steps[:length], stacked.min(axis=0), stacked.max(axis=0), alpha=0.2)
    ax.axhline(THESIS_BEST, color="k", linestyle="--", linewidth=1, label="thesis best (235)")
    ax.set_xlabel("environment step")
    ax.set_ylabel("evaluation reward per episode")
    ax.set_title(f"forward-to-goal: evaluation reward (sweep {sweep.name})")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.savefig(Path(sweep_dir) / "learning_curve.png", dpi=100)
    table = "\n".join(lines) + "\n"
    (Path(sweep_dir) / "learning_curve.md").write_text(table)
    print(table)
    print(f"wrote {Path(sweep_dir) / 'learning_curve.png'} and {Path(sweep_dir) / 'learning_curve.md'}")
    print(f"the report reads its runs with: .venv/bin/python benchmarks/report.py --runs {Path(sweep_dir) / 'runs'}")


if __name__ == "__main__":
    main()
