r"""The forward-to-goal skill, judged as a skill: every seed of a preset in every world, and at held-out variations.

For each group of finished runs (``--group NAME=GLOB``, e.g. ``tuned=runs/skill/td3-tuned-s[0-9]``) it
evaluates every run's best actor (``best/actor.pt``) in the four worlds (50 episodes of 400 steps,
guard off) and in held-out variations of them (``HELD_OUT``: corridors, walls, grip and sensor noise
outside the training distribution), beside the scripted controller. It reports, per seed and as
worst and mean over seeds: arrive rate, collision rate, goals reached (dynamic goal) and the
thesis's reward (equations 1-5); per run: env steps and wall-clock minutes (from the run
directory's timestamps). The first group is the shipped preset, the others are its ablations;
``--full N`` measures the first N groups in full (``--episodes`` per world and the held-out cases), the
rest in the four worlds and before a wall that blocks the goal only (``--side-episodes``).

    .venv/bin/python benchmarks/skill_report.py --group tuned='runs/skill/td3-tuned-s[0-9]' \\
        [--group no-scripted-warmup='runs/skill/td3-random-warmup-s[0-9]' ...] [--episodes 50]
        [--side-episodes 20] [--full 1] [--jobs 2] [--out benchmarks/results] [--name forward_to_goal_skill]

Writes ``OUT/NAME.json`` (every figure) and ``OUT/NAME.md`` (the tables) and prints the tables.
"""

from __future__ import annotations

import argparse
import glob
import hashlib
import inspect
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch
from command_line import made_by

from composer.skill import Skill, scripted_skill
from composer.transfer import TransferConfig, evaluate
from primitives import get_spec
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.export.manifest import goal_feature_kind
from primitives.learners.actor_file import load_actor
from primitives.runs.evaluation_trace import EvaluationTrace
from primitives.runs.layout import RunLayout
from primitives.runs.metrics import read_metrics
from primitives.runs.status import is_finished, read_status
from primitives.tables import markdown_table

WORLDS = ("training", "dynamic-goal", "boundary-free", "continuous-path")
THESIS_TABLE_5 = {"dynamic-goal": 241.38, "boundary-free": 238.72, "continuous-path": 238.60}
"""The thesis's TD3 average rewards in its unseen worlds (table 5)."""
HELD_OUT = {
    "goal 10 m, no front wall": ("continuous-path", {"goal_distance": 10.0}),
    "goal 1 m, wall 0.5 m past it": ("training", {"goal_distance": 1.0, "front_wall": 1.5}),
    "narrow corridor (1.1 m)": ("continuous-path", {"half_width": 0.55, "goal_distance": [2.0, 8.0]}),
    "wide corridor (6 m)": ("continuous-path", {"half_width": 3.0, "goal_distance": [2.0, 8.0]}),
    "low grip (0.45x)": ("boundary-free", {"wheel_friction": 0.45, "goal_distance": [2.0, 8.0]}),
    "noisy lidar (5 cm, 10% dropout)": ("continuous-path", {"lidar_noise_std": 0.05, "lidar_dropout": 0.1,
                                                             "goal_distance": [2.0, 8.0]}),
    "goal 12 m, no front wall": ("continuous-path", {"goal_distance": 12.0}),
    "wall 3 m ahead, goal 6 m behind it": ("continuous-path", {"goal_distance": 6.0, "front_wall": 3.0}),
    "wall 1.5 m ahead, goal 4 m behind it": ("continuous-path", {"goal_distance": 4.0, "front_wall": 1.5}),
    "start heading up to 0.8 rad off": ("continuous-path", {"yaw_jitter": 0.8}),
    "rolling start (0.6 m/s), goal 1-3 m, no walls": (
        "boundary-free", {"start_speed": 0.6, "goal_distance": [1.0, 3.0]}),
    "1.4 m corridor, start up to 0.6 rad off, wall 1 m ahead, goal 0.4 m behind it": (
        "continuous-path", {"half_width": 0.7, "yaw_jitter": 0.6, "front_wall": 1.0, "goal_distance": 1.4}),
    "wall 1.5 m ahead, goal 4 m behind it, 10% lidar dropout": (
        "continuous-path", {"goal_distance": 4.0, "front_wall": 1.5, "lidar_dropout": 0.1}),
}
"""Worlds outside the training distribution (``envs.world_distribution.VARIED``), and a goal behind a wall:
there no episode can arrive, and the skill is not to crash (its collision rate is the measure)."""
EVERY_GROUP = (*WORLDS, "wall 3 m ahead, goal 6 m behind it")
"""What every group is measured in, the ablations too: the four worlds and the wall before the goal."""


