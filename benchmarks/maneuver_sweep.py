r"""Command sweep: each maneuver's success, steps and finish error against its commanded goal.

``benchmarks/maneuver_report.py`` draws the command across the whole range; this fixes it. For each
maneuver primitive (``--primitives``), each command value on a grid over its spec's goal range (turn:
30 to 120 degrees by 15; reverse: 0.5 to 3 m by 0.25; stop: 0.4 to 1.5 m by 0.1) and each agent (the
shipped export and the scripted controller), it runs ``--episodes`` seeded episodes (seeds 20000 + k)
in the primitive's training distribution with the command held at that value: walls, grip, lidar
noise, start pose and speed still vary. A turn's side is still a coin; the learned turn is
mirror-symmetric, so left and right are one measurement. An episode succeeds by the primitive's own
finish rule, as ``maneuver_report.py`` and training count it.

    .venv/bin/python benchmarks/maneuver_sweep.py [--primitives turn reverse stop] [--episodes 20] \
        [--workers 2] [--out benchmarks/results]

Writes ``OUT/maneuver_sweep.{md,json,png}``.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from multiprocessing import Pool
from pathlib import Path

import numpy as np
import torch
from matplotlib.figure import Figure

import primitives
from composer.skill import load_skill
from envs.world_distribution import resolve_world
from primitives import get_spec
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.learners.evaluation import evaluate
from primitives.tables import markdown_table

SEED_BASE = 20_000
STEP = {"turn": 15.0, "reverse": 0.25, "stop": 0.1}
"""grid spacing of the command, in the goal parameter's unit"""
SCRIPTED = "scripted"


class PolicyActor:
    """A skill's policy (ONNX or scripted) behind the learners' actor call (``actor(obs (1, 414)) -> (1, 2)``)."""

    def __init__(self, primitive: str, version: str) -> None:
        skill = load_skill(primitive, None if version == "shipped" else version)
        self.ref = skill.ref
        self.policy = skill.policy

    def __call__(self, obs: torch.Tensor) -> torch.Tensor:
        """Actions ``(batch, 2)`` for observations ``(batch, 414)``."""
        return torch.as_tensor(np.asarray(self.policy.act(obs.numpy()), dtype=np.float32).reshape(-1, 2))


def commands(primitive: str) -> list[float]:
    """The grid of goal values (the task file's unit) over the spec's range, ends included."""
    goal = get_spec(primitive).goal
    return [float(v) for v in np.round(np.arange(goal.low, goal.high + 1e-9, STEP[primitive]), 6)]


def sweep_one(job: tuple[str, str, float, int]) -> dict:
    """One cell: ``(primitive, "shipped" or "scripted", goal value, episodes)``."""
    primitive, agent, value, episodes = job
    torch.set_num_threads(1)
    spec = get_spec(primitive)
    command = abs(spec.goal.parse(value))
    world = replace(resolve_world(spec.train_world), command=(command, command),
                    name=f"{spec.train_world}-at-{value:g}")
    actor = PolicyActor(primitive, agent)
    env = spec.make(world)
    try:
        result = evaluate(actor, env, [SEED_BASE + k for k in range(episodes)], 0)
    finally:
        env.close()
    return {"primitive": primitive, "agent": actor.ref, "goal": value, "unit": spec.goal.unit, "episodes": episodes,
            "success_rate": result.success_rate, "collision_rate": result.collision_rate,
            "mean_steps": float(np.mean(result.episode_lengths)), "mean_final_error": result.mean_final_distance}


def plot(results: list[dict], names: list[str], path: Path) -> None:
    """Success (top) and mean steps (bottom) against the command, one column per primitive."""
    fig = Figure(figsize=(5.5 * len(names), 7), layout="constrained")
    axes = fig.subplots(2, len(names), squeeze=False)
    for col, name in enumerate(names):
        spec = get_spec(name)
        mine = [r for r in results if r["primitive"] == name]
        for agent in dict.fromkeys(r["agent"] for r in mine):
            rows = sorted((r for r in mine if r["agent"] == agent), key=lambda r: r["goal"])
            scripted = {"color": "black", "linestyle": "--", "linewidth": 1.2, "marker": ".", "zorder": 2}
            learned = {"marker": "o", "markersize": 7, "fillstyle": "none", "zorder": 3}
            style = scripted if agent.endswith(SCRIPTED) else learned
            goals = [r["goal"] for r in rows]
            axes[0, col].plot(goals, [100 * r["success_rate"] for r in rows], label=agent, **style)
            axes[1, col].plot(goals, [r["mean_steps"] for r in rows], label=agent, **style)
        label = f"{spec.goal.key} ({spec.goal.unit})"
        axes[0, col].set(title=name, xlabel=label, ylabel="success by the finish rule (%)", ylim=(-5, 105))
        axes[0, col].axhline(95, color="grey", linewidth=0.8, linestyle=":")
        axes[1, col].set(xlabel=label, ylabel="mean steps to finish (10 per second)")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
        axes[0, col].legend(loc="lower left", fontsize=8)
    fig.suptitle("maneuvers against their commanded goal (training distribution, command held fixed)")
    fig.savefig(path, dpi=110)


def render(results: list[dict], names: list[str], episodes: int) -> str:
    lines = ["# Maneuver command sweep", "",
             f"`.venv/bin/python benchmarks/maneuver_sweep.py --episodes {episodes}`: {episodes} episodes per cell "
             "(seeds 20000 + k), each primitive's training distribution with the command held at the column's "
             "value; success / collisions / mean steps.", ""]
    for name in names:
        mine = [r for r in results if r["primitive"] == name]
        goals = sorted({r["goal"] for r in mine})
        unit = mine[0]["unit"]
        rows = []
        for agent in dict.fromkeys(r["agent"] for r in mine):
            cells = {r["goal"]: r for r in mine if r["agent"] == agent}
            rows.append([agent, *(f"{cells[g]['success_rate']:.0%} / {cells[g]['collision_rate']:.0%} / "
                                  f"{cells[g]['mean_steps']:.0f}" for g in goals),
                         f"{min(c['success_rate'] for c in cells.values()):.0%}"])
        lines += [f"## {name}", "", markdown_table(["agent", *(f"{g:g} {unit}" for g in goals), "worst"], rows), ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--primitives", nargs="+", default=["turn", "reverse", "stop"])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args(argv)
    for name in args.primitives:
        if get_spec(name).goal is None:
            parser.error(f"{name} has no commanded goal to sweep")
    jobs = [(p, agent, g, args.episodes) for p in args.primitives for agent in ("shipped", SCRIPTED)
            for g in commands(p)]
    print(f"{len(jobs)} cells of {args.episodes} episodes on {args.workers} workers", file=sys.stderr)
    with Pool(args.workers) as pool:
        results = pool.map(sweep_one, jobs)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / "maneuver_sweep.json", {"episodes": args.episodes, "results": results})
    atomic_write_text(args.out / "maneuver_sweep.md", render(results, args.primitives, args.episodes))
    plot(results, args.primitives, args.out / "maneuver_sweep.png")
    print(render(results, args.primitives, args.episodes))
    return 0


if __name__ == "__main__":
    assert primitives  # registers every primitive
    raise SystemExit(main())
