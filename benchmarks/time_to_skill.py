r"""Time to a working skill: wall time and env steps until a learner's actor meets the primitive's arrive rule.

For each learner (``--algos``) and seed (``--seeds``) it trains the ``tuned`` preset (``--set FIELD=VALUE``
overrides, e.g. ``num_envs=16``) and every ``--check-every`` env steps evaluates the actor as it stands in
the evaluation worlds (``--worlds``, ``--episodes`` each, guard off, as ``benchmarks/skill_report.py``
does). A run has the skill once its arrive rate is >= ``--arrive`` (95%) and its collision rate <=
``--collisions`` (2%) in every one of them; the run stops there, or at its ``total_steps``. The clock stops
during the checks, so the wall time is training only (the checks' own time is printed beside it).

    .venv/bin/python benchmarks/time_to_skill.py [--algos td3 ddpg ppo] [--seeds 0 1 2] \
        [--set num_envs=16] [--check-every 10000] [--episodes 20] [--out benchmarks/results]

Prints one row per run and, per learner, the median and range over seeds; writes
``OUT/time_to_skill.json`` and ``OUT/time_to_skill.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from composer.skill import Skill
from composer.transfer import TransferConfig, evaluate
from primitives import get_spec
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.export.manifest import goal_feature_kind
from primitives.learners.catalog import learner
from primitives.tables import markdown_table

WORLDS = ("training", "continuous-path", "boundary-free")


class SkillReached(KeyboardInterrupt):
    """Raised from the training callback to stop a run that has the skill (a trainer stops on Ctrl-C)."""


class ActorPolicy:
    """A trainer's actor as it stands, behind the composer's ``Policy`` protocol."""

    def __init__(self, actor: torch.nn.Module) -> None:
        self.actor = actor

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions ``(2,)`` for one observation ``(414,)``."""
        with torch.no_grad():
            return self.actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1))[0].numpy()


def current_actor(trainer) -> torch.nn.Module:
    if hasattr(trainer, "algorithm"):
        return trainer.algorithm.actor
    from primitives.learners.ppo.model import to_actor

    return to_actor(trainer.runner.alg.get_policy())


def check(trainer, algo: str, worlds: tuple[str, ...], episodes: int) -> dict[str, dict[str, float]]:
    spec = get_spec("forward-to-goal")
    config = json.loads(trainer.layout.config.read_text())
    actor = current_actor(trainer)
    was_training = actor.training
    actor.eval()
    skill = Skill("forward-to-goal", f"{algo}@{trainer.step}", ActorPolicy(actor), algo.upper(), spec.initiation,
                  spec.success, goal_feature=goal_feature_kind(spec, config))
    rows = evaluate([skill], TransferConfig(worlds, episodes, 0, 400, False, 0, {})).rows
    actor.train(was_training)
    return {row.world: {"arrive_rate": row.arrive_rate, "collision_rate": row.collision_rate} for row in rows}