class TorchPolicy:
    """A run's best actor (or ``actor_path``) behind the composer's ``Policy`` protocol (no export needed)."""

    def __init__(self, run_dir: Path, actor_path: Path | None = None) -> None:
        self.actor = load_actor(actor_path or RunLayout(run_dir).best_actor).eval()

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions ``(2,)`` for one observation ``(414,)``."""
        with torch.no_grad():
            return self.actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1))[0].numpy()


def run_skill(run_dir: str | None, actor_path: Path | None = None) -> Skill:
    spec = get_spec("forward-to-goal")
    if run_dir is None:
        return scripted_skill()
    name = Path(run_dir).name
    config = json.loads((Path(run_dir) / "config.json").read_text())
    return Skill("forward-to-goal", name, TorchPolicy(Path(run_dir), actor_path), str(config["algo"]).upper(),
                 spec.initiation, spec.success, goal_feature=goal_feature_kind(spec, config))


def measure(skill: Skill, world: str, variations: dict, episodes: int, seed: int = 0):
    """``skill``'s transfer row in ``world`` with ``variations``: ``episodes`` of 400 steps, guard off, one thread.

    Episode k is reset with seed ``seed`` + k.
    """
    torch.set_num_threads(1)
    return evaluate([skill], TransferConfig((world,), episodes, seed, 400, False, 0, variations)).rows[0]


def evaluate_one(job: tuple[str | None, str, str, dict, int]) -> dict:
    run_dir, label, world, variations, episodes = job
    row = measure(run_skill(run_dir), world, variations, episodes)
    return {"run": run_dir or "scripted", "case": label, "world": world, "variations": variations,
            "arrive_rate": row.arrive_rate, "pass_through_rate": row.pass_through_rate,
            "collision_rate": row.collision_rate, "goals_reached": row.mean_goals_reached,
            "final_distance": row.median_final_distance, "thesis_reward": row.average_reward,
            "steps_to_arrive": row.mean_steps_to_arrive}


def run_cost(run_dir: Path) -> dict:
    layout = RunLayout(run_dir)
    config = json.loads(layout.config.read_text())
    status = read_status(layout)
    seconds = layout.status.stat().st_mtime - layout.config.stat().st_mtime
    best = json.loads(layout.best_evaluation.read_text()) if layout.best_evaluation.is_file() else status.get("best")
    return {"env_steps": int(config["total_steps"]), "minutes": seconds / 60.0, "state": status["state"],
            "seed": int(config["seed"]), "actor": actor_label(best or {})}


def actor_label(best: dict) -> str:
    """Which evaluated actor a run kept: the best one's step, or the span of those it averaged."""
    steps = best.get("averaged_steps")
    return f"mean of {steps[0]}-{steps[-1]}" if steps else str(best.get("step"))


def finished_runs(pattern: str) -> list[Path]:
    return [Path(path) for path in sorted(glob.glob(pattern)) if is_finished(RunLayout(path))]


def blocked_episodes(run: Path, seeds: list[int]) -> np.ndarray:
    """Whether each of a run's evaluation episodes (reset ``seeds``) has a wall between the start and the goal."""
    config = json.loads((run / "config.json").read_text())
    env = get_spec(config["primitive"]).make(config["world"], **config["env_kwargs"])
    try:
        layouts = []
        for seed in seeds:
            env.reset(seed=int(seed))
            layouts.append(env.unwrapped.layout)
    finally:
        env.close()
    return np.array([layout is not None and layout.blocked for layout in layouts])


