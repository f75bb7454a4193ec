r"""Keep a run's best evaluated actor, or the mean of its late ones? Both measured per seed on the same episodes.

A run keeps, by default, the actor with the highest mean reward over its 10 training evaluation episodes
(*best*). With ``average_actors_over`` (``--average-actors-over 0.5``) it keeps instead the mean of the weights of
every actor evaluated over the last share of the run (*average*, ``primitives.learners.averaging``). For runs
trained with ``--keep-evaluated-actors true`` both can be rebuilt from ``RUN/evaluations/step-N.pt``; this
measures them in the four worlds (``--episodes``) and beside two walls near the goal (``--side-episodes``).

    .venv/bin/python benchmarks/actor_averaging.py 'runs/skill/v28-at0.3-avg-s[0-9]' \\
        [--share 0.5] [--episodes 50] [--side-episodes 10] [--jobs 2] [--out benchmarks/results]

Writes ``OUT/actor_averaging.{md,json}`` and prints the tables: per run and case, arrive rate / collision rate
/ thesis reward (equations 1-5) of each actor; per world, how many seeds each reaches table 5 on.
"""

from __future__ import annotations

import argparse
import glob
import json
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from checkpoint_spread import best_rule_step, kept_actors, measure_actor
from skill_report import HELD_OUT, THESIS_TABLE_5, WORLDS

from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.learners.actor_file import load_actor, save_actor
from primitives.learners.averaging import ActorAverage, first_averaged_step
from primitives.runs.layout import RunLayout
from primitives.tables import markdown_table

SIDE_CASES = ("goal 1 m, wall 0.5 m past it", "wall 1.5 m ahead, goal 4 m behind it")
"""Held-out cases measured beside the worlds: a wall just past a short goal, and one that blocks the goal."""


def averaged_actor(run: Path, share: float, path: Path) -> list[int]:
    """Save to ``path`` the mean of ``run``'s kept actors over the last ``share`` of it, as training builds it."""
    total = json.loads(RunLayout(run).config.read_text())["total_steps"]
    actors = kept_actors(run, first_averaged_step(share, total))
    average = None
    for step, actor_path in sorted(actors.items()):
        actor = load_actor(actor_path)
        average = average or ActorAverage(actor, min(actors))
        average.add(actor, step)
    save_actor(average.actor, path)
    return average.steps


def evaluate(job: tuple[str, str, str, str, str, dict, int]) -> dict:
    run, rule, actor_path, label, world, variations, episodes = job
    figures = measure_actor(run, Path(actor_path), world, variations, episodes)
    return {"run": Path(run).name, "rule": rule, "case": label, **figures}


def tables(results: list[dict], picks: dict[str, dict], episodes: int, side_episodes: int) -> str:
    cell = {(r["run"], r["rule"], r["case"]): r for r in results}
    cases = [*WORLDS, *SIDE_CASES]
    rows, counts = [], []
    for run in picks:
        for case in cases:
            best, average = cell[(run, "best", case)], cell[(run, "average", case)]
            rows.append([run, case, *(f"{r['arrive_rate']:.0%} / {r['collision_rate']:.0%} / {r['thesis_reward']:.1f}"
                                      for r in (best, average)),
                         f"{average['thesis_reward'] - best['thesis_reward']:+.1f}"])
    for world, bar in THESIS_TABLE_5.items():
        line = [world, f"{bar:.2f}"]
        for rule in ("best", "average"):
            values = np.array([cell[(run, rule, world)]["thesis_reward"] for run in picks])
            line += [f"{values.mean():.1f} ({values.min():.1f})", f"{int((values >= bar).sum())} of {len(values)}"]
        counts.append(line)
    steps = "; ".join(f"{run}: best at {pick['best']}, average of {pick['average'][0]}-{pick['average'][-1]} "
                      f"({len(pick['average'])} actors)" for run, pick in picks.items())
    return (
        "# Forward-to-goal: the best evaluated actor or the average of the late ones\n\n"
        f"{episodes} episodes per world, {side_episodes} per held-out case, guard off, the same episodes for both "
        "actors. *Best*: the evaluated actor with the highest training evaluation reward (a run's default); "
        f"*average*: the mean of the weights of the actors evaluated over the run's last share ({steps}).\n\n"
        "## Table 5 per seed\n\n"
        + markdown_table(["World", "Table 5", "Best: mean (worst)", "Best: seeds at or over", "Average: mean (worst)",
                          "Average: seeds at or over"], counts)
        + "\n\n## Per run\n\nCells: arrive rate / collision rate / thesis reward.\n\n"
        + markdown_table(["Run", "Case", "Best", "Average", "Average - best"], rows) + "\n"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="run directories or globs, trained with --keep-evaluated-actors true")
    parser.add_argument("--share", type=float, default=0.5)
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--side-episodes", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args()
    if not 0.0 < args.share <= 1.0:
        parser.error(f"--share must be in (0, 1], got {args.share}")
    runs = sorted({Path(p) for pattern in args.runs for p in (glob.glob(pattern) or [pattern])})
    with tempfile.TemporaryDirectory() as scratch:
        picks, jobs = {}, []
        for run in runs:
            best = best_rule_step(run)
            average_path = Path(scratch) / f"{run.name}-average.pt"
            picks[run.name] = {"best": best, "average": averaged_actor(run, args.share, average_path)}
            actors = {"best": kept_actors(run, best)[best], "average": average_path}
            cases = [(world, world, {}, args.episodes) for world in WORLDS]
            cases += [(label, *HELD_OUT[label], args.side_episodes) for label in SIDE_CASES]
            jobs += [(str(run), rule, str(path), *case) for rule, path in actors.items() for case in cases]
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(evaluate, jobs))
    text = tables(results, picks, args.episodes, args.side_episodes)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "actor_averaging.md", text)
    atomic_write_json(args.out / "actor_averaging.json", {
        "episodes": args.episodes, "side_episodes": args.side_episodes, "share": args.share, "picks": picks,
        "results": results})
    print(text)


if __name__ == "__main__":
    main()
