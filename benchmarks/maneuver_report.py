r"""The maneuver primitives measured: each run's best actor and the scripted controller in every evaluation world.

For each primitive (``--primitives``) it takes the finished runs that ``--runs PRIMITIVE=GLOB`` names
(default ``runs/PRIMITIVE/sym-s*``), and for each run and the primitive's scripted controller it runs
``--episodes`` seeded episodes (seeds 10000 + k, the same for every row) in the training distribution and
each evaluation world (the spec's ``transfer_worlds``). An episode succeeds by the primitive's own finish
rule (``envs.Objective``: a turn's heading within 0.1 rad and no longer turning; reverse and stop at
rest on their goal), as the training evaluations count it. Beside it: the run's cost, from its own
files: wall minutes (``config.json`` to ``status.json``), env steps, and the env steps of its first
training evaluation with a success rate >= 90%.

    .venv/bin/python benchmarks/maneuver_report.py [--primitives turn reverse stop] [--episodes 50] \
        [--runs turn='runs/turn/sym-s*'] [--out benchmarks/results]

Writes ``OUT/maneuvers.md`` and ``OUT/maneuvers.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np
import torch
from skill_report import finished_runs

import primitives
from primitives import get_spec
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.learners.actor_file import load_actor
from primitives.learners.evaluation import evaluate
from primitives.tables import markdown_table

SEED_BASE = 10_000


class ScriptedActor:
    """A primitive's scripted controller behind the learners' actor call (``actor(obs (1, 414)) -> (1, 2)``)."""

    def __init__(self, primitive: str) -> None:
        self.controller = get_spec(primitive).baseline()

    def __call__(self, obs: torch.Tensor) -> torch.Tensor:
        """Actions ``(batch, 2)`` for observations ``(batch, 414)``."""
        return torch.as_tensor(self.controller.act(obs.numpy()))


def evaluate_one(job: tuple[str, str | None, str, int]) -> dict:
    """One row: ``(primitive, run dir or None for the scripted controller, world, episodes)``."""
    primitive, run_dir, world, episodes = job
    torch.set_num_threads(1)
    actor = ScriptedActor(primitive) if run_dir is None else load_actor(Path(run_dir) / "best" / "actor.pt")
    env = get_spec(primitive).make(world)
    try:
        result = evaluate(actor, env, [SEED_BASE + k for k in range(episodes)], 0)
    finally:
        env.close()
    return {"primitive": primitive, "run": run_dir or "scripted", "world": world,
            "success_rate": result.success_rate, "collision_rate": result.collision_rate,
            "mean_steps": float(np.mean(result.episode_lengths)), "mean_final_error": result.mean_final_distance}


def run_cost(run_dir: Path, threshold: float = 0.9) -> dict:
    """Minutes, env steps and env steps to a training evaluation with success >= ``threshold``."""
    config = json.loads((run_dir / "config.json").read_text())
    seconds = (run_dir / "status.json").stat().st_mtime - (run_dir / "config.json").stat().st_mtime
    first = None
    with open(run_dir / "metrics" / "evaluations.csv", newline="") as f:
        for row in csv.DictReader(f):
            if float(row["success_rate"]) >= threshold:
                first = int(row["step"])
                break
    return {"minutes": seconds / 60.0, "env_steps": int(config["total_steps"]), "steps_to_90": first,
            "seed": int(config["seed"])}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--primitives", nargs="+", default=["turn", "reverse", "stop"])
    parser.add_argument("--runs", action="append", default=[], metavar="PRIMITIVE=GLOB")
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args(argv)
    patterns = {p: f"runs/{p}/sym-s*" for p in args.primitives}
    for item in args.runs:
        name, _, pattern = item.partition("=")
        patterns[name] = pattern
    runs = {p: finished_runs(patterns[p]) for p in args.primitives}
    jobs = []
    for p in args.primitives:
        spec = get_spec(p)
        worlds = (spec.train_world, *spec.transfer_worlds)
        jobs += [(p, str(r) if r else None, w, args.episodes) for r in [None, *runs[p]] for w in worlds]
    print(f"{len(jobs)} evaluations of {args.episodes} episodes on {args.workers} workers", file=sys.stderr)
    with Pool(args.workers) as pool:
        rows = pool.map(evaluate_one, jobs)
    costs = {str(r): run_cost(r) for p in args.primitives for r in runs[p]}
    atomic_write_json(args.out / "maneuvers.json", {"episodes": args.episodes, "rows": rows, "costs": costs})
    atomic_write_text(args.out / "maneuvers.md", render(args, rows, costs))
    print(render(args, rows, costs))
    return 0


def render(args, rows: list[dict], costs: dict) -> str:
    lines = ["# The maneuver primitives: success by their finish rule, per run and world", "",
             f"`.venv/bin/python benchmarks/maneuver_report.py --episodes {args.episodes}`: {args.episodes} episodes "
             "per row, the same seeds in every row; success = the primitive's finish rule; guard off (no composer).",
             ""]
    for p in args.primitives:
        spec = get_spec(p)
        worlds = (spec.train_world, *spec.transfer_worlds)
        mine = [r for r in rows if r["primitive"] == p]
        header = ["run", *(f"{w} success / collisions / steps" for w in worlds), "minutes", "env steps",
                  "steps to 90%"]
        table = []
        for run in dict.fromkeys(r["run"] for r in mine):
            cells = [Path(run).name]
            for w in worlds:
                (r,) = [x for x in mine if x["run"] == run and x["world"] == w]
                cells.append(f"{r['success_rate']:.0%} / {r['collision_rate']:.0%} / {r['mean_steps']:.0f}")
            cost = costs.get(run)
            cells += ["-", "-", "-"] if cost is None else [
                f"{cost['minutes']:.1f}", str(cost["env_steps"]), str(cost["steps_to_90"] or "never")]
            table.append(cells)
        learned = [x for x in mine if x["run"] != "scripted"]
        lines += [f"## {p}", "", spec.description, "", markdown_table(header, table), ""]
        if learned:
            worst = min(x["success_rate"] for x in learned)
            most = max(x["collision_rate"] for x in learned)
            minutes = [costs[x]["minutes"] for x in dict.fromkeys(x["run"] for x in learned)]
            lines += [f"Over {len(minutes)} seeds: lowest success {worst:.0%}, highest collision rate {most:.0%}, "
                      f"training {statistics.median(minutes):.1f} min median (max {max(minutes):.1f}).", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    assert primitives  # registers every primitive
    raise SystemExit(main())
