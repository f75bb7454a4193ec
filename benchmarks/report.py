"""Rebuild the thesis's tables 4 and 5 and its learning curves from our training runs (issue 6).

Reads every run directory named ``ALGO-PRESET-sSEED`` in RUNS (``benchmarks/learning_curve.py``
writes them), runs the transfer tests on each run's best actor and on the scripted baseline, and
writes into OUT:

- ``forward_to_goal.md``: table 4 (training) and table 5 (transfer) with the thesis's figures beside
  ours (mean ± std over seeds), success and collision rates, and the verdict on the thesis's claims;
- ``learning_curves.png``: evaluation reward against steps, mean and 95% bootstrap band over seeds;
- ``forward_to_goal.json``: every number in the report, per run, evaluation curves included.

Transfer results are cached in each run directory (``transfer/transfer.json``) and reused while
the run's best step, the test settings and the simulator (a digest of a fixed drive through every
world) are unchanged, so rerunning the report is cheap.

Run directories hold checkpoints and replay buffers and do not outlive the machine they trained
on; the JSON is committed. So the previous JSON (``--archive``) is read first: a run found there
whose directory is gone keeps its archived figures (its transfer results while they are still
valid), and a finished run directory replaces its archived record.

    .venv/bin/python benchmarks/report.py [--runs runs/learning-curve] [--out benchmarks/results]
        [--archive OUT/forward_to_goal.json] [--episodes 50] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import re
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from composer.report import markdown_table
from primitives.learners.loop import AVERAGE_WINDOW
from primitives.runs.metrics import read_metrics

RUN_NAME = re.compile(r"^(?P<algo>td3|ddpg|ppo)-(?P<preset>[a-z0-9_]+)-s(?P<seed>\d+)$")
ALGOS = ("td3", "ddpg", "ppo")
WORLDS = ("training", "dynamic-goal", "boundary-free", "continuous-path")
"""The training world first, then the thesis's three unseen worlds."""
LOSS_WINDOW = 5_000
"""Final actor and critic losses are the mean over this many last update steps."""

THESIS_TABLE4 = {
    "td3": {"max_avg_reward": 201.86, "max_episode_reward": 235.27, "best_step": 26_000,
            "actor_loss": -30.0, "critic_loss": 5.0},
    "ddpg": {"max_avg_reward": 165.26, "max_episode_reward": 210.69, "best_step": 105_000,
             "actor_loss": -20.0, "critic_loss": 1.0},
}
"""Table 4 of the thesis (steps to best model from section 5.3.2's text)."""
THESIS_TABLE5 = {
    ("dynamic-goal", "td3"): 241.38, ("dynamic-goal", "ddpg"): 217.58,
    ("boundary-free", "td3"): 238.72, ("boundary-free", "ddpg"): 213.79,
    ("continuous-path", "td3"): 238.72, ("continuous-path", "ddpg"): 213.78,
}
"""Table 5 of the thesis: average reward over 50 episodes of 400 steps (it has no training-world row)."""

VARIANTS = {
    "tuned_smooth02": "the `tuned` TD3 with TD3's default target smoothing (policy noise 0.2, clip 0.5), as "
                      "this study's first tuned runs had it: `--policy-noise 0.2 --noise-clip 0.5`",
    "tuned_delay1": "the `tuned_smooth02` TD3 with the actor updated every step: `--policy-noise 0.2 --noise-clip 0.5 "
                    "--policy-delay 1`",
}
"""Runs of a preset with some values overridden, named ``ALGO-PRESET_LABEL-sSEED``: what they changed."""


@dataclass(frozen=True)
class TrainingSummary:
    """One run's table 4 figures."""

    name: str
    algo: str
    preset: str
    seed: int
    state: str
    steps_done: int
    total_steps: int
    max_avg_reward: float
    max_episode_reward: float
    best_eval_reward: float
    best_step: int
    final_actor_loss: float
    final_critic_loss: float
    drove_to_goal: bool
    """Whether some evaluation (without crashing) reached the goal in at least half its episodes."""
    collided_share: float
    """Share of the training episodes (exploration noise on) that ended in a collision."""


