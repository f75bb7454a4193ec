"""The off-policy loop TD3 and DDPG share: collect, update, evaluate, checkpoint, resume.

Each environment step ``t``:

1. act: during the first ``learning_starts`` steps the warm-up policy (``warmup``: uniformly
   random, or the primitive's scripted baseline plus the exploration noise), then the actor plus
   Gaussian noise of std ``exploration_noise`` (``CorrelatedGaussianNoise``: correlated over time
   when ``noise_theta`` < 1, restarted at each episode start), clipped to [-1, 1];
2. update: once ``t >= learning_starts``, one update on a batch sampled from the transitions
   stored before step ``t``, ``prior_fraction`` of it from the warm-up's, labelled with the scripted
   baseline's own actions when ``prior_bc_weight`` > 0 (the reference TD3
   samples after storing ``t``; sampling first lets the env step and the update be independent,
   and differs only in the newest transition);
3. step the env and store the transition (termination and truncation apart).

With ``normalize_obs``, the running observation statistics are updated with each finished
episode's observations, all at once.

Every ``eval_every`` steps the actor is evaluated on its own env (fixed episode seeds, apart from
training's) and the best actor so far is saved to ``best/``. With ``async_env`` a copy of the actor is
evaluated in a child process (``EvaluationWorker``) while training goes on, and recorded when its result
comes: the same numbers, the evaluations off the training's core.

Episode-boundary rule (what makes resume exact): a checkpoint is written at the first episode end
after each evaluation is recorded, never mid-episode nor with an evaluation still running, so it
holds no episode in progress: the next step of a straight run and of a resumed one both start a new
episode, from the env's restored ``np_random``. A resumed run rebuilds the envs, restores every
random stream, the networks, the optimisers and the replay buffer, drops metric rows past the
checkpoint, and repeats the steps after it exactly. The final checkpoint, at ``total_steps``, may be
mid-episode: resuming from it only finishes the run (status, plots, recording), as after a kill
just after it was written.

What surrounds the steps (the run directory's lock, status, signals, the report) is
``primitives.runs.lifecycle``'s, shared with PPO.
"""

from __future__ import annotations

import copy
import random
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from primitives.atomic import atomic_write_json
from primitives.learners.averaging import ActorAverage, first_averaged_step
from primitives.learners.buffer import ReplayBuffer
from primitives.learners.checkpoint import (
    capture_rng,
    load_latest_checkpoint,
    load_replay,
    read_source_networks,
    restore_rng,
    save_checkpoint,
)
from primitives.learners.config import RunConfig
from primitives.learners.demonstrator import make_demonstrator
from primitives.learners.env_worker import LocalEnv, SubprocessEnv, make_run_env
from primitives.learners.eval_worker import EvaluationWorker
from primitives.learners.evaluation import (
    Evaluation,
    evaluate,
    evaluate_traced,
    evaluation_seeds,
    record_average,
    record_evaluation,
)
from primitives.learners.networks import Actor
from primitives.learners.noise import CorrelatedGaussianNoise
from primitives.learners.resolve import build_algorithm
from primitives.learners.shields import NoShield
from primitives.registry import get_spec
from primitives.runs.layout import RunLayout
from primitives.runs.lifecycle import RunLock, claim_new_run, claim_run, finish_report, lifecycle
from primitives.runs.metrics import MetricsLog
from primitives.runs.recording import LiveRecording
from primitives.runs.status import read_resumable_config, write_status

AVERAGE_WINDOW = 100
"""Episodes in the ``average_reward`` of ``episodes.csv``."""


@dataclass
class _EpisodeTally:
    reward: float = 0.0
    length: int = 0
    goal_reached: bool = False
    collided: bool = False

    def add(self, reward: float, goal_reached: bool, collided: bool) -> None:
        """Count one step."""
        self.reward, self.length = self.reward + reward, self.length + 1
        self.goal_reached, self.collided = self.goal_reached or goal_reached, self.collided or collided


