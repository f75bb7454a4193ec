r"""A forward-to-goal candidate in the compound tasks, before it is shipped.

The skill report and the sweeps drive forward-to-goal in straight corridors; the compound tasks put it
beside corners, side branches and lanes it was never trained near. This runs every compound task with
each candidate (a training run directory, one of its actor files such as ``RUN/evaluations/step-N.pt``,
or an export ref) in every forward-to-goal step, the other steps the newest shipped export of their
primitive, for ``--episodes`` seeded episodes (seed k for episode k, the same for every candidate), and
lists the step where each failed episode stopped.

    .venv/bin/python benchmarks/candidate_tasks.py runs/skill/RUN ... [--episodes 3] \
        [--tasks l-corridor s-bend box-pass dead-end] [--jobs 2] [--out runs/candidates] [--name candidate_tasks]

The shipped ``forward-to-goal`` (newest export) is always measured beside the candidates. Writes
``OUT/NAME.{md,json}`` and prints the table.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from command_line import made_by
from compound_tasks import TASKS
from tqdm import tqdm
from variation_sweep import skill_for

from composer import TaskRunner, load_task
from composer.skill import load_skill, skills_for
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.tables import markdown_table

SHIPPED = "forward-to-goal"


def _where(steps) -> str:
    """The first step that failed: its name, outcome and distance to its goal when it ended.

    A step succeeds by its own ``until``: "reached" ends a ``reached`` step well, "finished" a ``finished`` one.
    """
    step = next((s for s in steps if not s.success), None)
    if step is None:
        return "collided"
    return f"{step.name} {step.outcome} {step.final_distance:.2f} m from its goal"


def run_task(job: tuple[str, str, int]) -> dict:
    """``(candidate, task, episodes)``: the task composed with the candidate as its forward-to-goal."""
    import torch

    torch.set_num_threads(1)
    candidate, name, episodes = job
    mine = skill_for(candidate)
    task = load_task(name)
    skills = skills_for(task, loader=lambda primitive, version: mine if primitive == SHIPPED
                        else load_skill(primitive, version))
    with TaskRunner(task, skills) as runner:
        results = runner.run(episodes, seed=0)
    failed = [f"{i}: {_where(r.steps)}" for i, r in enumerate(results) if not r.success or r.collided]
    return {"candidate": candidate, "task": name, "episodes": episodes,
            "success_rate": float(np.mean([r.success and not r.collided for r in results])),
            "collision_rate": float(np.mean([r.collided for r in results])),
            "mean_steps": float(np.mean([r.total_steps for r in results])), "failed": failed}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("candidates", nargs="+", help="training run directories or export refs (forward-to-goal@N)")
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--episodes", type=int, default=3, help="episodes per task and candidate (default 3)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--out", type=Path, default=Path("runs/candidates"))
    parser.add_argument("--name", default="candidate_tasks", help="the files' name: OUT/NAME.{md,json}")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be >= 1")
    candidates = list(dict.fromkeys([*args.candidates, SHIPPED]))
    for ref in candidates:
        skill_for(ref)  # a bad candidate fails here, before anything runs
    jobs = [(c, task, args.episodes) for c in candidates for task in args.tasks]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(tqdm(pool.map(run_task, jobs), total=len(jobs), unit="task", file=sys.stderr))
    by = {(r["candidate"], r["task"]): r for r in rows}
    table = [[c, *(f"{100 * by[c, t]['success_rate']:.0f}% / {100 * by[c, t]['collision_rate']:.0f}% / "
                   f"{by[c, t]['mean_steps']:.0f}" for t in args.tasks),
              "; ".join(f"{t} {f}" for t in args.tasks for f in by[c, t]["failed"]) or "-"] for c in candidates]
    command = made_by(__file__, argv)
    text = "\n".join([
        "# Forward-to-goal candidates in the compound tasks", "",
        f"{args.episodes} episodes per task (seed k for episode k); each cell: success / collisions / mean steps; "
        f"failed: episode and the step where it stopped. `{SHIPPED}` is the newest shipped export. Made by {command}.",
        "",
        markdown_table(["Candidate", *args.tasks, "Failed"], table), "",
    ])
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / f"{args.name}.json", {"episodes": args.episodes, "rows": rows})
    atomic_write_text(args.out / f"{args.name}.md", text)
    print(text)


if __name__ == "__main__":
    main()