def max_average_reward(rewards: np.ndarray, window: int = AVERAGE_WINDOW) -> float:
    """Best mean of ``window`` consecutive episodes (the mean of all when the run has fewer).

    ``episodes.csv``'s running ``average_reward`` is not used: over its first episodes it averages
    fewer than ``window``, so its maximum is often one lucky warm-up episode.
    """
    if len(rewards) < window:
        return float(np.mean(rewards))
    return float(np.max(np.convolve(rewards, np.ones(window) / window, mode="valid")))


def final_mean(losses: np.ndarray) -> float:
    """Mean of the last ``LOSS_WINDOW`` logged losses (NaN before the first update)."""
    tail = losses[-LOSS_WINDOW:]
    tail = tail[~np.isnan(tail)]
    return float(tail.mean()) if len(tail) else float("nan")


def summarize_training(run_dir: Path, metrics: dict[str, dict[str, np.ndarray]]) -> TrainingSummary:
    """Table 4 figures of ``run_dir`` from its ``metrics`` (``read_metrics`` of ``run_dir/metrics``)."""
    match = RUN_NAME.match(run_dir.name)
    config = json.loads((run_dir / "config.json").read_text())
    status = json.loads((run_dir / "status.json").read_text())
    episodes, evaluations, steps = metrics["episodes"], metrics["evaluations"], metrics["steps"]
    best = int(np.argmax(evaluations["mean_reward"]))
    return TrainingSummary(
        name=run_dir.name, algo=match["algo"], preset=match["preset"], seed=int(match["seed"]),
        state=str(status.get("state")), steps_done=int(steps["step"][-1]) if len(steps["step"]) else 0,
        total_steps=int(config["total_steps"]),
        max_avg_reward=max_average_reward(episodes["reward"]),
        max_episode_reward=float(np.max(episodes["reward"])),
        best_eval_reward=float(evaluations["mean_reward"][best]), best_step=int(evaluations["step"][best]),
        final_actor_loss=final_mean(steps["actor_loss"]),
        final_critic_loss=final_mean(steps["critic_loss"]),
        drove_to_goal=bool(np.any((evaluations["success_rate"] >= 0.5) & (evaluations["collision_rate"] == 0))),
        collided_share=float(np.mean(episodes["collided"])),
    )


CURVE_COLUMNS = ("step", "mean_reward", "success_rate", "collision_rate")
"""The evaluation columns kept per run: its learning curve."""


def curve_of(evaluations: dict[str, np.ndarray]) -> dict[str, list[float]]:
    return {column: evaluations[column].tolist() for column in CURVE_COLUMNS}


@dataclass
class Archive:
    """An earlier report's per-run numbers (its JSON), standing in for run directories that are gone."""

    summaries: dict[str, TrainingSummary] = field(default_factory=dict)
    curves: dict[str, dict[str, list[float]]] = field(default_factory=dict)
    transfers: dict[str, dict] = field(default_factory=dict)
    baseline: dict | None = None
    shifts: dict[str, dict[str, float] | None] = field(default_factory=dict)

    @classmethod
    def load(cls, path: Path | None) -> Archive:
        """The archive in ``path``; empty when there is none yet."""
        if path is None or not path.is_file():
            return cls()
        try:
            data = json.loads(path.read_text())
            return cls(summaries={entry["name"]: TrainingSummary(**entry) for entry in data["training"]},
                       curves=data.get("curves", {}), transfers=data["transfer"], baseline=data.get("baseline"),
                       shifts=data.get("shift", {}))
        except (ValueError, KeyError, TypeError) as error:
            raise SystemExit(f"cannot read the archive {path} ({error!r}): expected the JSON an earlier report "
                             "wrote; pass --archive none to build the report from the run directories alone") from None


@dataclass
class Runs:
    """The runs a report counts: finished run directories, and the archived runs none of them replaces."""

    summaries: list[TrainingSummary]
    directories: dict[str, Path]
    """The finished runs whose directory is here (their actors can be tested)."""
    curves: dict[str, dict[str, list[float]]]
    """Learning curves of the runs that have one (a directory, or an archived curve)."""
    in_progress: list[str]
    """Run directories still training, described; they count only once finished."""


