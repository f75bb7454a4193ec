r"""How much a seed's thesis reward moves from one set of 50 episodes to the next, beside table 5.

The skill report scores each seed on one set of 50 episodes per world (seeds 0-49), and table 5's bar is
a few tenths of a point under the scripted controller's score there. This measures each skill on
``--sets`` disjoint sets (set k: episode seeds 50k to 50k + 49), so that a seed's gap to the bar can be
set beside the spread that the choice of episodes alone gives it:

    .venv/bin/python benchmarks/thesis_reward_spread.py runs/skill/v43-eqa-at0.9-s{0..4} \\
        [--worlds boundary-free continuous-path] [--episodes 50] [--sets 3] [--jobs 2] [--name NAME]

Writes ``OUT/NAME.{md,json,png}`` (``--out``, default ``benchmarks/results``; ``NAME`` default
``thesis_reward_spread``) and prints the table: per skill and world, each set's mean thesis reward
(equations 1-5), their mean, the standard error of one set's mean (the episodes' std / sqrt(episodes)),
the number of sets at or over table 5, and the correlation of an episode's reward with its summed
angular component (equation 4), the term that the episodes' spread comes from. The scripted controller
is always measured.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import torch
from command_line import made_by
from matplotlib.figure import Figure
from skill_report import THESIS_TABLE_5, run_skill

from composer.transfer import TransferConfig, evaluate
from primitives.atomic import atomic_write_json, atomic_write_text
from primitives.tables import markdown_table

SCRIPTED = "scripted"


def measure_set(job: tuple[str, str, int, int]) -> dict:
    """Per-episode thesis reward and summed equation-4 component of one skill on one set of episodes."""
    skill, world, first_seed, episodes = job
    torch.set_num_threads(1)
    report = evaluate([run_skill(None if skill == SCRIPTED else skill)],
                      TransferConfig((world,), episodes, first_seed, 400, False, 0, {}))
    return {"skill": skill, "world": world, "first_seed": first_seed,
            "rewards": [float(e["reward"]) for e in report.episodes],
            "angular": [float(e["reward_components"].get("angular_velocity", np.nan)) for e in report.episodes],
            "arrived": [e["arrival"] == "arrived" for e in report.episodes]}


def summaries(results: list[dict]) -> list[dict]:
    """One row per (skill, world): the sets' means and what they say beside table 5."""
    rows = []
    for skill in dict.fromkeys(r["skill"] for r in results):
        for world in dict.fromkeys(r["world"] for r in results):
            sets = sorted((r for r in results if r["skill"] == skill and r["world"] == world),
                          key=lambda r: r["first_seed"])
            if not sets:
                continue
            rewards = np.concatenate([r["rewards"] for r in sets])
            angular = np.concatenate([r["angular"] for r in sets])
            means = [float(np.mean(r["rewards"])) for r in sets]
            bar = THESIS_TABLE_5.get(world)
            rows.append({
                "skill": skill, "world": world, "set_means": means, "mean": float(np.mean(means)),
                "set_standard_error": float(np.std(rewards, ddof=1) / np.sqrt(len(sets[0]["rewards"]))),
                "episode_std": float(np.std(rewards, ddof=1)),
                "sets_over_table_5": None if bar is None else int(sum(m >= bar for m in means)),
                "reward_angular_correlation": float(np.corrcoef(rewards, angular)[0, 1]),
                "arrive_rate": float(np.mean(np.concatenate([r["arrived"] for r in sets]))),
            })
    return rows


def table(rows: list[dict], episodes: int, command: str) -> str:
    sets = len(rows[0]["set_means"])
    body = [[Path(r["skill"]).name, r["world"], " / ".join(f"{m:.1f}" for m in r["set_means"]), f"{r['mean']:.1f}",
             f"{r['set_standard_error']:.2f}", f"{r['episode_std']:.1f}",
             "-" if r["sets_over_table_5"] is None else f"{r['sets_over_table_5']} of {sets}",
             f"{r['reward_angular_correlation']:.2f}", f"{r['arrive_rate']:.0%}"] for r in rows]
    bars = ", ".join(f"{w} {v}" for w, v in THESIS_TABLE_5.items())
    return (f"# The thesis reward from one set of episodes to the next\n\n{sets} disjoint sets of {episodes} "
            f"episodes of 400 steps per skill and world (set k: episode seeds {episodes}k to {episodes}k + "
            f"{episodes - 1}), guard off. Table 5: {bars}. Made by {command}.\n\n"
            + markdown_table(["Skill", "World", "Set means", "Mean", "Standard error of a set's mean",
                              "Episode std", "Sets at or over table 5", "Corr(episode reward, eq 4 sum)",
                              "Arrived"], body) + "\n")


def plot(rows: list[dict], path: Path) -> None:
    worlds = list(dict.fromkeys(r["world"] for r in rows))
    figure = Figure(figsize=(5.5 * len(worlds), 4.0), layout="constrained")
    axes = figure.subplots(1, len(worlds), squeeze=False)[0]
    for ax, world in zip(axes, worlds, strict=True):
        mine = [r for r in rows if r["world"] == world]
        for i, r in enumerate(mine):
            ax.errorbar([i] * len(r["set_means"]), r["set_means"], yerr=r["set_standard_error"], fmt="o",
                        alpha=0.7, capsize=3)
        if world in THESIS_TABLE_5:
            ax.axhline(THESIS_TABLE_5[world], color="k", linestyle="--", label="thesis TD3 (table 5)")
            ax.legend(fontsize=8)
        ax.set_xticks(range(len(mine)), [Path(r["skill"]).name for r in mine], rotation=30, ha="right", fontsize=8)
        ax.set(title=world, ylabel="thesis reward of a set (± 1 standard error)")
    figure.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("skills", nargs="+", help="run directories (the scripted controller is added)")
    parser.add_argument("--worlds", nargs="+", default=["boundary-free", "continuous-path"])
    parser.add_argument("--episodes", type=int, default=50, help="episodes per set (default 50, the report's)")
    parser.add_argument("--sets", type=int, default=3, help="disjoint sets of episodes (default 3)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--name", default="thesis_reward_spread")
    args = parser.parse_args()
    if args.episodes < 2 or args.sets < 1:
        parser.error(f"--episodes must be >= 2 and --sets >= 1, got {args.episodes} and {args.sets}")
    for skill in args.skills:
        if not (Path(skill) / "config.json").is_file():
            parser.error(f"{skill} is not a run directory (expected {skill}/config.json)")
    skills = [*args.skills, SCRIPTED]
    jobs = [(s, w, k * args.episodes, args.episodes) for s in skills for w in args.worlds for k in range(args.sets)]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(measure_set, jobs))
    rows = summaries(results)
    text = table(rows, args.episodes, made_by(__file__))
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / f"{args.name}.md", text)
    atomic_write_json(args.out / f"{args.name}.json", {"episodes": args.episodes, "rows": rows, "sets": results})
    plot(rows, args.out / f"{args.name}.png")
    print(text)


if __name__ == "__main__":
    main()
