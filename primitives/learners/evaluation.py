"""Deterministic evaluation: the actor without noise for a fixed set of episodes (section 5.1: 10)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from primitives.atomic import atomic_write_json
from primitives.learners.actor_file import save_actor
from primitives.learners.networks import Actor
from primitives.outcome import ArrivalTracker
from primitives.runs.evaluation_trace import EvaluationTracer


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one evaluation (``best/evaluation.json`` holds the best one's ``to_dict``).

    Attributes:
        step: environment steps of training when it ran.
        mean_reward, std_reward: over the episodes' total rewards (sample std, 0 for one episode, as
            ``composer.transfer``'s reward std).
        episode_rewards: each episode's total reward.
        episode_lengths: each episode's steps.
        success_rate: share of episodes that arrived: came to rest within the goal radius and stayed
            (``primitives.outcome.ArrivalTracker``, on ``info["finish_error"]`` and ``info["settled"]``, the
            objective's finish rule, else ``info["goal_distance"]`` and ``info["speed"]``); an env without
            those reports falls back to ``info["goal_reached"]`` at some step.
        collision_rate: share of episodes with a collision (``info["collided"]``).
        pass_through_rate: share that entered the goal radius without arriving.
        mean_final_distance: mean distance to the goal at the episodes' ends (m; NaN without it).
        seeds: the reset seed of each episode (the same at every evaluation of a run).
    """

    step: int
    mean_reward: float
    std_reward: float
    episode_rewards: list[float]
    episode_lengths: list[int]
    success_rate: float
    collision_rate: float
    seeds: list[int]
    pass_through_rate: float = 0.0
    mean_final_distance: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return asdict(self)


def evaluation_seeds(seed: int, episodes: int) -> list[int]:
    """The reset seeds of every evaluation of a run with ``seed`` (every learner's, so runs compare)."""
    return np.random.SeedSequence(seed, spawn_key=(3,)).generate_state(episodes).tolist()


def evaluate(actor: Actor, env: gym.Env, seeds: list[int], step: int,
             tracer: EvaluationTracer | None = None) -> Evaluation:
    """Run ``actor`` deterministically for one episode per reset seed in ``seeds``.

    A ``tracer`` keeps what the episodes did (paths, the first in full) for the training recording.
    """
    rewards, lengths, successes, collisions, passes, finals = [], [], [], [], [], []
    radius = finish_radius(env)
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        total, length, reached = 0.0, 0, False
        tracker = ArrivalTracker(radius)
        if tracer is not None:
            tracer.begin(env, int(seed), obs)
        while True:
            with torch.no_grad():
                action = actor(torch.as_tensor(obs).unsqueeze(0))[0].numpy()
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            length += 1
            reached = reached or bool(info.get("goal_reached", False))
            tracker.update(float(info.get("finish_error", info.get("goal_distance", np.nan))),
                           float(info.get("speed", np.nan)), bool(info.get("collided", False)), info.get("settled"))
            if tracer is not None:
                tracer.observe(env, obs, float(reward), info)
            if terminated or truncated:
                break
        measured = "goal_distance" in info and "speed" in info
        if tracer is not None:
            tracer.end(env, tracker.outcome if measured else ("arrived" if reached else "short"))
        rewards.append(total)
        lengths.append(length)
        successes.append(tracker.arrived if measured else reached)
        passes.append(measured and tracker.outcome == "passed-through")
        collisions.append(tracker.collided)
        finals.append(tracker.final_distance)
    return Evaluation(
        step=int(step),
        mean_reward=float(np.mean(rewards)),
        std_reward=float(np.std(rewards, ddof=1)) if len(rewards) > 1 else 0.0,
        episode_rewards=rewards,
        episode_lengths=lengths,
        success_rate=float(np.mean(successes)),
        collision_rate=float(np.mean(collisions)),
        seeds=[int(s) for s in seeds],
        pass_through_rate=float(np.mean(passes)),
        mean_final_distance=float(np.mean(finals)),
    )