def gather_runs(run_dirs: dict[str, Path], archive: Archive) -> Runs:
    summaries, curves = dict(archive.summaries), dict(archive.curves)
    directories, in_progress = {}, []
    for name, directory in run_dirs.items():
        metrics = read_metrics(directory / "metrics")  # steps.csv has a row per step: read it once
        summary = summarize_training(directory, metrics)
        if summary.state != "finished":  # a run in progress would count a half-trained actor
            in_progress.append(f"{name} ({summary.state} at step {summary.steps_done} of {summary.total_steps})")
            continue
        summaries[name], curves[name], directories[name] = summary, curve_of(metrics["evaluations"]), directory
    return Runs([summaries[name] for name in sorted(summaries)], directories,
                {name: curves[name] for name in sorted(summaries) if name in curves}, in_progress)


class BestActor:
    """A run's ``best/actor.pt`` as a composer policy (the export of it matches within 1e-5)."""

    def __init__(self, path: Path) -> None:
        from primitives.learners.actor_file import load_actor

        self.actor = load_actor(path)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The action ``(2,)`` for one observation ``(414,)``."""
        import torch

        with torch.no_grad():
            return self.actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1)).numpy()[0]


def physics_fingerprint() -> str:
    """A digest of a fixed drive through every world: cached transfer results count only while it is unchanged."""
    import hashlib

    from primitives.forward_to_goal.env import make_env

    digest = hashlib.sha256()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (100, 2)).astype(np.float32)
    for world in WORLDS:
        env = make_env(world, terminate_on_collision=False)
        for seed in (0, 1):  # the second episode runs on a used simulator
            digest.update(env.reset(seed=seed)[0].tobytes())
            for action in actions:
                digest.update(env.step(action)[0].tobytes())
        env.close()
    return digest.hexdigest()[:16]


def transfer_config(episodes: int):
    from composer.transfer import TransferConfig

    return TransferConfig(WORLDS, episodes, 0, 400, False, 0)


def transfer_key(episodes: int, best_step: int, physics: str) -> dict:
    """What a stored transfer result must match to stand for a new test of the same actor."""
    config = json.loads(json.dumps(asdict(transfer_config(episodes))))
    if not config.get("variations"):
        config.pop("variations", None)  # results archived before variations existed stay valid
    return {"config": config, "best_step": best_step, "physics": physics}


def row_success(row: dict) -> float:
    """A transfer row's success share: arrive rate, or for rows archived before it, goal reached at some step."""
    return row["arrive_rate"] if "arrive_rate" in row else row["success_rate"]


def row_steps(row: dict) -> float | None:
    """A transfer row's mean steps to arrive (archived rows: to first reach the goal)."""
    return row["mean_steps_to_arrive"] if "mean_steps_to_arrive" in row else row["mean_steps_to_goal"]


def still_valid(result: dict | None, key: dict) -> bool:
    return result is not None and all(result.get(k) == v for k, v in key.items())


def transfer_job(job: tuple[str, str, int, int, str]) -> dict:
    """Transfer tests of one run's best actor (or ``"scripted"``); cached in ``<dir>/transfer/``."""
    import torch

    from composer.skill import Skill, scripted_skill
    from composer.transfer import evaluate
    from primitives import get_spec

    torch.set_num_threads(1)  # one small actor per step: more threads only contend with the other job
    directory, kind, episodes, best_step, physics = job
    cache = Path(directory) / "transfer" / "transfer.json"
    key = transfer_key(episodes, best_step, physics)
    if cache.is_file() and still_valid(cached := json.loads(cache.read_text()), key):
        return cached
    if kind == "scripted":
        skill = scripted_skill()
    else:
        spec = get_spec("forward-to-goal")
        skill = Skill("forward-to-goal", Path(directory).name, BestActor(Path(directory) / "best" / "actor.pt"),
                      kind.upper(), spec.initiation, spec.success)
    started = time.perf_counter()
    report = evaluate([skill], transfer_config(episodes))
    data = report.to_dict() | {"best_step": best_step, "physics": physics, "seconds": time.perf_counter() - started}
    data.pop("episodes")
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps(data, indent=1))
    return data