def reachable_arrive_rates(run: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per training evaluation: its step, and two shares (NaN where there are no such episodes).

    The share of its episodes with a reachable goal that arrived, and of the blocked ones that ended without a
    collision.
    """
    traces = sorted(RunLayout(run).evaluations.glob("step-*.npz"))  # zero-padded: in step order
    if not traces:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    metas = [EvaluationTrace.load(path) for path in traces]
    blocked = blocked_episodes(run, metas[0].seeds)
    steps, arrive, held = [], [], []
    for trace in metas:
        outcomes = np.array(trace.outcomes)
        steps.append(trace.step)
        arrive.append(np.mean(outcomes[~blocked] == "arrived") if (~blocked).any() else np.nan)
        held.append(np.mean(outcomes[blocked] != "collided") if blocked.any() else np.nan)
    return np.array(steps), np.array(arrive), np.array(held)


def learning_rows(name: str, runs: list[Path]) -> list[list[str]]:
    """One row per run from its own training evaluations (10 episodes of its training distribution).

    Arrive rates count the episodes whose goal can be reached; in the blocked ones (a wall before the goal)
    the skill is to stop before the wall, and the last column counts those that did not collide.
    """
    rows = []
    for run in runs:
        ev = read_metrics(run / "metrics")["evaluations"]
        steps, arrive, held = reachable_arrive_rates(run)
        if not len(steps):
            continue
        collide = dict(zip(ev["step"].astype(int), ev["collision_rate"], strict=True))
        good = [i for i, step in enumerate(steps) if arrive[i] >= 0.9 and collide.get(int(step), 1.0) == 0.0]
        rows.append([name, run.name, f"{int(steps[-1])}", f"{100 * np.nanmax(arrive):.0f}%",
                     f"{100 * np.nanmean(arrive[-4:]):.0f}%", f"{int(steps[good[0]])}" if good else "never",
                     "-" if np.isnan(held).all() else f"{100 * np.nanmean(held[-4:]):.0f}%"])
    return rows


def progression(groups: dict[str, list[Path]]) -> str:
    """The learning table of every run in ``groups`` (variants of the recipe, in the order given)."""
    rows = [row for name, runs in groups.items() for row in learning_rows(name, runs)]
    headers = ["Variant", "Run", "Steps", "Best arrive rate (reachable goals)", "Mean of last 4 evaluations",
               "First evaluation with >= 90% arrived, no collision", "Blocked goals without a collision (last 4)"]
    return markdown_table(headers, rows)


def cases() -> dict[str, tuple[str, dict]]:
    return {**{w: (w, {}) for w in WORLDS}, **HELD_OUT}


def gather(groups: dict[str, list[Path]], episodes: int, side_episodes: int, jobs: int,
           cache: Path | None = None, full: int = 1) -> list[dict]:
    """Every (run, case) result; the groups after the first ``full`` (ablations) only in ``EVERY_GROUP``.

    The first ``full`` groups and the scripted controller get ``episodes`` per world, held-out cases
    and ablations ``side_episodes``. With ``cache`` (a JSON file), results of the same run, case and
    episode count are read from it instead of run again, and new ones are added to it.
    """
    measured = {*list(groups)[:full], "scripted"}

    def count(name: str, label: str) -> int:
        return episodes if (label in WORLDS and name in measured) else side_episodes

    work = [(None, label, world, var, count("scripted", label)) for label, (world, var) in cases().items()]
    for name, runs in groups.items():
        for run in runs:
            for label, (world, var) in cases().items():
                if label in EVERY_GROUP or name in measured:
                    work.append((str(run), label, world, var, count(name, label)))
    stored = _current(json.loads(cache.read_text())) if cache is not None and cache.is_file() else {}
    todo = [job for job in work if _cache_key(job) not in stored]
    with ProcessPoolExecutor(jobs) as pool:
        for job, result in zip(todo, pool.map(evaluate_one, todo), strict=True):
            stored[_cache_key(job)] = result
            if cache is not None:
                atomic_write_json(cache, stored)
    return [stored[_cache_key(job)] for job in work]


def _cache_key(job: tuple) -> str:
    run_dir, label, world, variations, episodes = job
    return json.dumps([run_dir or "scripted", label, world, variations, episodes, _fingerprint(run_dir)],
                      sort_keys=True)


def _fingerprint(run_dir: str | None) -> str | None:
    """Its best actor's hash (None once the run is gone), or the scripted controller's source's.

    A retrained or reselected run is new (its actor changed), and so is a changed scripted controller.
    """
    if not run_dir:
        return _scripted_fingerprint()
    actor = RunLayout(Path(run_dir)).best_actor
    return hashlib.sha256(actor.read_bytes()).hexdigest()[:16] if actor.is_file() else None


def _current(stored: dict) -> dict:
    """The cached results whose run still exists with the same actor (and the current controller's)."""
    fingerprints: dict[str, str | None] = {}
    kept = {}
    for key, result in stored.items():
        run, *_, when = json.loads(key)
        run_dir = None if run == "scripted" else run
        if run not in fingerprints:
            fingerprints[run] = _fingerprint(run_dir)
        if fingerprints[run] == when:
            kept[key] = result
    return kept


def _scripted_fingerprint() -> str:
    source = inspect.getsource(get_spec("forward-to-goal").baseline)
    return hashlib.sha256(source.encode()).hexdigest()[:16]


def _cell(rows: list[dict], dynamic: bool) -> str:
    if not rows:
        return "-"
    arrive = [r["goals_reached"] if dynamic else 100 * r["arrive_rate"] for r in rows]
    crash = [100 * r["collision_rate"] for r in rows]
    reward = [r["thesis_reward"] for r in rows]
    unit = "" if dynamic else "%"
    if len(rows) == 1:
        return f"{arrive[0]:.1f}{unit} / {crash[0]:.0f}% / {reward[0]:.1f}"
    worst = min(range(len(rows)), key=lambda i: (arrive[i], -crash[i]))
    return (f"{np.mean(arrive):.1f}{unit} (worst {arrive[worst]:.1f}{unit}) / {np.mean(crash):.0f}% "
            f"(worst {max(crash):.0f}%) / {np.mean(reward):.1f} (worst {min(reward):.1f})")


def tables(results: list[dict], groups: dict[str, list[Path]], costs: dict[str, dict], full: int = 1) -> str:
    by_run: dict[str, list[dict]] = {}
    for r in results:
        by_run.setdefault(r["run"], []).append(r)
    lines = []
    headers = ["World", "Scripted controller", *[f"{name} ({len(runs)} seeds)" for name, runs in groups.items()],
               "Thesis TD3 (table 5)"]
    rows = []
    for label in cases():
        if label not in WORLDS and label not in {r["case"] for r in results if r["run"] != "scripted"}:
            continue
        dynamic = label == "dynamic-goal"
        row = [label, _cell([r for r in by_run["scripted"] if r["case"] == label], dynamic)]
        for i, runs in enumerate(groups.values()):
            measured = label in EVERY_GROUP or i < full  # a run in two groups: its held-out rows only in the full one
            row.append(_cell([r for run in runs for r in by_run.get(str(run), []) if r["case"] == label], dynamic)
                       if measured else "-")
        row.append(f"{THESIS_TABLE_5[label]:.2f}" if label in THESIS_TABLE_5 else "-")
        rows.append(row)
    lines += ["## Every world, every seed", "",
              "Each cell: arrive rate (dynamic goal: goals reached per episode) / collision rate / thesis reward "
              "(equations 1-5), mean over seeds with the worst seed in brackets.", "",
              markdown_table(headers, rows), ""]

    for name in list(groups)[:full]:
        seed_rows = []
        for run in groups[name]:
            cost = costs[str(run)]
            cells = [_cell([r for r in by_run[str(run)] if r["case"] == label], label == "dynamic-goal")
                     for label in cases() if any(r["case"] == label for r in by_run[str(run)])]
            seed_rows.append([run.name, str(cost["env_steps"]), f"{cost['minutes']:.1f}", cost["actor"],
                              *cells])
        labels = [label for label in cases() if any(r["case"] == label for r in by_run[str(groups[name][0])])]
        lines += [f"## {name}: each seed", "",
                  markdown_table(["Run", "Env steps", "Minutes", "Actor (step)", *labels], seed_rows), ""]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", action="append", required=True, metavar="NAME=GLOB",
                        help="a group of runs; the glob is what follows the last '=', so a name may hold one")
    parser.add_argument("--variant", action="append", default=[], metavar="NAME=GLOB",
                        help="runs shown only by their training evaluations (earlier versions of the recipe)")
    parser.add_argument("--episodes", type=int, default=50, help="episodes per world, the --full groups and scripted")
    parser.add_argument("--side-episodes", type=int, default=20, help="episodes per held-out case and ablation")
    parser.add_argument("--full", type=int, default=1, help="groups measured in full: the first N (default 1)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default="forward_to_goal_skill", help="the files' name: OUT/NAME.{md,json}")
    parser.add_argument("--cache", type=Path, default=Path("runs/skill_report_cache.json"),
                        help="results already computed, reused and extended (default runs/skill_report_cache.json)")
    args = parser.parse_args()
    groups: dict[str, list[Path]] = {}
    for entry in args.group:
        name, sep, pattern = entry.rpartition("=")
        if not sep:
            raise SystemExit(f"--group expects NAME=GLOB, got {entry!r}")
        groups[name] = finished_runs(pattern)
        if not groups[name]:
            raise SystemExit(f"group {name!r}: no finished run matches {pattern!r}")
        print(f"group {name!r}: {', '.join(str(r) for r in groups[name])}", flush=True)
    costs = {str(run): run_cost(run) for runs in groups.values() for run in runs}
    results = gather(groups, args.episodes, args.side_episodes, args.jobs, args.cache, args.full)
    variants = {name: sorted(Path(p) for p in glob.glob(pattern))
                for name, _, pattern in (v.rpartition("=") for v in args.variant)}
    text = (tables(results, groups, costs, args.full) + "\n## Learning, run by run (training evaluations)\n\n"
            + progression({**groups, **variants}) + "\n")
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(args.out / f"{args.name}.json", {
        "episodes": args.episodes, "side_episodes": args.side_episodes,
        "groups": {k: [str(r) for r in v] for k, v in groups.items()},
        "costs": costs, "held_out": {k: {"world": w, "variations": v} for k, (w, v) in HELD_OUT.items()},
        "results": results})
    atomic_write_text(args.out / f"{args.name}.md", (
        "# Forward-to-goal as a skill: arrive and stop, every world, every seed\n\n"
        f"{args.episodes} episodes of 400 steps per world and run for the first {args.full} group(s) and the scripted "
        f"controller, {args.side_episodes} per held-out case and per world for the other groups; seeds 0 and up, "
        f"safety guard off. Made by {made_by(__file__)}.\n\n" + text))
    print(text)


if __name__ == "__main__":
    main()