def finish_radius(env) -> float:
    """The tolerance of ``env``'s finish rule: its objective's ``finish_tolerance``, else its goal radius."""
    unwrapped = getattr(env, "unwrapped", env)
    tolerance = getattr(getattr(unwrapped, "objective", None), "finish_tolerance", None)
    return float(tolerance if tolerance is not None else getattr(unwrapped, "goal_radius", 0.5))



def evaluate_traced(actor: Actor, env: gym.Env, seeds: list[int], step: int,
                    trace_path: Path | None = None) -> Evaluation:
    """``evaluate``, and with ``trace_path`` the episodes' trace saved there for the training recording."""
    tracer = EvaluationTracer() if trace_path is not None else None
    result = evaluate(actor, env, seeds, step, tracer)
    if tracer is not None:
        tracer.finish(step).save(Path(trace_path))
    return result


def is_better(result: dict, best: dict | None, select_by: str = "reward") -> bool:
    """Whether the evaluation ``result`` (an ``Evaluation.to_dict``) beats ``best`` under the rule ``select_by``.

    ``reward``: a higher mean reward. ``arrive``: a higher arrive rate less collision rate, a tie broken by
    the mean reward: an actor that arrives in more of the evaluation's episodes is kept even where
    another scores more on a reward that pays for speed. ``arrive-latest``: the same arrive score, a tie
    going to ``result`` (evaluations come in step order, so the latest of the tied actors is kept): once
    the actors arrive in every evaluation episode they can, the mean reward of ten episodes differs between
    them by less than its own spread, and picking by it kept actors that the later ones improved on.
    """
    if best is None:
        return True

    def arrive(evaluation: dict) -> float:
        return evaluation["success_rate"] - evaluation["collision_rate"]

    if select_by == "arrive":
        return (arrive(result), result["mean_reward"]) > (arrive(best), best["mean_reward"])
    if select_by == "arrive-latest":
        return arrive(result) >= arrive(best)
    return result["mean_reward"] > best["mean_reward"]


def record_evaluation(result: Evaluation, actor: Actor, layout, metrics, best: dict | None,
                      keep_actor: bool = False, select_by: str = "reward") -> dict | None:
    """Log ``result`` to ``evaluations.csv`` and keep ``actor`` in ``best/`` if it beats ``best``; the new best.

    Both trainers keep their best actor by the rule ``select_by`` (``is_better``; by default the highest
    mean evaluation reward so far). With ``keep_actor`` every evaluated actor is kept as well
    (``layout.evaluated_actor(step)``).
    """
    if keep_actor:
        layout.evaluations.mkdir(parents=True, exist_ok=True)
        save_actor(actor, layout.evaluated_actor(result.step))
    is_best = is_better(result.to_dict(), best, select_by)
    rewards = result.episode_rewards
    metrics.log(
        "evaluations", result.step, result.mean_reward, result.std_reward, min(rewards), max(rewards),
        result.success_rate, result.collision_rate, float(np.mean(result.episode_lengths)), is_best,
    )
    if not is_best:
        return best
    save_actor(actor, layout.best_actor)
    atomic_write_json(layout.best_evaluation, result.to_dict())
    return result.to_dict()


def record_average(result: Evaluation, actor: Actor, steps: list[int], layout) -> dict:
    """Keep the averaged ``actor`` (of the actors evaluated at ``steps``) in ``best/``, whatever it scored.

    With ``average_actors_over`` the run's actor is the average, not the best-scoring evaluated actor:
    ``best/evaluation.json`` holds its ``result`` and ``averaged_steps``. Returns that dict.
    """
    save_actor(actor, layout.best_actor)
    record = {**result.to_dict(), "averaged_steps": [int(step) for step in steps]}
    atomic_write_json(layout.best_evaluation, record)
    return record