def transfer_results(presets: list[TrainingSummary], runs: Runs, archive: Archive, runs_root: Path, episodes: int,
                     workers: int) -> tuple[dict[str, dict], dict, list[str]]:
    """Transfer results of each run and of the scripted baseline: ``(per run, baseline, untested runs)``.

    A run whose directory is here is tested (or its directory's cache reused); one whose directory is
    gone keeps its archived result while that still matches the simulator and the test settings, and
    is untested otherwise.
    """
    physics = physics_fingerprint()
    transfers, jobs, untested = {}, [], []
    for s in presets:
        if s.name in runs.directories:
            jobs.append((str(runs.directories[s.name]), s.algo, episodes, s.best_step, physics))
        elif still_valid(archive.transfers.get(s.name), transfer_key(episodes, s.best_step, physics)):
            transfers[s.name] = archive.transfers[s.name]
        else:
            untested.append(s.name)
    archived = len(transfers)
    baseline = archive.baseline if still_valid(archive.baseline, transfer_key(episodes, 0, physics)) else None
    baseline_job = [] if baseline else [(str(runs_root / "baseline-scripted"), "scripted", episodes, 0, physics)]
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(transfer_job, jobs + baseline_job))
    transfers |= {Path(job[0]).name: result for job, result in zip(jobs, results[:len(jobs)], strict=True)}
    print(f"transfer tests: {time.perf_counter() - started:.0f} s for {len(jobs + baseline_job)} agents (cached "
          f"results reused); {archived} runs' results taken from the archive")
    return transfers, baseline or results[-1], untested


def input_shift(actor_path: Path, episodes: int = 5) -> dict[str, float] | None:
    """Mean |z-score| of the lidar inputs at the first step of each world under the actor's normaliser.

    How far a world's observations lie from the training data the actor was normalised on; None
    for an actor without a normaliser or with an observation encoder.
    """
    from rsl_rl.modules import EmpiricalNormalization

    from envs import OBS_LAYOUT
    from primitives.forward_to_goal.env import make_env
    from primitives.learners.actor_file import load_actor

    actor = load_actor(actor_path)
    normalizer = actor.normalizer
    if not isinstance(normalizer, EmpiricalNormalization) or actor.encoder_name != "identity":
        return None  # no normaliser, or one over encoded features rather than the lidar's raw values
    mean, std = normalizer.mean.numpy(), normalizer.std.numpy()
    lidar = np.r_[OBS_LAYOUT["lidar_hit_fraction"], OBS_LAYOUT["lidar_hit_point"]]
    shift = {}
    for world in WORLDS:
        env = make_env(world)
        try:
            first = np.stack([env.reset(seed=k)[0] for k in range(episodes)])
        finally:
            env.close()
        shift[world] = float(np.abs((first[:, lidar] - mean[lidar]) / (std[lidar] + 1e-8)).mean())
    return shift


def shift_table(shifts: dict[str, dict[str, float] | None], shipped: list[str]) -> str:
    """``shifts``: ``input_shift`` of each shipped run (None: no normaliser; missing: not known)."""
    rows, raw = [], []
    for name in shipped:
        if name not in shifts:
            rows.append([name] + ["unknown: no run directory, nothing archived"] * len(WORLDS))
        elif shifts[name] is None:
            raw.append(name)
        else:
            rows.append([name] + [f"{shifts[name][w]:.1f}" for w in WORLDS])
    table = markdown_table(["Actor", *WORLDS], rows) if rows else "No shipped actor has an observation normaliser."
    return table + (f"\n\nWithout a normaliser (raw observations, as the thesis preset trains): {', '.join(raw)}."
                    if raw else "")


def shipped_primitives(names: set[str]) -> list[tuple[str, dict]]:
    """``(ref, index entry)`` of every version in the project's ``exports/`` made from a run of these names."""
    from primitives.export import ArtifactStore

    store = ArtifactStore(Path(__file__).resolve().parents[1] / "exports")
    return [(f"{name}@{version}", entry) for name, versions in store.index().items()
            for version, entry in sorted(versions.items()) if Path(entry["source_run"]).name in names]


def shipped_table(shipped: list[tuple[str, dict]]) -> str:
    rows = [[ref, Path(e["source_run"]).name, e["algorithm"].upper(), str(e["training_steps"]),
             f"{e['mean_reward']:.1f} ± {e['std_reward']:.1f}", f"{100 * e['success_rate']:.0f}%", e["sha256"][:12]]
            for ref, e in shipped]
    return markdown_table(["Version", "Run", "Algorithm", "Best step", "Evaluation reward", "Success", "sha256"], rows)


def spread(values: list[float], digits: int = 1) -> str:
    """``mean ± std`` over seeds (``mean`` alone for one seed)."""
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values, ddof=1):.{digits}f}"


