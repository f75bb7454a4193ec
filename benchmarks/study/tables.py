"""The study's tables and its figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from primitives.tables import markdown_table

from .gather import ALGOS, Study, TrainingSummary
from .stats import bootstrap_band, groups, spread, world_rows
from .transfer import row_steps, row_success


def shift_table(study: Study, shifts: dict[str, dict[str, float] | None], shipped: list[str]) -> str:
    """``shifts``: ``input_shift`` of each shipped run (None: no normaliser; missing: not known)."""
    rows, raw = [], []
    for name in shipped:
        if name not in shifts:
            rows.append([name] + ["unknown: no run directory, nothing archived"] * len(study.worlds))
        elif shifts[name] is None:
            raw.append(name)
        else:
            rows.append([name] + [f"{shifts[name][w]:.1f}" for w in study.worlds])
    none = "No shipped actor has an observation normaliser."
    table = markdown_table(["Actor", *study.worlds], rows) if rows else none
    return table + (f"\n\nWithout a normaliser (raw observations, as the thesis preset trains): {', '.join(raw)}."
                    if raw else "")


def shipped_primitives(study: Study, names: set[str], runs_folder: str) -> list[tuple[str, dict]]:
    """``(ref, index entry)`` of every version of the study's primitive in ``exports/`` made from a run of these names.

    A run counts only from a folder named ``runs_folder`` (the report's ``--runs``): ``runs/skill/td3-tuned-s0``
    is not the study's ``runs/learning-curve/td3-tuned-s0``.
    """
    from primitives.export import ArtifactStore

    store = ArtifactStore(Path(__file__).resolve().parents[2] / "exports")
    versions = store.index().get(study.primitive, {})
    return [(f"{study.primitive}@{version}", entry) for version, entry in sorted(versions.items())
            if Path(entry["source_run"]).name in names and Path(entry["source_run"]).parent.name == runs_folder]


def shipped_table(shipped: list[tuple[str, dict]]) -> str:
    rows = [[ref, Path(e["source_run"]).name, e["algorithm"].upper(), str(e["training_steps"]),
             f"{e['mean_reward']:.1f} ± {e['std_reward']:.1f}", f"{100 * e['success_rate']:.0f}%", e["sha256"][:12]]
            for ref, e in shipped]
    return markdown_table(["Version", "Run", "Algorithm", "Best step", "Evaluation reward", "Success", "sha256"], rows)


def table4(study: Study, summaries: list[TrainingSummary]) -> str:
    headers = ["Algorithm", "Preset", "Seeds", "Steps per run", "Max avg reward: thesis", "ours",
               "Max episode reward: thesis", "ours", "Best evaluation reward", "Steps to best model: thesis", "ours",
               "Final actor loss: thesis", "ours", "Final critic loss: thesis", "ours",
               "Training episodes that collided", "Runs that learnt to reach the goal"]
    rows = []
    for (algo, preset), runs in groups(summaries).items():
        thesis = study.table4.get(algo, {})
        steps = sorted({s.steps_done for s in runs})
        rows.append([
            algo.upper(), preset, str(len(runs)), ", ".join(f"{n // 1000}k" for n in steps),
            str(thesis.get("max_avg_reward", "-")), spread([s.max_avg_reward for s in runs]),
            str(thesis.get("max_episode_reward", "-")), spread([s.max_episode_reward for s in runs]),
            spread([s.best_eval_reward for s in runs]),
            str(thesis.get("best_step", "-")), spread([s.best_step for s in runs], 0),
            str(thesis.get("actor_loss", "-")), spread([s.final_actor_loss for s in runs], 2),
            str(thesis.get("critic_loss", "-")), spread([s.final_critic_loss for s in runs], 3),
            f"{100 * np.mean([s.collided_share for s in runs]):.0f}%",
            f"{sum(s.drove_to_goal for s in runs)} of {len(runs)}",
        ])
    return markdown_table(headers, rows)


def variant_notes(study: Study, summaries: list[TrainingSummary]) -> str:
    labels = sorted({s.preset for s in summaries} & study.variants.keys())
    notes = "\n".join(f"- *{label}*: {study.variants[label]}." for label in labels)
    return notes or "All runs use their preset unchanged."


def table5(study: Study, summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    headers = ["Environment", "Agent", "Seeds", "Average reward: thesis", "ours", "Success rate", "Collision rate",
               "Mean steps to goal"]
    rows = []
    for world in study.worlds:
        for (algo, preset), runs in groups(summaries).items():
            per_run = [world_rows(transfers[s.name])[world] for s in runs]
            steps = [row_steps(r) for r in per_run if row_steps(r) is not None]
            rows.append([
                world, f"{algo.upper()} {preset}", str(len(runs)),
                str(study.table5.get((world, algo), "-")), spread([r["average_reward"] for r in per_run]),
                f"{100 * np.mean([row_success(r) for r in per_run]):.0f}%",
                f"{100 * np.mean([r['collision_rate'] for r in per_run]):.0f}%",
                f"{np.mean(steps):.0f}" if steps else "-",
            ])
        row = world_rows(baseline)[world]
        rows.append([world, "scripted controller", "-", "-", f"{row['average_reward']:.1f} ± {row['reward_std']:.1f}",
                     f"{100 * row_success(row):.0f}%", f"{100 * row['collision_rate']:.0f}%",
                     "-" if row_steps(row) is None else f"{row_steps(row):.0f}"])
    return markdown_table(headers, rows)


def summary_table(study: Study, summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    """Per world: the thesis's TD3 and DDPG beside our tuned ones and the scripted controller."""
    by = groups(summaries)
    headers = ["World", "TD3: thesis", "TD3 tuned: ours (success)", "DDPG: thesis", "DDPG tuned: ours (success)",
               "Scripted controller (success)"]
    rows = []
    for world in study.worlds:
        row = [world]
        for algo in ("td3", "ddpg"):
            runs = by.get((algo, "tuned"), [])
            per_run = [world_rows(transfers[s.name])[world] for s in runs]
            success = f" ({100 * np.mean([row_success(r) for r in per_run]):.0f}%)" if per_run else ""
            row += [str(study.table5.get((world, algo), "-")),
                    spread([r["average_reward"] for r in per_run]) + success]
        scripted = world_rows(baseline)[world]
        rows.append(row + [f"{scripted['average_reward']:.1f} ({100 * row_success(scripted):.0f}%)"])
    return markdown_table(headers, rows)


def plot_curves(study: Study, curves: dict[str, dict[str, list[float]]], summaries: list[TrainingSummary],
                path: Path) -> None:
    """Per algorithm, each preset's mean curve over the seeds that have one (``curves``), with its band."""
    rng = np.random.default_rng(0)
    algos = sorted({s.algo for s in summaries}, key=ALGOS.index)
    fig = Figure(figsize=(6 * len(algos), 4.5), layout="constrained")
    axes = fig.subplots(1, len(algos), sharey=True, squeeze=False)[0]
    for ax, algo in zip(axes, algos, strict=True):
        for (a, preset), runs in groups(summaries).items():
            drawn = [curves[s.name] for s in runs if s.name in curves]
            if a != algo or not drawn:
                continue
            n = min(len(c["step"]) for c in drawn)
            steps = np.asarray(drawn[0]["step"][:n])
            rewards = np.stack([c["mean_reward"][:n] for c in drawn])
            seeds = f"{len(drawn)} seed{'s' if len(drawn) > 1 else ''}"
            if len(drawn) < len(runs):
                seeds += f" of {len(runs)}"
            cut = ", cut to the shortest run" if len({len(c["step"]) for c in drawn}) > 1 else ""
            line = ax.plot(steps, rewards.mean(axis=0), marker="o", markersize=2,
                           label=f"{preset} (mean of {seeds}{cut})")[0]
            if len(drawn) > 1:
                low, high = bootstrap_band(rewards, rng)
                ax.fill_between(steps, low, high, color=line.get_color(), alpha=0.2)
        if "max_episode_reward" in study.table4.get(algo, {}):
            best = study.table4[algo]["max_episode_reward"]
            ax.axhline(best, color="k", linestyle="--", linewidth=1, label=f"thesis's max episode reward ({best})")
        ax.axhline(160, color="grey", linestyle=":", linewidth=1, label="standing still (~160)")
        ax.set_title(f"{algo.upper()}: evaluation reward (10 episodes of 400 steps)")
        ax.set_xlabel("environment step")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    axes[0].set_ylabel("episode reward (band: 95% bootstrap CI of the mean)")
    fig.savefig(path, dpi=90)


EARLIER_FIGURE = "learning_curves_2026-12-15.png"
"""This script's figure of 2026-12-15 (commit d651b8c), drawn from run directories since lost, before the
report archived curves: TD3 thesis seeds 0-4, DDPG thesis seeds 1-4, TD3 and DDPG tuned seeds 0-4 and the
TD3 variants."""


def curves_note(summaries: list[TrainingSummary], curves: dict[str, dict], out: Path) -> str:
    """Which runs the figure lacks because their curves were never archived, and where they are drawn."""
    missing = [s.name for s in summaries if s.name not in curves]
    if not missing:
        return f"Every run's curve is drawn ({len(summaries)} runs)."
    earlier = (f" [`{EARLIER_FIGURE}`]({EARLIER_FIGURE}) is the figure this script drew from those run directories "
               f"on 2026-12-15, before it archived curves." if (out / EARLIER_FIGURE).is_file() else "")
    return (f"Not drawn, because their run directories were lost before the report archived curves (their "
            f"tables' figures are archived): {', '.join(missing)}." + earlier)