class OffPolicyTrainer:
    """One run of the shared loop; build it with ``create`` (a new run) or ``resume`` (an old one).

    A config with ``num_envs`` > 1 (or ``updates_per_step`` other than 1) builds the many-car
    ``primitives.learners.fleet_loop.FleetTrainer`` instead.

    With ``async_env`` the training env steps in a child process while the update runs, and the
    evaluations run in another while training goes on (same results, faster on two or more cores);
    the evaluations' process is spawned, so a script that trains this way needs multiprocessing's
    ``if __name__ == "__main__":`` guard.
    Building one seeds python's, numpy's and torch's global generators with the run's seed (and a
    resume puts back their checkpointed states).
    """

    replays_episodes = False
    """Whether a checkpoint may hold episodes in progress, replayed on resume (``FleetTrainer``)."""

    def __init__(self, config: RunConfig, run_dir: str | Path, *, async_env: bool = False) -> None:
        self.config, self.layout, self.hp = config, RunLayout(Path(run_dir)), config.hyperparameters
        hp, spec = self.hp, get_spec(config.primitive)
        if spec.action_low != (-1.0,) * len(spec.action_low) or spec.action_high != (1.0,) * len(spec.action_high):
            raise ValueError(f"{spec.name}'s actions span {spec.action_low}..{spec.action_high}; learners need [-1, 1]")
        random.seed(hp.seed)
        np.random.seed(hp.seed)
        torch.manual_seed(hp.seed)
        self.eval_env = make_run_env(config)  # first: a bad env argument fails here, in this process
        self.env = self._build_env(config, async_env)
        self.action_dim = len(spec.action_low)
        self.algorithm = build_algorithm(config.algo, spec.obs_size, self.action_dim, hp)
        if hp.init_from:
            kept = self.algorithm.load_networks(read_source_networks(hp.init_from))
            print(f"warm start from {hp.init_from}; kept their own initialisation (shapes differ): "
                  f"{', '.join(kept) or 'none'}")
        self.average = None
        """The running mean of the evaluated actors (``average_actors_over``), or None."""
        if hp.average_actors_over > 0.0:
            start = first_averaged_step(hp.average_actors_over, hp.total_steps)
            self.average = ActorAverage(self.algorithm.actor, start)
        self.rng = np.random.default_rng(np.random.SeedSequence(hp.seed, spawn_key=(1,)))
        self.buffer = ReplayBuffer(
            hp.buffer_size, spec.obs_size, self.action_dim, np.random.SeedSequence(hp.seed, spawn_key=(2,))
        )
        self.eval_seeds = evaluation_seeds(hp.seed, hp.eval_episodes)
        self.evaluator = EvaluationWorker(config, self.eval_seeds) if async_env else None
        self.metrics = MetricsLog(self.layout.metrics)
        self.step = self.episode = self.checkpoint_step = 0
        self.recent: deque[float] = deque(maxlen=AVERAGE_WINDOW)
        self.best: dict[str, Any] | None = None
        self.last_evaluation: dict[str, Any] | None = None
        self.chunks: list[str] = []
        self.seeded = False
        self.checkpoint_due = False
        self._obs: np.ndarray | None = None
        self._episode = _EpisodeTally()
        self._episode_obs: list[np.ndarray] = []
        self.noise = CorrelatedGaussianNoise(hp.exploration_noise, hp.noise_theta, self.action_dim, self.rng)
        self.baseline = None
        self.lock: RunLock | None = None
        self.live: LiveRecording | None = None
        """Where the run streams as it trains (``primitives train --viewer``), or None."""
        self.trace_evaluations = True
        """Keep what each evaluation's episodes did (``RUN/evaluations``) for the recording."""
        if hp.warmup == "scripted":
            if spec.baseline is None:
                raise ValueError(f"warmup 'scripted' needs a scripted baseline, and {spec.name!r} has none; "
                                 "use warmup 'random'")
            self.baseline = make_demonstrator(spec.baseline, hp.demonstrator)

    # -- building ------------------------------------------------------------------------------
    @classmethod
    def create(cls, config: RunConfig, run_dir: str | Path, *, async_env: bool = False) -> OffPolicyTrainer:
        """A new run in ``run_dir``, which must not hold one already; writes ``config.json``."""
        layout = RunLayout(Path(run_dir))
        lock = claim_new_run(layout)
        try:
            trainer = _trainer_class(cls, config)(config, layout.root, async_env=async_env)
        except BaseException:
            lock.abandon()
            raise
        trainer.lock = lock
        atomic_write_json(layout.config, config.to_dict())
        return trainer

    @classmethod
    def resume(cls, run_dir: str | Path, *, async_env: bool = False) -> OffPolicyTrainer:
        """The run in ``run_dir``, restored from its newest checkpoint (or restarted if it has none)."""
        layout = RunLayout(Path(run_dir))
        lock = claim_run(layout)
        trainer = None
        try:
            config = read_resumable_config(layout, RunConfig)
            blob = load_latest_checkpoint(layout, config.to_dict())
            trainer = _trainer_class(cls, config)(config, layout.root, async_env=async_env)
            trainer.lock = lock
            if blob is not None:
                trainer._restore(blob)
            trainer.metrics.truncate(trainer.step)
        except BaseException:
            if trainer is not None:
                trainer.close()
            lock.release()
            raise
        return trainer

    def _restore(self, blob: dict[str, Any]) -> None:
        if blob["in_episode"] and blob["step"] < self.hp.total_steps:
            raise ValueError(f"checkpoint at step {blob['step']} was taken mid-episode; it cannot be resumed")
        self.algorithm.load_state_dict(blob["algorithm"])
        self.chunks = load_replay(self.layout, blob, self.buffer)
        restore_rng(blob["rng"], self._streams())
        self._set_env_rng_state(blob["rng"]["env"])
        self.step = self.checkpoint_step = int(blob["step"])
        loop = blob["loop"]
        self.episode, self.seeded = int(loop["episode"]), bool(loop["seeded"])
        self.recent.extend(loop["recent"])
        self.best, self.last_evaluation = loop["best"], loop["last_evaluation"]
        if self.average is not None:
            self.average.load_state_dict(loop["average"])

    def _streams(self) -> dict[str, np.random.Generator]:
        return {"loop": self.rng}

    def _build_env(self, config: RunConfig, async_env: bool) -> Any:
        """The env the loop collects from (in a child process with ``async_env``)."""
        return SubprocessEnv(config) if async_env else LocalEnv(config)

    def _env_rng_state(self) -> Any:
        return self.env.rng_state()

    def _set_env_rng_state(self, state: Any) -> None:
        self.env.set_rng_state(state)

    def _evaluation_due(self) -> bool:
        return self.step % self.hp.eval_every == 0

    def _checkpoint_allowed(self) -> bool:
        """The episode-boundary rule: no episode in progress."""
        return self._obs is None

    def _extra_loop_state(self) -> dict[str, Any]:
        return {}

    # -- the loop ------------------------------------------------------------------------------
    def run(self, *, progress: bool = True, callback: Callable[[OffPolicyTrainer], None] | None = None) -> dict:
        """Train to ``total_steps``; returns the best evaluation. Ctrl-C or SIGTERM: status ``interrupted``.

        ``callback(trainer)`` runs after every step (tests use it to interrupt a run).
        """
        hp = self.hp
        with lifecycle(self, hp.torch_threads):
            bar = tqdm(total=hp.total_steps, initial=self.step, unit="step", disable=not progress, dynamic_ncols=True)
            try:
                while self.step < hp.total_steps:
                    self._train_step()
                    if self._evaluation_due():
                        self._evaluate()
                    self._record_finished_evaluations()
                    if self.checkpoint_due and not self._evaluations_running() and self._checkpoint_allowed():
                        self._checkpoint()
                    if progress:
                        self._show(bar)
                    if callback is not None:
                        callback(self)
                self._record_finished_evaluations(wait=True)
                if self.last_evaluation is None or self.last_evaluation["step"] != self.step:
                    self._evaluate()
                    self._record_finished_evaluations(wait=True)
                if self.average is not None and "averaged_steps" not in (self.best or {}):
                    self._adopt_average()
                if self.checkpoint_due or self.checkpoint_step != self.step:
                    self._checkpoint()
            finally:
                bar.close()
                self.close()
        return dict(self.best or {})

    def close(self) -> None:
        """Release both envs, the live recording and the run directory (the run cannot continue after this)."""
        self.env.close()
        self.eval_env.close()
        if self.evaluator is not None:
            self.evaluator.close()
        if self.live is not None:
            self.live.close()
        if self.lock is not None:
            self.lock.release()

    def _train_step(self) -> None:
        hp = self.hp
        if self._obs is None:
            self._obs = self.env.reset(seed=None if self.seeded else hp.seed)
            self.seeded, self._episode, self._episode_obs = True, _EpisodeTally(), []
            self.noise.reset()
        obs = self._obs
        self._episode_obs.append(obs)
        action = self._act(obs)
        self.env.step_async(self._shield(obs[None], action[None])[0])
        losses = self._update() if self.step >= hp.learning_starts else None
        next_obs, reward, terminated, truncated, info = self.env.step_wait()
        self.buffer.add(obs, action, reward, next_obs, terminated, truncated)
        self.step += 1
        self.metrics.log("steps", self.step, self.episode, reward, *_loss_values(losses))
        self._episode.add(reward, info["goal_reached"], info["collided"])
        self._obs = next_obs
        if terminated or truncated:
            self._end_episode(self._episode, self._episode_obs, terminated, truncated)
            self._obs = None

    def _update(self) -> Any:
        """One update on a batch sampled from the stored transitions (the prior labelled first, once)."""
        hp = self.hp
        if hp.prior_bc_weight > 0.0 and self.buffer.demonstrations is None:
            self._label_prior()
        return self.algorithm.update(self.buffer.sample(hp.batch_size, hp.learning_starts, hp.prior_fraction))

    def _end_episode(self, ep: _EpisodeTally, observations: list[np.ndarray], terminated: bool,
                     truncated: bool) -> None:
        """Log a finished episode and feed its observations to the actor's running normalisation."""
        self.recent.append(ep.reward)
        average = float(np.mean(self.recent))
        row = (ep.length, ep.reward, average, terminated, truncated, ep.goal_reached, ep.collided)
        self.metrics.log("episodes", self.episode, self.step, *row)
        self.algorithm.actor.update_normalizer(torch.from_numpy(np.stack(observations)))
        self.episode += 1

    def _label_prior(self) -> None:
        """The baseline's own actions at the warm-up's observations, for ``prior_bc_weight``.

        Recomputed on resume: the baseline is deterministic, so no checkpoint holds them.
        """
        rows = self.hp.learning_starts
        self.buffer.label_prior(self.baseline.act(self.buffer.obs[:rows]))

    def _act(self, obs: np.ndarray) -> np.ndarray:
        if self.step < self.hp.learning_starts:
            if self.baseline is None:
                return self.rng.uniform(-1.0, 1.0, self.action_dim).astype(np.float32)
            action = np.asarray(self.baseline.act(obs), dtype=np.float64)
        else:
            with torch.no_grad():
                action = self.algorithm.actor.unshielded(torch.from_numpy(obs).unsqueeze(0))[0].numpy()
        return np.clip(action + self.noise(), -1.0, 1.0).astype(np.float32)

    def _shield(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The actions ``(n, action_dim)`` the env steps with: ``actions`` through the actor's shield.

        ``actions`` are what the replay keeps; without a shield (``primitives.learners.shields``) they are stepped as
        they are.
        """
        if isinstance(self.algorithm.actor.shield, NoShield):
            return actions
        with torch.no_grad():
            return self.algorithm.actor.shield(torch.from_numpy(obs), torch.from_numpy(actions)).numpy()

    def _evaluate(self) -> None:
        """Evaluate the actor of this step: here, or handed to the evaluation worker with a copy of it."""
        trace = self.layout.evaluation_trace(self.step) if self.trace_evaluations else None
        if self.average is not None:
            self.average.add(self.algorithm.actor, self.step)
        if self.evaluator is not None:
            self.evaluator.submit(copy.deepcopy(self.algorithm.actor), self.step, trace)
            return
        result = evaluate_traced(self.algorithm.actor, self.eval_env, self.eval_seeds, self.step, trace)
        self._record(result, self.algorithm.actor)

    def _record_finished_evaluations(self, wait: bool = False) -> None:
        """Record what the evaluation worker has finished (all it was given, with ``wait``)."""
        if self._evaluations_running():
            for result, actor in self.evaluator.results(wait):
                self._record(result, actor)

    def _evaluations_running(self) -> bool:
        return self.evaluator is not None and self.evaluator.pending > 0

    def _record(self, result: Evaluation, actor: Actor) -> None:
        self.best = record_evaluation(result, actor, self.layout, self.metrics, self.best,
                                      self.hp.keep_evaluated_actors, self.hp.select_by)
        self.last_evaluation = result.to_dict()
        self.checkpoint_due = True

    def _adopt_average(self) -> None:
        """Make the averaged actor the run's actor, evaluated on the same episodes as every other."""
        result = evaluate(self.average.actor, self.eval_env, self.eval_seeds, self.step)
        self.best = record_average(result, self.average.actor, self.average.steps, self.layout)
        self.checkpoint_due = True

    def _checkpoint(self) -> None:
        self.metrics.flush()
        payload = {
            "config": self.config.to_dict(),
            "step": self.step,
            "in_episode": self._obs is not None and not self.replays_episodes,
            "algorithm": self.algorithm.state_dict(),
            "rng": {**capture_rng(self._streams()), "env": self._env_rng_state()},
            "loop": {
                "episode": self.episode,
                "seeded": self.seeded,
                "recent": list(self.recent),
                "best": self.best,
                "last_evaluation": self.last_evaluation,
                **({"average": self.average.state_dict()} if self.average is not None else {}),
                **self._extra_loop_state(),
            },
        }
        self.chunks = save_checkpoint(self.layout, payload, self.buffer, self.chunks, self.hp.keep_checkpoints)
        self.checkpoint_step, self.checkpoint_due = self.step, False
        write_status(self.layout, "running", self.checkpoint_step)
        if self.live is not None:
            self.live.update(self.layout)

    def _show(self, bar: tqdm) -> None:
        if self.step % 50 and self.step != self.hp.total_steps:
            return
        bar.update(self.step - bar.n)
        postfix = {"episode_reward": f"{self.recent[-1]:.1f}" if self.recent else "-"}
        postfix["best_eval"] = f"{self.best['mean_reward']:.1f}" if self.best else "-"
        bar.set_postfix(postfix, refresh=False)

    def write_report(self) -> None:
        """Plots and the Rerun recording of the run's metrics."""
        finish_report(self.layout)

def _loss_values(losses: Any) -> tuple[float | None, float | None]:
    """A step's (critic loss, actor loss) for its metrics row; None where there was no update."""
    critic = None if losses is None else losses.critic_loss.item()
    actor = None if losses is None or losses.actor_loss is None else losses.actor_loss.item()
    return critic, actor


def _trainer_class(cls: type[OffPolicyTrainer], config: RunConfig) -> type[OffPolicyTrainer]:
    from primitives.learners.fleet_loop import FleetTrainer, needs_fleet

    return FleetTrainer if cls is OffPolicyTrainer and needs_fleet(config) else cls


def train(
    config: RunConfig,
    run_dir: str | Path,
    *,
    progress: bool = True,
    callback: Callable | None = None,
    async_env: bool = False,
) -> dict:
    """Train a new run of ``config`` into ``run_dir``; returns its best evaluation (``best/evaluation.json``)."""
    trainer = OffPolicyTrainer.create(config, run_dir, async_env=async_env)
    return trainer.run(progress=progress, callback=callback)


def resume(
    run_dir: str | Path, *, progress: bool = True, callback: Callable | None = None, async_env: bool = False
) -> dict:
    """Continue the run in ``run_dir`` from its newest checkpoint to its ``total_steps``."""
    return OffPolicyTrainer.resume(run_dir, async_env=async_env).run(progress=progress, callback=callback)