def groups(summaries: list[TrainingSummary]) -> dict[tuple[str, str], list[TrainingSummary]]:
    out: dict[tuple[str, str], list[TrainingSummary]] = {}
    def order(s: TrainingSummary) -> tuple:
        return ALGOS.index(s.algo), {"thesis": 0, "tuned": 1}.get(s.preset, 2), s.preset, s.seed

    for s in sorted(summaries, key=order):
        out.setdefault((s.algo, s.preset), []).append(s)
    return out


def table4(summaries: list[TrainingSummary]) -> str:
    headers = ["Algorithm", "Preset", "Seeds", "Steps per run", "Max avg reward: thesis", "ours",
               "Max episode reward: thesis", "ours", "Best evaluation reward", "Steps to best model: thesis", "ours",
               "Final actor loss: thesis", "ours", "Final critic loss: thesis", "ours",
               "Training episodes that collided", "Runs that learnt to reach the goal"]
    rows = []
    for (algo, preset), runs in groups(summaries).items():
        thesis = THESIS_TABLE4.get(algo, {})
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


def variant_notes(summaries: list[TrainingSummary]) -> str:
    labels = sorted({s.preset for s in summaries} & VARIANTS.keys())
    return "\n".join(f"- *{label}*: {VARIANTS[label]}." for label in labels) or "All runs use their preset unchanged."


def world_rows(transfer: dict) -> dict[str, dict]:
    return {row["world"]: row for row in transfer["rows"]}


