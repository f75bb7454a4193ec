r"""The compound tasks run end to end: composed, scripted, and monolithic where trained.

Each task runs composed from the shipped primitives, from the scripted controllers, and by one monolithic
policy per task where one was trained (``benchmarks/monolithic.py``).

For each task (``--tasks``, default the four compound ones) and agent it runs ``--episodes`` seeded
episodes (seed k for episode k, the same for every agent) through the composer (``TaskRunner``; the
task's guard and switch as the file sets them). An episode succeeds when every step succeeds; for a
monolithic policy, when it comes to rest on the task's final goal and stays (``monolithic.py``).

    .venv/bin/python benchmarks/compound_tasks.py [--tasks l-corridor s-bend box-pass dead-end] \
        [--episodes 50] [--monolithic 'runs/monolithic/*'] [--out benchmarks/results]

Writes ``OUT/compound_tasks.md``, ``OUT/compound_tasks.json`` and ``OUT/compound_tasks.png``.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

import primitives
from composer import TaskRunner, load_task
from composer.skill import skills_for
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.tables import markdown_table

TASKS = ("l-corridor", "s-bend", "box-pass", "dead-end")


def run_composed(job: tuple[str, str, int]) -> dict:
    """``(task, "composed" | "scripted", episodes)``: the composer's run of the task."""
    import torch

    torch.set_num_threads(1)
    name, agent, episodes = job
    task = load_task(name)
    skills = skills_for(task, scripted=agent == "scripted")
    with TaskRunner(task, skills) as runner:
        results = runner.run(episodes, seed=0)
    versions = sorted({s.ref for s in skills})
    return {"task": name, "agent": agent, "skills": versions, "episodes": episodes,
            "success_rate": float(np.mean([r.success for r in results])),
            "collision_rate": float(np.mean([r.collided for r in results])),
            "mean_steps": float(np.mean([r.total_steps for r in results])),
            "mean_reward": float(np.mean([r.reward for r in results]))}


def run_monolithic(job: tuple[str, str, int]) -> dict:
    """``(task, run dir, episodes)``: a monolithic policy's episodes (``benchmarks/monolithic.py``)."""
    from monolithic import evaluate_monolithic

    name, run_dir, episodes = job
    return evaluate_monolithic(name, Path(run_dir), episodes)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS))
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--monolithic", default="runs/monolithic/*", help="glob of monolithic run directories")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args(argv)
    jobs = [(t, agent, args.episodes) for t in args.tasks for agent in ("composed", "scripted")]
    mono = [(json.loads((Path(r) / "monolithic.json").read_text())["task"], r, args.episodes)
            for r in sorted(glob.glob(args.monolithic)) if (Path(r) / "monolithic.json").is_file()]
    mono = [j for j in mono if j[0] in args.tasks]
    print(f"{len(jobs) + len(mono)} runs of {args.episodes} episodes on {args.workers} workers", file=sys.stderr)
    with Pool(args.workers) as pool:
        rows = pool.map(run_composed, jobs) + pool.map(run_monolithic, mono)
    rows += kept_monolithic(args.out / "compound_tasks.json", args.tasks, args.episodes, {j[0] for j in mono})
    atomic_write_json(args.out / "compound_tasks.json", {"episodes": args.episodes, "rows": rows})
    atomic_write_text(args.out / "compound_tasks.md", render(args, rows))
    plot(rows, args.tasks, args.out / "compound_tasks.png")
    print(render(args, rows))
    return 0


def kept_monolithic(previous: Path, tasks: list[str], episodes: int, measured: set[str]) -> list[dict]:
    """The previous results' monolithic rows for tasks whose monolithic run is not on this machine.

    A monolithic policy takes 20 minutes a task to train and does not change when a primitive does, so a
    rerun for a new primitive version keeps its rows (same task, same episode count), marked ``kept``.
    """
    if not previous.is_file():
        return []
    rows = json.loads(previous.read_text()).get("rows", [])
    return [{**r, "kept": True} for r in rows if r["agent"].startswith("monolithic") and r["task"] in tasks
            and r["task"] not in measured and r.get("episodes") == episodes]


def render(args, rows: list[dict]) -> str:
    header = ["task", "agent", "success", "collisions", "mean steps", "mean reward", "skills"]
    table = [[r["task"], r["agent"] + ("*" if r.get("kept") else ""), f"{r['success_rate']:.0%}",
              f"{r['collision_rate']:.0%}", f"{r['mean_steps']:.0f}",
              f"{r['mean_reward']:.1f}", ", ".join(r.get("skills", []))] for r in rows]
    return "\n".join([
        "# Compound tasks: composed from the shipped primitives, the scripted controllers, one monolithic policy",
        "", f"`.venv/bin/python benchmarks/compound_tasks.py --episodes {args.episodes}`: episode k reset with seed k "
        "for every agent; success = every step of the task succeeded (monolithic: at rest on the final goal).",
        "The reward is each step's primitive's measure, summed (not comparable across agents for the monolithic "
        "policy, which has no steps: its own arrive reward).",
        *(["Rows marked * are kept from the previous results: their monolithic runs are not on this machine."]
          if any(r.get("kept") for r in rows) else []),
        "", markdown_table(header, table), ""])


def plot(rows: list[dict], tasks: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def kind(agent: str) -> str:
        return "monolithic TD3" if agent.startswith("monolithic") else agent

    agents = list(dict.fromkeys(kind(r["agent"]) for r in rows))
    width = 0.8 / max(len(agents), 1)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for k, agent in enumerate(agents):
        values = np.array([next((100 * r["success_rate"] for r in rows if r["task"] == t and kind(r["agent"]) == agent),
                                np.nan) for t in tasks])
        x = np.arange(len(tasks)) + (k - (len(agents) - 1) / 2) * width
        ax.bar(x, values, width, label=agent)
        for xi, v in zip(x, values, strict=True):
            if np.isfinite(v):
                ax.text(xi, v + 1.5, f"{v:.0f}%", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(np.arange(len(tasks)), tasks)
    ax.set_ylabel("episodes succeeded (%)")
    ax.set_ylim(0, 112)
    ax.axhline(90, color="grey", lw=0.8, ls="--")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=len(agents), frameon=False)
    ax.set_title("Compound tasks: composed primitives against the alternatives")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    assert primitives  # registers every primitive
    raise SystemExit(main())
