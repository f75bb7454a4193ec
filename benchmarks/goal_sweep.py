"""Goal sweep: arrive rate and final distance against goal distance, per world, for every shipped actor.

A skill is judged at goals it was not trained on. For each goal distance (1, 2, ... 10 m by default),
each world (continuous-path and boundary-free: no front wall to stop at) and each skill (every
shipped version of the primitive and the scripted controller, the reference), the transfer test
runs ``--episodes`` episodes of 400 steps with ``goal_distance`` varied (``composer.variations``).
It prints each skill's arrive rate and median final distance beside the scripted controller's, and
writes ``OUT/goal_sweep.{md,json,png}``.

    .venv/bin/python benchmarks/goal_sweep.py [--skills forward-to-goal@4 forward-to-goal@scripted]
        [--worlds continuous-path boundary-free] [--goals 1 2 3 4 5 6 7 8 9 10] [--episodes 20]
        [--jobs 2] [--out benchmarks/results] [--name goal_sweep]

A skill is an export ref, a training run directory or one of a run's actor files (``variation_sweep.skill_for``),
so a run can be swept before it is exported.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch
from command_line import made_by
from matplotlib.figure import Figure
from variation_sweep import skill_for

from composer.transfer import TransferConfig, evaluate
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.export import ArtifactStore
from primitives.tables import markdown_table

REFERENCE = "forward-to-goal@scripted"


def sweep_one(job: tuple[str, str, float, int]) -> dict:
    ref, world, goal, episodes = job
    torch.set_num_threads(1)  # a torch actor of a run directory: one thread per worker process
    skill = skill_for(ref)
    config = TransferConfig((world,), episodes, 0, 400, False, 0, {"goal_distance": goal})
    row = evaluate([skill], config).rows[0]
    return {"skill": ref, "agent": row.agent, "world": world, "goal": goal, "episodes": episodes,
            "arrive_rate": row.arrive_rate, "pass_through_rate": row.pass_through_rate,
            "collision_rate": row.collision_rate, "median_final_distance": row.median_final_distance,
            "thesis_reward": row.average_reward}


def shipped_refs(primitive: str = "forward-to-goal") -> list[str]:
    versions = ArtifactStore().index().get(primitive, {})
    return [f"{primitive}@{v}" for v in sorted(versions, key=int)] + [REFERENCE]


def plot(results: list[dict], worlds: list[str], path: Path) -> None:
    fig = Figure(figsize=(6 * len(worlds), 7.5), layout="constrained")
    axes = fig.subplots(2, len(worlds), squeeze=False)
    skills = list(dict.fromkeys(r["skill"] for r in results))
    for col, world in enumerate(worlds):
        for skill in skills:
            rows = sorted((r for r in results if r["skill"] == skill and r["world"] == world), key=lambda r: r["goal"])
            goals = [r["goal"] for r in rows]
            # the reference underneath, thin; the learned skills on top with open markers, so both show
            style = ({"color": "black", "linestyle": "--", "linewidth": 1.2, "marker": ".", "zorder": 2}
                     if skill == REFERENCE else {"marker": "o", "markersize": 8, "fillstyle": "none", "zorder": 3})
            axes[0, col].plot(goals, [100 * r["arrive_rate"] for r in rows], label=skill, **style)
            axes[1, col].plot(goals, [r["median_final_distance"] for r in rows], label=skill, **style)
        farthest = max(r["median_final_distance"] for r in results if r["world"] == world)
        axes[0, col].set(title=world, xlabel="goal distance (m)", ylabel="arrive rate (%)", ylim=(-5, 105))
        axes[1, col].set(xlabel="goal distance (m)", ylabel="median final distance to goal (m)",
                         ylim=(0, max(0.25, 1.15 * farthest)))
        axes[1, col].axhline(0.2, color="grey", linewidth=0.8, linestyle=":", label="0.2 m")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="lower left", fontsize=8)
    fig.suptitle("forward-to-goal: arrive at goals 1-10 m ahead (episodes of 400 steps, guard off)")
    fig.savefig(path, dpi=110)


def table(results: list[dict], worlds: list[str]) -> str:
    goals = sorted({r["goal"] for r in results})
    skills = list(dict.fromkeys(r["skill"] for r in results))
    by = {(r["skill"], r["world"], r["goal"]): r for r in results}
    headers = ["World", "Skill", *[f"{g:g} m" for g in goals], "worst"]
    rows = []
    for world in worlds:
        for skill in skills:
            cells = [by.get((skill, world, g)) for g in goals]
            rates = [c["arrive_rate"] for c in cells if c]
            rows.append([world, skill] + [
                "-" if c is None else f"{100 * c['arrive_rate']:.0f}% / {c['median_final_distance']:.2f}" for c in cells
            ] + [f"{100 * min(rates):.0f}%" if rates else "-"])
    return markdown_table(headers, rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skills", nargs="+", help="PRIMITIVE@VERSION, RUN_DIR or RUN_DIR/evaluations/step-N.pt "
                        "(default: every shipped version + scripted)")
    parser.add_argument("--worlds", nargs="+", default=["continuous-path", "boundary-free"])
    parser.add_argument("--goals", nargs="+", type=float, default=[float(g) for g in range(1, 11)])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default="goal_sweep", help="the results' file name")
    args = parser.parse_args()
    refs = list(dict.fromkeys([*(args.skills or shipped_refs()), REFERENCE]))
    jobs = [(ref, world, goal, args.episodes) for ref in refs for world in args.worlds for goal in args.goals]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(sweep_one, jobs))
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / f"{args.name}.json", {"episodes": args.episodes, "results": results})
    text = table(results, args.worlds)
    atomic_write_text(args.out / f"{args.name}.md", (
        "# Goal sweep: forward-to-goal at goals 1-10 m ahead\n\n"
        f"Each cell: arrive rate / median final distance to the goal (m), {args.episodes} episodes of 400 steps "
        f"(seeds 0 and up), safety guard off. Made by {made_by(__file__)}.\n\n"
        f"{text}\n\n![goal sweep]({args.name}.png)\n"))
    plot(results, args.worlds, args.out / f"{args.name}.png")
    print(text)
    reference = {(r["world"], r["goal"]): r for r in results if r["skill"] == REFERENCE}
    for ref in refs:
        if ref == REFERENCE:
            continue
        mine = [r for r in results if r["skill"] == ref]
        ratio = np.mean([r["arrive_rate"] for r in mine]) / max(
            np.mean([reference[(r["world"], r["goal"])]["arrive_rate"] for r in mine]), 1e-9)
        print(f"{ref}: mean arrive rate {np.mean([r['arrive_rate'] for r in mine]):.1%}, "
              f"scripted {np.mean([reference[(r['world'], r['goal'])]['arrive_rate'] for r in mine]):.1%} "
              f"(ratio {ratio:.2f}); worst cell {min(r['arrive_rate'] for r in mine):.0%}")
    print(f"wrote {args.out / args.name}.md, .json and .png")


if __name__ == "__main__":
    main()
