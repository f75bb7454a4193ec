r"""Monolithic baselines: one TD3 policy per compound task, trained on the whole task, as composition's rival.

The policy is forward-to-goal's tuned TD3 (``ArriveObjective``, the ``goal-bearing`` encoder, 16 cars,
half an update per env step) with the task's final goal as its goal and the task's arena as its world
(``World.goal_point``; registered as ``task-NAME``, tagged ``"task"``). It has no scripted warm-up and
no prior data: a scripted controller for the whole task would be the composition itself. Its budget is
the same total env steps as the primitives the task uses: the sum of each shipped version's training
run (``source_run.total_steps``). It succeeds by the arrive rule on the final goal.

    .venv/bin/python benchmarks/monolithic.py TASK [--seed 0] [--steps N] [--out runs/monolithic/TASK-s0]

Run again on an interrupted run's ``--out`` to resume it exactly where it stopped.

Then ``benchmarks/compound_tasks.py`` evaluates every ``runs/monolithic/*`` beside the composed tasks.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

import primitives
from composer import load_task
from composer.task import Task
from envs import World
from envs.worlds import register_world
from primitives import get_spec
from primitives.export import ArtifactStore
from primitives.forward_to_goal.presets import TUNED_SETUP, TUNED_TD3
from primitives.learners.actor_file import load_actor
from primitives.learners.catalog import learner
from primitives.learners.config import RunConfig
from primitives.learners.evaluation import evaluate
from primitives.runs.layout import RunLayout
from primitives.runs.status import read_status

SEED_BASE = 0


def task_world(task: Task) -> World:
    """The task's arena with its final goal as the goal (the last step's ``point``), registered by name."""
    last = task.steps[-1].goal
    if last.kind != "point":
        raise ValueError(f"task {task.name!r} ends with a {last.kind} goal; a monolithic policy needs a final point")
    world = replace(task.world, name=f"task-{task.name}", goal_point=last.point, tags=("task",),
                    description=f"{task.name}'s arena with its final goal {last.point}")
    register_world(world)
    return world


def budget(task: Task) -> int:
    """Env steps of the shipped versions' training runs of the primitives ``task`` uses, summed."""
    store = ArtifactStore()
    total = 0
    for name in dict.fromkeys(s.primitive for s in task.steps):
        _, version = store.resolve(name)
        total += int(store.manifest(f"{name}@{version}")["source_run"]["total_steps"])
    return total


def train(name: str, seed: int, steps: int | None, out: Path) -> Path:
    """Train the monolithic policy of task ``name`` into ``out``; returns it."""
    task = load_task(name)
    world = task_world(task)
    steps = budget(task) if steps is None else steps
    hp = TUNED_TD3.replace(seed=seed, total_steps=steps, warmup="random", prior_fraction=0.0, prior_bc_weight=0.0,
                           num_envs=16, updates_per_step=0.5, eval_every=10_000, eval_episodes=10)
    config = RunConfig("forward-to-goal", "td3", "tuned", world.name, task.max_steps, hp, dict(TUNED_SETUP.env_kwargs))
    algorithm = learner("td3")
    if (out / "status.json").exists() and read_status(RunLayout(out))["state"] == "interrupted":
        algorithm.trainer_type().resume(out, **algorithm.options(True)).run(progress=False)
        return out
    out.mkdir(parents=True, exist_ok=True)
    (out / "monolithic.json").write_text(json.dumps({"task": name, "world": world.name, "budget": steps}))
    trainer = algorithm.trainer_type().create(config, out, **algorithm.options(True))
    trainer.run(progress=False)
    return out


def evaluate_monolithic(name: str, run_dir: Path, episodes: int) -> dict:
    """The compound-task row of a monolithic run: its best actor, ``episodes`` seeded episodes of the task."""
    torch.set_num_threads(1)
    task = load_task(name)
    world = task_world(task)
    config = json.loads((run_dir / "config.json").read_text())
    env = get_spec("forward-to-goal").make(world.name, max_episode_steps=task.max_steps,
                                           **config.get("env_kwargs", {}))
    try:
        result = evaluate(load_actor(run_dir / "best" / "actor.pt"), env, [SEED_BASE + k for k in range(episodes)], 0)
    finally:
        env.close()
    return {"task": name, "agent": f"monolithic ({run_dir.name})", "skills": [f"TD3 {config['total_steps']} steps"],
            "episodes": episodes, "success_rate": result.success_rate, "collision_rate": result.collision_rate,
            "mean_steps": float(np.mean(result.episode_lengths)), "mean_reward": result.mean_reward}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("task")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=None, help="env steps (default: the primitives' budget)")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    out = args.out or Path("runs/monolithic") / f"{args.task}-s{args.seed}"
    print(f"monolithic TD3 on {args.task} into {train(args.task, args.seed, args.steps, out)}")
    return 0


if __name__ == "__main__":
    assert primitives  # registers every primitive
    raise SystemExit(main())
