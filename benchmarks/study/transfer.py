"""Transfer tests of every run's best actor and of the scripted baseline, cached per run, and input shift."""

from __future__ import annotations

import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .gather import Archive, Runs, Study, TrainingSummary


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


def physics_fingerprint(study: Study) -> str:
    """A digest of a fixed drive through every world: cached transfer results count only while it is unchanged.

    The drive goes on through collisions (an ended episode's observations are still the simulator's).
    """
    import hashlib

    from primitives import get_spec

    make_env = get_spec(study.primitive).make_env
    digest = hashlib.sha256()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (100, 2)).astype(np.float32)
    for world in study.worlds:
        env = make_env(world)
        for seed in (0, 1):  # the second episode runs on a used simulator
            digest.update(env.reset(seed=seed)[0].tobytes())
            for action in actions:
                digest.update(env.step(action)[0].tobytes())
        env.close()
    return digest.hexdigest()[:16]


def transfer_config(worlds: tuple[str, ...], episodes: int):
    from composer.transfer import TransferConfig

    return TransferConfig(worlds, episodes, 0, 400, False, 0)


def transfer_key(worlds: tuple[str, ...], episodes: int, best_step: int, physics: str) -> dict:
    """What a stored transfer result must match to stand for a new test of the same actor."""
    config = json.loads(json.dumps(asdict(transfer_config(worlds, episodes))))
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


def transfer_job(job: tuple[str, tuple[str, ...], str, str, int, int, str]) -> dict:
    """Transfer tests of one run's best actor (or ``"scripted"``); cached in ``<dir>/transfer/``."""
    import torch

    from composer.skill import Skill, scripted_skill
    from composer.transfer import evaluate
    from primitives import get_spec
    from primitives.export.manifest import goal_feature_kind

    torch.set_num_threads(1)  # one small actor per step: more threads only contend with the other job
    primitive, worlds, directory, kind, episodes, best_step, physics = job
    cache = Path(directory) / "transfer" / "transfer.json"
    key = transfer_key(worlds, episodes, best_step, physics)
    if cache.is_file() and still_valid(cached := json.loads(cache.read_text()), key):
        return cached
    if kind == "scripted":
        skill = scripted_skill(primitive)
    else:
        spec = get_spec(primitive)
        config = json.loads((Path(directory) / "config.json").read_text())
        skill = Skill(primitive, Path(directory).name, BestActor(Path(directory) / "best" / "actor.pt"),
                      kind.upper(), spec.initiation, spec.success, goal_feature=goal_feature_kind(spec, config))
    started = time.perf_counter()
    report = evaluate([skill], transfer_config(worlds, episodes))
    data = report.to_dict() | {"best_step": best_step, "physics": physics, "seconds": time.perf_counter() - started}
    data.pop("episodes")
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps(data, indent=1))
    return data


def transfer_results(study: Study, presets: list[TrainingSummary], runs: Runs, archive: Archive, runs_root: Path,
                     episodes: int, workers: int) -> tuple[dict[str, dict], dict, list[str]]:
    """Transfer results of each run and of the scripted baseline: ``(per run, baseline, untested runs)``.

    A run whose directory is here is tested (or its directory's cache reused); one whose directory is
    gone keeps its archived result while that still matches the simulator and the test settings, and
    is untested otherwise.
    """
    physics, worlds = physics_fingerprint(study), study.worlds
    transfers, jobs, untested = {}, [], []
    for s in presets:
        if s.name in runs.directories:
            directory = str(runs.directories[s.name])
            jobs.append((study.primitive, worlds, directory, s.algo, episodes, s.best_step, physics))
        elif still_valid(archive.transfers.get(s.name), transfer_key(worlds, episodes, s.best_step, physics)):
            transfers[s.name] = archive.transfers[s.name]
        else:
            untested.append(s.name)
    archived = len(transfers)
    baseline = archive.baseline if still_valid(archive.baseline, transfer_key(worlds, episodes, 0, physics)) else None
    baseline_job = [] if baseline else [(study.primitive, worlds, str(runs_root / "baseline-scripted"), "scripted",
                                         episodes, 0, physics)]
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(transfer_job, jobs + baseline_job))
    transfers |= {Path(job[2]).name: result for job, result in zip(jobs, results[:len(jobs)], strict=True)}
    print(f"transfer tests: {time.perf_counter() - started:.0f} s for {len(jobs + baseline_job)} agents (cached "
          f"results reused); {archived} runs' results taken from the archive")
    return transfers, baseline or results[-1], untested


def input_shift(study: Study, actor_path: Path, episodes: int = 5) -> dict[str, float] | None:
    """Mean |z-score| of the lidar inputs at the first step of each world under the actor's normaliser.

    How far a world's observations lie from the training data the actor was normalised on; None
    for an actor without a normaliser or with an observation encoder.
    """
    from rsl_rl.modules import EmpiricalNormalization

    from envs import OBS_LAYOUT
    from primitives import get_spec
    from primitives.learners.actor_file import load_actor

    actor = load_actor(actor_path)
    normalizer = actor.normalizer
    if not isinstance(normalizer, EmpiricalNormalization) or actor.encoder_name != "identity":
        return None  # no normaliser, or one over encoded features rather than the lidar's raw values
    mean, std = normalizer.mean.numpy(), normalizer.std.numpy()
    lidar = np.r_[OBS_LAYOUT["lidar_hit_fraction"], OBS_LAYOUT["lidar_hit_point"]]
    shift = {}
    for world in study.worlds:
        env = get_spec(study.primitive).make_env(world)
        try:
            first = np.stack([env.reset(seed=k)[0] for k in range(episodes)])
        finally:
            env.close()
        shift[world] = float(np.abs((first[:, lidar] - mean[lidar]) / (std[lidar] + 1e-8)).mean())
    return shift