def table5(summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    headers = ["Environment", "Agent", "Seeds", "Average reward: thesis", "ours", "Success rate", "Collision rate",
               "Mean steps to goal"]
    rows = []
    for world in WORLDS:
        for (algo, preset), runs in groups(summaries).items():
            per_run = [world_rows(transfers[s.name])[world] for s in runs]
            steps = [row_steps(r) for r in per_run if row_steps(r) is not None]
            rows.append([
                world, f"{algo.upper()} {preset}", str(len(runs)),
                str(THESIS_TABLE5.get((world, algo), "-")), spread([r["average_reward"] for r in per_run]),
                f"{100 * np.mean([row_success(r) for r in per_run]):.0f}%",
                f"{100 * np.mean([r['collision_rate'] for r in per_run]):.0f}%",
                f"{np.mean(steps):.0f}" if steps else "-",
            ])
        row = world_rows(baseline)[world]
        rows.append([world, "scripted controller", "-", "-", f"{row['average_reward']:.1f} ± {row['reward_std']:.1f}",
                     f"{100 * row_success(row):.0f}%", f"{100 * row['collision_rate']:.0f}%",
                     "-" if row_steps(row) is None else f"{row_steps(row):.0f}"])
    return markdown_table(headers, rows)


def summary_table(summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    """Per world: the thesis's TD3 and DDPG beside our tuned ones and the scripted controller."""
    by = groups(summaries)
    headers = ["World", "TD3: thesis", "TD3 tuned: ours (success)", "DDPG: thesis", "DDPG tuned: ours (success)",
               "Scripted controller (success)"]
    rows = []
    for world in WORLDS:
        row = [world]
        for algo in ("td3", "ddpg"):
            runs = by.get((algo, "tuned"), [])
            per_run = [world_rows(transfers[s.name])[world] for s in runs]
            success = f" ({100 * np.mean([row_success(r) for r in per_run]):.0f}%)" if per_run else ""
            row += [str(THESIS_TABLE5.get((world, algo), "-")),
                    spread([r["average_reward"] for r in per_run]) + success]
        scripted = world_rows(baseline)[world]
        rows.append(row + [f"{scripted['average_reward']:.1f} ({100 * row_success(scripted):.0f}%)"])
    return markdown_table(headers, rows)


def bootstrap_band(curves: np.ndarray, rng: np.random.Generator, draws: int = 2_000) -> tuple[np.ndarray, np.ndarray]:
    """95% bootstrap interval of the mean over seeds (rows) at every step (columns)."""
    picks = rng.integers(0, len(curves), size=(draws, len(curves)))
    means = curves[picks].mean(axis=1)
    return np.percentile(means, 2.5, axis=0), np.percentile(means, 97.5, axis=0)


def plot_curves(curves: dict[str, dict[str, list[float]]], summaries: list[TrainingSummary], path: Path) -> None:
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
        if algo in THESIS_TABLE4:
            best = THESIS_TABLE4[algo]["max_episode_reward"]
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


def claim(text: str, holds: bool | None, evidence: str) -> str:
    """One verdict line; ``holds=None`` when the runs cannot decide the claim."""
    outcome = {True: "holds", False: "does not hold", None: "cannot be decided"}[holds]
    return f"- {text}: **{outcome}** ({evidence})."


def greater(a: list[float], b: list[float]) -> bool | None:
    """Whether ``a``'s mean exceeds ``b``'s by more than twice the standard error of the difference.

    False when ``b``'s exceeds ``a``'s that way, None when the difference lies within the spread over
    seeds. With a single seed on either side there is no spread, and the means decide.
    """
    difference = float(np.mean(a) - np.mean(b))
    if len(a) < 2 or len(b) < 2:
        return difference > 0
    error = float(np.sqrt(np.var(a, ddof=1) / len(a) + np.var(b, ddof=1) / len(b)))
    if abs(difference) <= 2 * error:
        return None
    return difference > 0


def verdict(summaries: list[TrainingSummary], transfers: dict[str, dict], baseline: dict) -> str:
    by = groups(summaries)
    lines = []
    within = "within the spread over seeds"

    def transfer_values(algo: str, preset: str, world: str, key: str = "average_reward") -> list[float]:
        return [world_rows(transfers[s.name])[world][key] for s in by.get((algo, preset), [])]

    def transfer_mean(algo: str, preset: str, world: str, key: str = "average_reward") -> float | None:
        values = transfer_values(algo, preset, world, key)
        return float(np.mean(values)) if values else None

    for preset in ("thesis", "tuned"):
        td3, ddpg = by.get(("td3", preset)), by.get(("ddpg", preset))
        if not (td3 and ddpg):
            continue
        td3_rate, ddpg_rate = (sum(s.drove_to_goal for s in runs) / len(runs) for runs in (td3, ddpg))
        evidence = (f"{sum(s.drove_to_goal for s in td3)} of {len(td3)} TD3 runs against "
                    f"{sum(s.drove_to_goal for s in ddpg)} of {len(ddpg)} DDPG runs")
        neither = td3_rate == ddpg_rate == 0
        lines.append(claim(f"TD3 learns to reach the goal at least as reliably as DDPG ({preset} preset)",
                           None if neither else td3_rate >= ddpg_rate,
                           evidence + (": neither learnt it" if neither else "")))

        td3_avg, ddpg_avg = [s.max_avg_reward for s in td3], [s.max_avg_reward for s in ddpg]
        higher = greater(td3_avg, ddpg_avg)
        lines.append(claim(f"TD3 trains to a higher max average reward than DDPG ({preset} preset)", higher,
                           f"{np.mean(td3_avg):.1f} against {np.mean(ddpg_avg):.1f}"
                           + (f", {within}" if higher is None else "")))

        per_world = []
        for world in WORLDS[1:]:
            td3_w, ddpg_w = transfer_values("td3", preset, world), transfer_values("ddpg", preset, world)
            per_world.append((world, np.mean(td3_w), np.mean(ddpg_w), greater(td3_w, ddpg_w)))
        beats = (False if any(g is False for *_, g in per_world)
                 else True if all(g for *_, g in per_world) else None)
        lines.append(claim(f"TD3 beats DDPG in every unseen world ({preset} preset)", beats,
                           "; ".join(f"{w} {t:.1f} against {d:.1f}" + (f", {within}" if g is None else "")
                                     for w, t, d, g in per_world)))
    for preset in ("thesis", "tuned"):
        rewards = [transfer_mean("td3", preset, w) for w in WORLDS[1:]]
        success = [transfer_mean("td3", preset, w, "success_rate") for w in WORLDS[1:]]
        if None not in rewards:
            thesis = [THESIS_TABLE5[(w, "td3")] for w in WORLDS[1:]]
            lines.append(claim(f"TD3 ({preset}) reaches the thesis's table 5 rewards in the unseen worlds",
                               all(r >= t for r, t in zip(rewards, thesis, strict=True)),
                               ", ".join(f"{r:.1f} vs {t}" for r, t in zip(rewards, thesis, strict=True))
                               + f"; success {', '.join(f'{100 * s:.0f}%' for s in success)}"))
    scripted = [world_rows(baseline)[w]["average_reward"] for w in WORLDS[1:]]
    best_td3 = [max((transfer_mean("td3", p, w) or -np.inf) for p in ("thesis", "tuned")) for w in WORLDS[1:]]
    lines.append(claim("the best learned TD3 beats the hand-written controller in the unseen worlds",
                       all(t > s for t, s in zip(best_td3, scripted, strict=True)),
                       ", ".join(f"{t:.1f} vs {s:.1f}" for t, s in zip(best_td3, scripted, strict=True))))
    return "\n".join(lines)


WHY = """\
Why the figures differ from the thesis's:

- **Reward scale.** Equations 1-5 pay at most 1 per step, so 400 steps bound an episode at 400.
  Standing still already earns about 0.4 per step (160 per episode): the distance term is flat
  and equation 4 pays its full share when nothing moves. While the car drives, its chassis
  pitches at 0.10-0.15 rad/s in our PyBullet racecar, above equation 4's 0.09 rad/s threshold, so
  most moving steps lose that share. Driving to the goal has to beat standing still by reaching
  the goal early and stopping there; the thesis's 235 (0.59 per step) is in that range, and the
  scripted controller shows what a direct drive earns on our scale.
- **World geometry.** The thesis gives the corridor and goal only as pictures; ours is a 2 m wide
  corridor with the goal 4-5 m ahead. A closer goal or a wider corridor changes every figure.
- **Learning rate.** Table 4's TD3 learns with 1e-6 for actor and critic; with that rate our TD3
  runs settle on standing still or on crashing into the front wall, and the one that reached the
  goal without a collision in an evaluation scored below standing still there. Table 4's DDPG
  rates (1e-4/1e-2) learn faster and less steadily: some seeds drive to the goal and stop, others
  crash or never improve (ddpg-thesis-s0 drove its actor to the action bounds, full throttle and
  full steer, within 30k steps and kept it there to the end). The `tuned` preset (3e-4,
  observation normalisation, correlated exploration noise, gamma 0.995, 64x64 networks) learns to
  drive more reliably, DDPG more so than TD3.
- **Transfer.** Most learned actors stop because the training world's front wall comes close; in
  the dynamic-goal and continuous-path worlds there is no such wall near the goal and they drive
  on into a side wall. In the boundary-free world no ray hits anything, which puts the tuned
  actors' lidar inputs several standard deviations outside their normaliser's statistics (the
  shift table above), and none of them reaches the goal there. The thesis preset feeds raw
  observations; its best DDPG actor (ddpg-thesis-s3, shipped) reaches the goal in every world,
  and crashes after it where no wall stops it (the per-run figures are in the JSON). Seeds that
  learnt to stand still score about 160 and never crash, which is why a TD3 mean can exceed a
  DDPG mean while reaching the goal less often.
- **Training rewards.** Table 4's max avg and max episode rewards come from the training episodes,
  with exploration noise on. The `tuned` preset's correlated noise ends most of them in a wall
  (table 4's collision column), so its training figures lie far below its evaluations; the
  thesis's training figures lie close to its table 5.
- **Seeds.** The thesis reports one run per algorithm; we report the mean and spread over seeds.
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=Path, default=Path("runs/learning-curve"))
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--archive", default=None,
                        help="an earlier report's JSON to take runs without a directory from "
                             "(default: OUT/forward_to_goal.json; 'none': the run directories alone)")
    parser.add_argument("--episodes", type=int, default=50, help="transfer-test episodes per world (thesis: 50)")
    parser.add_argument("--jobs", type=int, default=2, help="transfer tests in parallel")
    args = parser.parse_args()

    archive_path = None if args.archive == "none" else Path(args.archive or args.out / "forward_to_goal.json")
    archive = Archive.load(archive_path)
    run_dirs = {d.name: d for d in sorted(args.runs.iterdir())
                if RUN_NAME.match(d.name) and (d / "best" / "actor.pt").is_file()} if args.runs.is_dir() else {}
    runs = gather_runs(run_dirs, archive)
    if not runs.summaries:
        raise SystemExit(f"no finished runs named ALGO-PRESET-sSEED with a best actor in {args.runs}, and none "
                         f"archived in {archive_path}; train some with benchmarks/learning_curve.py")
    summaries = runs.summaries
    presets = [s for s in summaries if s.preset not in VARIANTS]  # variants are compared in training only

    transfers, baseline, untested = transfer_results(presets, runs, archive, args.runs, args.episodes, args.jobs)
    tested = [s for s in presets if s.name in transfers]

    shipped = shipped_primitives({s.name for s in summaries})
    shipped_runs = [Path(e["source_run"]).name for _, e in shipped]
    shifts = {name: archive.shifts[name] for name in shipped_runs if name in archive.shifts}
    shifts |= {name: input_shift(runs.directories[name] / "best" / "actor.pt")
               for name in shipped_runs if name in runs.directories}
    args.out.mkdir(parents=True, exist_ok=True)
    plot_curves(runs.curves, summaries, args.out / "learning_curves.png")
    report = "\n\n".join([
        "# Forward-to-goal: the thesis's tables 4 and 5 rebuilt",
        f"Generated by `benchmarks/report.py --runs {args.runs} --episodes {args.episodes}` from the run "
        f"directories of `benchmarks/learning_curve.py` and, for runs whose directory is gone, the figures this "
        f"report archived in `forward_to_goal.json`. Runs: {', '.join(s.name for s in summaries)}."
        + (f" In progress, not in the tables: {', '.join(runs.in_progress)}." if runs.in_progress else "")
        + (f" Not in table 5: {', '.join(untested)} (the archived transfer results no longer match the simulator "
           "or the test settings, and the run directory with the actor is gone)." if untested else ""),
        "## Summary",
        "Average reward per 400-step episode in the transfer tests (ours: mean ± std over seeds of the tuned "
        "preset's best actors; success: share of episodes that came within 0.5 m of the goal).",
        summary_table(tested, transfers, baseline),
        "## Table 4: training",
        f"Ours: mean ± std over seeds. *Max avg reward* is the best mean of {AVERAGE_WINDOW} consecutive training "
        "episodes (exploration noise on), *max episode reward* the best training episode, *best evaluation reward* "
        "the best mean over 10 deterministic evaluation episodes (the saved model), *steps to best model* its "
        f"step; final losses are means over the last {LOSS_WINDOW} update steps; *training episodes that "
        "collided* is the share of training episodes a collision ended (mean over seeds). A run *learnt to reach "
        "the goal* if some evaluation reached it in at least half its episodes without a collision.",
        table4(summaries),
        variant_notes(summaries),
        "## Table 5: transfer tests",
        f"{args.episodes} episodes of at most 400 steps per world and run, reset seeds 0 to {args.episodes - 1} "
        "for every agent, safety guard off, best actor of each run. Ours: mean ± std over seeds of each run's "
        "average reward; success (within 0.5 m of the goal at some step) and collision rates pooled over seeds. "
        "The scripted controller (`primitives/forward_to_goal/controller.py`) is the classical baseline: ± is "
        "its std over episodes.",
        table5(tested, transfers, baseline),
        "## Shipped primitives",
        "The versions committed in `exports/` (the best actor of a run each; `primitives show REF` prints the "
        "manifest). The tuned preset's actors normalise their inputs with running statistics of the training world; "
        "the table below gives how far each world's first observations lie from them (mean |z-score| of the "
        "400 lidar inputs over the first observation of 5 episodes):",
        shipped_table(shipped),
        shift_table(shifts, shipped_runs),
        "## Learning curves",
        "![evaluation reward against steps](learning_curves.png)",
        curves_note(summaries, runs.curves, args.out),
        "## Verdict on the thesis's claims",
        "A comparison of TD3 with DDPG is decided only where their means over seeds differ by more than twice "
        "the standard error of the difference; otherwise, or where no run of either learnt it, the claim "
        "*cannot be decided*.",
        verdict(tested, transfers, baseline),
        WHY,
    ])
    (args.out / "forward_to_goal.md").write_text(report + "\n")
    numbers = {"training": [asdict(s) for s in summaries], "curves": runs.curves, "transfer": transfers,
               "baseline": baseline, "shift": shifts}
    (args.out / "forward_to_goal.json").write_text(json.dumps(numbers, indent=1) + "\n")
    print(report)
    print(f"\nwrote {args.out / 'forward_to_goal.md'}, {args.out / 'learning_curves.png'} and "
          f"{args.out / 'forward_to_goal.json'}")

if __name__ == "__main__":
    main()
