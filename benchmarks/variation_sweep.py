"""Variation sweep: forward-to-goal in randomly drawn variations of the worlds, none of them the report's.

A skill is judged where it was not trained and where nobody tuned it: this draws ``--variations``
variations (``composer.variations``) from its own seed, each a world (training, continuous-path or
boundary-free) with every knob a user may turn drawn at once: the goal 1-12 m ahead, the start up to
0.8 rad off, the corridor 1.1-6 m wide or open, a front wall absent, past the goal or before it (then
no episode can arrive and the skill is to stop), wheel grip 0.45-1.5x, lidar noise up to 5 cm and
dropout up to 10% (``--ranges user``; ``--ranges beyond`` draws past every training range, ``RANGES``).
Each skill (export refs such as ``forward-to-goal@8``, run directories, and the scripted controller
as the reference) runs ``--episodes`` episodes of 400 steps in each, guard off. A ref ending in
``+SHIELD`` (``forward-to-goal@8+front-clearance``) runs its actions through that registered action
shield (``primitives.learners.shields``) at deployment only: what a shield does for an actor trained
without one.

It prints, per skill: the arrive rate over the variations where the goal can be reached (mean and
worst variation), the collision rate (mean, worst variation, and before a wall that blocks the goal),
the median final distance and the thesis reward; then every variation where some skill failed
(arrived in fewer than all episodes of a reachable one, or touched a wall). Writes
``OUT/NAME.{md,json}``.

    .venv/bin/python benchmarks/variation_sweep.py [--skills forward-to-goal@8 runs/skill/RUN ...]
        [--variations 40] [--episodes 5] [--seed 0] [--ranges user|beyond] [--jobs 2]
        [--out benchmarks/results] [--name variation_sweep]
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
from command_line import made_by
from skill_report import measure, run_skill
from tqdm import tqdm

from composer.skill import Skill, load_skill, parse_skill_ref
from envs import OBS_SIZE
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.learners.shields import build_shield
from primitives.tables import markdown_table

REFERENCE = "forward-to-goal@scripted"
WORLDS = ("training", "continuous-path", "boundary-free")


@dataclass(frozen=True)
class SweepRanges:
    """How far each knob is drawn: the lower end is fixed, the draw is uniform up to the value."""

    goal: float = 12.0
    """farthest goal (m); the nearest is 1 m"""
    grip: tuple[float, float] = (0.45, 1.5)
    """wheel grip multiplier"""
    noise: float = 0.05
    """lidar noise std (m)"""
    dropout: float = 0.1
    """lidar dropout probability"""
    half_width: tuple[float, float] = (0.55, 3.0)
    """corridor half width (m)"""


RANGES = {
    "user": SweepRanges(),
    "beyond": SweepRanges(goal=15.0, grip=(0.3, 2.0), noise=0.08, dropout=0.2, half_width=(0.45, 4.0)),
}
"""``user``: where a user is likely to turn the knobs; ``beyond``: past even ``varied-blocked-wide``'s training
ranges (goals to 15 m, grip 0.3-2x, 8 cm noise, 20% dropout, corridors 0.9-8 m)."""


def draw_variation(rng: np.random.Generator, ranges: SweepRanges = RANGES["user"]) -> tuple[str, dict]:
    """One world and its variations, drawn from ``rng`` (always the same draws, in the same order)."""
    u = rng.uniform(size=10).tolist()
    world = WORLDS[int(u[0] * len(WORLDS))]
    goal = round(1.0 + (ranges.goal - 1.0) * u[1], 2)
    low, high = ranges.grip
    variations = {"goal_distance": goal, "yaw_jitter": round(0.8 * u[2], 2),
                  "wheel_friction": round(low + (high - low) * u[3], 2),
                  "lidar_noise_std": round(ranges.noise * u[4], 3), "lidar_dropout": round(ranges.dropout * u[5], 3)}
    if u[6] < 0.8:  # a corridor (boundary-free gets one too); else open ground
        low, high = ranges.half_width
        variations.update(side_walls=True, half_width=round(low + (high - low) * u[7], 2))
    else:
        variations.update(side_walls=False)
    if u[8] < 1 / 3 or goal < 1.5:
        variations["front_wall"] = round(goal + 0.5 + 3.5 * u[9], 2)  # past the goal
    elif u[8] < 2 / 3:
        variations["front_wall"] = round(1.0 + (goal - 1.3) * u[9], 2)  # before it: the goal cannot be reached
    else:
        variations["front_wall"] = "none"
    return world, variations


def blocked(variations: dict) -> bool:
    """A front wall stands before the goal."""
    front = variations.get("front_wall")
    return isinstance(front, float) and front < variations["goal_distance"]


def skill_for(ref: str) -> Skill:
    """An export ref, a training run directory or one of a run's actor files, as a ``Skill``.

    Export refs: ``forward-to-goal@8``, ``forward-to-goal@scripted``; actor files: ``RUN/evaluations/step-N.pt``,
    ``RUN/best/actor.pt``. ``REF+SHIELD``: that skill with its actions through the action shield ``SHIELD``
    (``ShieldedPolicy``); a path that exists is a path, '+' in its name included.
    """
    base, shield = (ref, "") if Path(ref).exists() or "+" not in ref else ref.rsplit("+", 1)
    path = Path(base)
    if path.is_dir():
        skill = run_skill(base)
    elif path.suffix == ".pt" and path.is_file():
        skill = replace(run_skill(str(path.parent.parent), path), version=f"{path.parent.parent.name}/{path.stem}")
    else:
        skill = load_skill(*parse_skill_ref(base))
    if not shield:
        return skill
    return replace(skill, policy=ShieldedPolicy(skill.policy, shield), version=f"{skill.version}+{shield}")


class ShieldedPolicy:
    """``policy``'s action for one observation ``(414,)``, through the registered action shield ``shield``."""

    def __init__(self, policy, shield: str) -> None:
        self.policy, self.shield = policy, build_shield(shield, OBS_SIZE)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The shielded action ``(2,)``."""
        action = np.asarray(self.policy.act(obs), dtype=np.float32).reshape(1, -1)
        with torch.no_grad():
            return self.shield(torch.from_numpy(np.asarray(obs, np.float32)[None]), torch.from_numpy(action))[0].numpy()


def measure_one(job: tuple[str, int, str, dict, int]) -> dict:
    ref, index, world, variations, episodes = job
    row = measure(skill_for(ref), world, variations, episodes, seed=100_000 + 1000 * index)
    return {"skill": ref, "variation": index, "world": world, "variations": variations,
            "blocked": blocked(variations), "arrive_rate": row.arrive_rate,
            "pass_through_rate": row.pass_through_rate, "collision_rate": row.collision_rate,
            "final_distance": row.median_final_distance, "thesis_reward": row.average_reward}


def summary_rows(results: list[dict], skills: list[str]) -> list[list[str]]:
    rows = []
    for skill in skills:
        mine = [r for r in results if r["skill"] == skill]
        open_ = [r for r in mine if not r["blocked"]]
        walled = [r for r in mine if r["blocked"]]
        arrive = [r["arrive_rate"] for r in open_]
        collide = [r["collision_rate"] for r in mine]
        rows.append([
            skill, f"{len(open_)} + {len(walled)}",
            f"{100 * np.mean(arrive):.1f}% ({100 * min(arrive):.0f}%)" if arrive else "-",
            f"{100 * np.mean(collide):.1f}% ({100 * max(collide):.0f}%)",
            f"{100 * np.mean([r['collision_rate'] for r in walled]):.1f}%" if walled else "-",
            f"{np.median([r['final_distance'] for r in open_]):.2f}" if open_ else "-",
            f"{np.mean([r['thesis_reward'] for r in open_]):.1f}" if open_ else "-",
        ])
    return rows


def _outcome(cell: dict | None) -> str:
    if cell is None:
        return "-"
    arrive = "blocked" if cell["blocked"] else f"{100 * cell['arrive_rate']:.0f}%"
    return f"{arrive} / {100 * cell['collision_rate']:.0f}%"


def failure_rows(results: list[dict], skills: list[str]) -> list[list[str]]:
    by_variation: dict[int, dict[str, dict]] = {}
    for r in results:
        by_variation.setdefault(r["variation"], {})[r["skill"]] = r
    rows = []
    for index in sorted(by_variation):
        cells = by_variation[index]
        failed = any(c["collision_rate"] > 0 or (not c["blocked"] and c["arrive_rate"] < 1.0) for c in cells.values())
        if not failed:
            continue
        first = next(iter(cells.values()))
        described = ", ".join(f"{k}={v}" for k, v in first["variations"].items())
        rows.append([str(index), first["world"], described, *(_outcome(cells.get(s)) for s in skills)])
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--skills", nargs="+", default=["forward-to-goal@8", REFERENCE],
                        help="export refs (forward-to-goal@N, forward-to-goal@scripted) or run directories")
    parser.add_argument("--variations", type=int, default=40, help="variations drawn (default 40)")
    parser.add_argument("--episodes", type=int, default=5, help="episodes per variation and skill (default 5)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the variations' draw (default 0)")
    parser.add_argument("--ranges", choices=sorted(RANGES), default="user",
                        help="how far the knobs are drawn (default user; beyond: past the widest training ranges)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default="variation_sweep", help="the files' name: OUT/NAME.{md,json}")
    args = parser.parse_args()
    if args.variations < 1 or args.episodes < 1:
        parser.error("--variations and --episodes must be >= 1")
    skills = list(dict.fromkeys([*args.skills, REFERENCE]))
    for ref in skills:
        skill_for(ref)  # a bad ref fails here, before anything runs
    rng = np.random.default_rng(args.seed)
    drawn = [draw_variation(rng, RANGES[args.ranges]) for _ in range(args.variations)]
    jobs = [(ref, i, world, variations, args.episodes) for i, (world, variations) in enumerate(drawn) for ref in skills]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(tqdm(pool.map(measure_one, jobs), total=len(jobs), unit="measurement", file=sys.stderr))
    failures = failure_rows(results, skills)
    command = made_by(__file__)
    text = "\n".join([
        "# Forward-to-goal in randomly drawn variations of the worlds", "",
        f"{args.variations} variations drawn from seed {args.seed}, {args.episodes} episodes of 400 steps per "
        f"variation and skill, guard off. Knob ranges ({args.ranges}): {asdict(RANGES[args.ranges])}. "
        f"Made by {command}.", "",
        "Variations: reachable + blocked (a front wall before the goal). Arrive: mean over the reachable "
        "variations (worst variation). Collisions: mean over all variations (worst variation). Final distance: "
        "median over the reachable variations' medians (m). Thesis reward: equations 1-5, mean over the "
        "reachable variations.", "",
        markdown_table(["Skill", "Variations", "Arrive", "Collisions", "Collisions, blocked", "Final distance (m)",
                        "Thesis reward"], summary_rows(results, skills)), "",
        "## Where a skill failed", "",
        "Each cell: arrive rate (or blocked) / collision rate.", "",
        markdown_table(["#", "World", "Variations", *skills], failures) if failures else "None.", "",
    ])
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / f"{args.name}.json", {
        "seed": args.seed, "episodes": args.episodes, "ranges": asdict(RANGES[args.ranges]), "variations": drawn,
        "results": results})
    atomic_write_text(args.out / f"{args.name}.md", text)
    print(text)


if __name__ == "__main__":
    main()
