r"""How much a forward-to-goal run's skill changes from one evaluated checkpoint to the next.

A run keeps one actor, its best by the mean training-world evaluation reward. This measures every actor a
run evaluated (runs trained with ``--keep-evaluated-actors true``: ``RUN/evaluations/step-N.pt``) in three
worlds and two held-out cases, so that the spread between checkpoints of one seed can be set beside the
spread between seeds, and the training evaluation's choice beside the others.

    .venv/bin/python benchmarks/checkpoint_spread.py runs/skill/v26-snap-s1 runs/skill/v26-snap-s3 \\
        [--episodes 6] [--from-step 20000] [--jobs 2] [--out benchmarks/results]

Writes ``OUT/checkpoint_spread.{md,json,png}`` and prints the tables: per run and evaluated step, the
training evaluation's mean reward and collision rate, and per case arrive rate / collision rate / thesis
reward (equations 1-5); per run and world, the thesis reward's range over the steps.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from skill_report import HELD_OUT, THESIS_TABLE_5, measure, run_skill

from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.runs.layout import RunLayout
from primitives.runs.metrics import read_metrics
from primitives.tables import markdown_table

CASES = {
    "training": ("training", {}),
    "boundary-free": ("boundary-free", {}),
    "continuous-path": ("continuous-path", {}),
    "goal 1 m, wall 0.5 m past it": HELD_OUT["goal 1 m, wall 0.5 m past it"],
    "wall 1.5 m ahead, goal 4 m behind it": HELD_OUT["wall 1.5 m ahead, goal 4 m behind it"],
}
"""Case label -> (world, variations): the worlds where table 5 is met or not, and two walls near the goal."""


def kept_actors(run: Path, from_step: int) -> dict[int, Path]:
    """Step -> kept actor file of ``run`` at ``from_step`` or later; SystemExit if it kept none."""
    layout = RunLayout(run)
    actors = {int(p.stem.split("-")[1]): p for p in sorted(layout.evaluations.glob("step-*.pt"))}
    actors = {step: path for step, path in actors.items() if step >= from_step}
    if not actors:
        raise SystemExit(f"{run} kept no evaluated actor at step >= {from_step} (train it with "
                         f"--keep-evaluated-actors true; expected {layout.evaluations}/step-N.pt)")
    return actors


def measure_actor(run: str, actor: Path, world: str, variations: dict, episodes: int) -> dict:
    """Arrive rate, collision rate and thesis reward of ``run``'s actor file ``actor`` in ``world``."""
    row = measure(run_skill(run, actor), world, variations, episodes)
    return {"arrive_rate": row.arrive_rate, "collision_rate": row.collision_rate, "thesis_reward": row.average_reward}


def evaluate_actor(job: tuple[str, int, str, str, dict, int]) -> dict:
    run, step, label, world, variations, episodes = job
    figures = measure_actor(run, RunLayout(Path(run)).evaluated_actor(step), world, variations, episodes)
    return {"run": Path(run).name, "step": step, "case": label, **figures}


def best_rule_step(run: Path) -> int:
    """The step of the actor a run keeps by default: its last new best training evaluation (the ``best`` column).

    With ``average_actors_over`` the run's ``best/`` holds the average instead, so ``best/evaluation.json`` does
    not tell this step; the metrics do.
    """
    table = read_metrics(RunLayout(run).metrics)["evaluations"]
    return int(table["step"][np.flatnonzero(table["best"].astype(bool))[-1]])


def training_evaluations(run: Path) -> dict[int, tuple[float, float]]:
    """Step -> (mean reward, collision rate) of the run's own evaluations."""
    table = read_metrics(RunLayout(run).metrics)["evaluations"]
    columns = zip(table["step"], table["mean_reward"], table["collision_rate"], strict=True)
    return {int(step): (float(reward), float(collisions)) for step, reward, collisions in columns}


def tables(results: list[dict], runs: list[Path], episodes: int) -> str:
    by_run: dict[str, dict[int, dict[str, dict]]] = {}
    for r in results:
        by_run.setdefault(r["run"], {}).setdefault(r["step"], {})[r["case"]] = r
    parts = [f"# Forward-to-goal: the skill from checkpoint to checkpoint\n\n{episodes} episodes per case and "
             "evaluated actor, seeds 0 and up, guard off. Cells: arrive rate / collision rate / thesis reward "
             "(equations 1-5). *Training evaluation*: the run's own mean reward over its evaluation episodes "
             "(the rule that picks a run's actor by default, its pick marked *best*) and their collision rate."]
    summary = []
    for run in runs:
        steps = by_run[run.name]
        own = training_evaluations(run)
        best = best_rule_step(run)
        rows = []
        for step, cases in sorted(steps.items()):
            reward, collisions = own.get(step, (float("nan"), float("nan")))
            mark = " (best)" if step == best else ""
            rows.append([f"{step}{mark}", f"{reward:.1f} / {collisions:.0%}"] + [
                f"{c['arrive_rate']:.0%} / {c['collision_rate']:.0%} / {c['thesis_reward']:.1f}"
                for c in (cases[label] for label in CASES)])
        parts.append(f"## {run.name}\n\n" + markdown_table(["Step", "Training evaluation", *CASES], rows))
        for world, bar in THESIS_TABLE_5.items():
            if world not in CASES:
                continue
            values = np.array([cases[world]["thesis_reward"] for cases in steps.values()])
            summary.append([run.name, world, f"{values.min():.1f}", f"{np.median(values):.1f}", f"{values.max():.1f}",
                            f"{steps[best][world]['thesis_reward']:.1f}" if best in steps else "-",
                            f"{np.mean(values >= bar):.0%}"])
        collided = sum(c["collision_rate"] > 0 for cases in steps.values() for c in cases.values())
        summary.append([run.name, "any case: actors that touched a wall", "", "", str(collided), "", ""])
    parts.insert(1, "## Thesis reward over the evaluated actors\n\n" + markdown_table(
        ["Run", "World", "Min", "Median", "Max", "Best actor", "Actors at or over table 5"], summary))
    return "\n\n".join(parts) + "\n"


def plot(results: list[dict], path: Path) -> None:
    worlds = [w for w in THESIS_TABLE_5 if w in CASES]
    figure = Figure(figsize=(5 * len(worlds), 3.8), layout="constrained")
    axes = figure.subplots(1, len(worlds), squeeze=False)[0]
    for ax, world in zip(axes, worlds, strict=True):
        for run in sorted({r["run"] for r in results}):
            points = sorted((r["step"], r["thesis_reward"]) for r in results if r["run"] == run and r["case"] == world)
            ax.plot(*zip(*points, strict=True), marker="o", label=run)
        ax.axhline(THESIS_TABLE_5[world], color="k", linestyle="--", label="thesis TD3 (table 5)")
        ax.set(title=world, xlabel="training step of the actor", ylabel="thesis reward (equations 1-5)")
        ax.legend(fontsize=8)
    figure.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--episodes", type=int, default=6)
    parser.add_argument("--from-step", type=int, default=20_000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args()
    jobs = [(str(run), step, label, world, variations, args.episodes)
            for run in args.runs for step in kept_actors(run, args.from_step)
            for label, (world, variations) in CASES.items()]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(evaluate_actor, jobs))
    text = tables(results, args.runs, args.episodes)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "checkpoint_spread.md", text)
    atomic_write_json(args.out / "checkpoint_spread.json", {"episodes": args.episodes, "results": results})
    plot(results, args.out / "checkpoint_spread.png")
    print(text)


if __name__ == "__main__":
    main()