def time_one(algo: str, seed: int, overrides: dict, args: argparse.Namespace) -> dict:
    spec = learner(algo)
    config = spec.resolve("forward-to-goal", "tuned", seed=seed, **overrides)
    run_dir = Path(tempfile.mkdtemp(prefix=f"skill-{algo}-{seed}-"))
    shutil.rmtree(run_dir)
    trainer = spec.trainer_type().create(config, run_dir, **spec.options((os.cpu_count() or 1) >= 2))
    trainer.trace_evaluations = False
    clock = {"start": time.perf_counter(), "paused": 0.0, "next": args.check_every, "checks": []}
    result = {"algo": algo, "seed": seed, "overrides": overrides, "reached": False}

    def callback(t) -> None:
        if t.step < clock["next"]:
            return
        clock["next"] = (t.step // args.check_every + 1) * args.check_every
        paused = time.perf_counter()
        measured = check(t, algo, tuple(args.worlds), args.episodes)
        clock["paused"] += time.perf_counter() - paused
        wall = paused - clock["start"] - (clock["paused"] - (time.perf_counter() - paused))
        clock["checks"].append({"step": t.step, "wall_s": wall, "worlds": measured})
        print(f"  {algo} seed {seed} step {t.step}: " + ", ".join(  # __stdout__: PPO's iterations redirect stdout
            f"{w} {m['arrive_rate']:.0%}/{m['collision_rate']:.0%}" for w, m in measured.items()),
            file=sys.__stdout__, flush=True)
        if all(m["arrive_rate"] >= args.arrive and m["collision_rate"] <= args.collisions for m in measured.values()):
            result.update(reached=True, steps=t.step, wall_s=wall)
            raise SkillReached

    try:
        trainer.run(progress=False, callback=callback)
    except SkillReached:
        pass
    finally:
        shutil.rmtree(run_dir, ignore_errors=True)
    result.update(checks=clock["checks"], check_s=clock["paused"],
                  total_wall_s=time.perf_counter() - clock["start"] - clock["paused"])
    return result


def summary(results: list[dict]) -> str:
    rows = []
    for r in results:
        reached = f"{r['steps']:,} steps, {r['wall_s'] / 60:.1f} min" if r["reached"] else "not reached"
        rows.append([r["algo"], str(r["seed"]), reached, f"{r['total_wall_s'] / 60:.1f}", f"{r['check_s'] / 60:.1f}"])
    table = markdown_table(["learner", "seed", "skill at", "training min", "checks min"], rows)
    lines = [table, ""]
    for algo in dict.fromkeys(r["algo"] for r in results):
        runs = [r for r in results if r["algo"] == algo]
        done = [r for r in runs if r["reached"]]
        if not done:
            lines.append(f"- {algo}: no seed reached the skill ({len(runs)} run(s))")
            continue
        minutes = [r["wall_s"] / 60 for r in done]
        steps = [r["steps"] for r in done]
        lines.append(f"- {algo}: {len(done)} of {len(runs)} seeds; median {statistics.median(minutes):.1f} min "
                     f"(range {min(minutes):.1f}-{max(minutes):.1f}), median {statistics.median(steps):,.0f} env steps")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algos", nargs="+", default=["td3", "ddpg", "ppo"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--set", nargs="*", default=[], metavar="FIELD=VALUE",
                        help="overrides of every learner's tuned config (a field a learner lacks is left out for it)")
    parser.add_argument("--worlds", nargs="+", default=list(WORLDS))
    parser.add_argument("--episodes", type=int, default=20, help="episodes per world and check")
    parser.add_argument("--check-every", type=int, default=10_000, help="env steps between checks")
    parser.add_argument("--arrive", type=float, default=0.95)
    parser.add_argument("--collisions", type=float, default=0.02)
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args()
    torch.set_num_threads(1)
    results = []
    for algo in args.algos:
        kind = learner(algo).config_type()
        pairs = [pair.partition("=")[::2] for pair in args.set]
        overrides = {name: kind.parse_value(name, text) for name, text in pairs if name in kind.field_types()}
        for seed in args.seeds:
            results.append(time_one(algo, seed, overrides, args))
    text = summary(results)
    print(text)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "time_to_skill.json", {"args": vars(args), "results": results})
    command = "    .venv/bin/python benchmarks/time_to_skill.py " + " ".join(
        [f"--algos {' '.join(args.algos)}", f"--seeds {' '.join(map(str, args.seeds))}"]
        + ([f"--set {' '.join(args.set)}"] if args.set else []) + [f"--check-every {args.check_every}",
                                                                    f"--episodes {args.episodes}"])
    atomic_write_text(out / "time_to_skill.md", f"# Time to a working forward-to-goal\n\n{command}\n\n"
                      f"Skill: arrive >= {args.arrive:.0%} and collisions <= {args.collisions:.0%} in "
                      f"{', '.join(args.worlds)} ({args.episodes} episodes each).\n\n{text}\n")


if __name__ == "__main__":
    main()
