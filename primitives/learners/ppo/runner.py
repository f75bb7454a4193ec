"""PPO training: rsl-rl-lib's ``OnPolicyRunner`` on N copies of a world, writing the shared run directory.

A run alternates evaluations and training chunks. It evaluates the deterministic actor (the
Gaussian's mean, ``to_actor``) on the eval seeds TD3 and DDPG use and keeps it in ``best/`` when it
beats every earlier evaluation; then ``OnPolicyRunner.learn`` runs ``iterations_per_eval``
iterations and ends with a checkpoint ``checkpoints/model_<iteration>.pt`` (rsl-rl-lib's own format,
loadable by ``OnPolicyRunner.load``, written atomically with its SHA-256 beside it; ``infos`` holds
the trainer's counters).

Metrics go where TD3's go (``primitives.runs``): ``steps.csv`` (every environment step's reward,
plus one row per iteration at its last step with the value loss as ``critic_loss`` and the surrogate
loss as ``actor_loss``), ``episodes.csv``, ``evaluations.csv``, the plots and ``training.rrd``;
rsl-rl-lib's other scalars go to ``metrics/iterations.jsonl`` and its console to
``metrics/rsl_rl.log``.

Resume restores the networks, the optimiser, the normalisers and the counters of the newest
checkpoint; the worlds start new episodes from fresh seeds, so unlike TD3's a resumed run does not
repeat a straight run's numbers exactly (episodes in progress at the checkpoint are dropped).
"""

from __future__ import annotations

import contextlib
import io
import json
import random
import re
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import GaussianDistribution
from rsl_rl.runners import OnPolicyRunner
from tqdm import tqdm

import primitives
from primitives.atomic import atomic_write_json
from primitives.learners.evaluation import evaluate_traced, evaluation_seeds, record_evaluation
from primitives.learners.ppo.iterations import IterationLog
from primitives.learners.ppo.model import ActorMeanModel, to_actor
from primitives.learners.ppo.run_config import PPORunConfig
from primitives.learners.ppo.vec_env import FinishedEpisode, WorldFactory, make_world_vec_env
from primitives.runs.checksum import read_verified, remove_checksummed, write_checksummed
from primitives.runs.layout import RunLayout
from primitives.runs.lifecycle import RunLock, claim_new_run, claim_run, finish_report, lifecycle
from primitives.runs.metrics import MetricsLog, read_metrics
from primitives.runs.recording import LiveRecording
from primitives.runs.status import read_resumable_config, write_status

AVERAGE_WINDOW = 100
"""Episodes in the ``average_reward`` of ``episodes.csv`` (as TD3's)."""
CHECKPOINT = re.compile(r"model_(\d+)\.pt")
"""rsl-rl-lib's checkpoint names, ``model_<iteration>.pt``."""


def learning_iteration(completed: int) -> int | None:
    """The ``current_learning_iteration`` that makes the next ``learn`` run iteration ``completed`` first.

    rsl-rl-lib 6 keeps there the index of the last finished iteration (None before the first) and
    starts ``learn`` after it.
    """
    return completed - 1 if completed else None


class _Runner(OnPolicyRunner):
    """``OnPolicyRunner`` whose checkpoints are written atomically, with the trainer's counters in ``infos``."""

    before_checkpoint: Callable[[int], dict[str, Any]]
    """``before_checkpoint(iterations_done) -> infos``: flushes the trainer's metrics, returns its counters."""

    def save(self, path: str, infos: dict | None = None) -> None:
        """rsl-rl-lib's format (``alg.save()``, ``iter``, ``infos``), atomically, with its SHA-256 beside it."""
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        # learn() saves right after finishing iteration ``current_learning_iteration``
        saved["infos"] = {**self.before_checkpoint(self.current_learning_iteration + 1), **(infos or {})}
        data = io.BytesIO()
        torch.save(saved, data)
        write_checksummed(path, data.getvalue())
        self.logger.save_model(path, self.current_learning_iteration)


class PPOTrainer:
    """One PPO run; build it with ``create`` (a new run) or ``resume`` (an interrupted one), then ``run``.

    The same surface as ``OffPolicyTrainer``: ``layout``, ``config``, ``hp``, ``step`` and
    ``checkpoint_step`` (environment steps), ``run(progress=..., callback=...)``.
    """

    def __init__(self, config: PPORunConfig, run_dir: str | Path, *, resuming: bool = False,
                 checkpoint: Path | None = None, lock: RunLock | None = None) -> None:
        self.config, self.layout, self.hp = config, RunLayout(Path(run_dir)), config.hyperparameters
        self.lock = lock
        self.live: LiveRecording | None = None
        """Where the run streams as it trains (``primitives train --viewer``), or None."""
        self.trace_evaluations = True
        """Keep what each evaluation's episodes did (``RUN/evaluations``) for the recording."""
        hp = self.hp
        self.spi = hp.steps_per_iteration
        blob = _load_checkpoint(checkpoint) if checkpoint else None
        infos = blob["infos"] if blob else {"iterations": 0, "episodes": 0, "recent": []}
        self.iterations = int(infos["iterations"])
        self.step = self.checkpoint_step = self.iterations * self.spi
        self.episode, self.recent = int(infos["episodes"]), deque(infos["recent"], maxlen=AVERAGE_WINDOW)
        random.seed(hp.seed + self.iterations)
        np.random.seed(hp.seed + self.iterations)
        torch.manual_seed(hp.seed + self.iterations)
        self.metrics = MetricsLog(self.layout.metrics)
        self.iteration_log = IterationLog(self.layout.metrics, resume_step=self.step if resuming else None)
        self.last_eval_step: int | None = None
        self.best: dict[str, Any] | None = None
        if resuming:
            self.metrics.truncate(self.step)
            evaluated = read_metrics(self.layout.metrics)["evaluations"]["step"]
            self.last_eval_step = int(max(evaluated)) if len(evaluated) else None
            if self.layout.best_evaluation.is_file() and self.layout.best_actor.is_file():
                self.best = json.loads(self.layout.best_evaluation.read_text(encoding="utf-8"))
        self.eval_seeds = evaluation_seeds(hp.seed, hp.eval_episodes)
        self.env = make_world_vec_env(
            config.primitive, hp.num_envs, world=config.world, max_episode_steps=config.max_episode_steps,
            seed=hp.seed + 7919 * self.iterations, vectorization=hp.vector_kind(), env_kwargs=config.env_kwargs,
            listener=self._on_step,
        )
        self.eval_env = WorldFactory(config.primitive, config.world, config.max_episode_steps, config.env_kwargs)()
        cfg = hp.runner_cfg(ActorMeanModel, GaussianDistribution, PPO, MLPModel)
        cfg["logger"] = {"class_name": self.iteration_log.writer_factory(self.spi, self._on_iteration)}
        self.layout.metrics.mkdir(parents=True, exist_ok=True)
        with self._console():
            self.runner = _Runner(self.env, cfg, log_dir=str(self.layout.checkpoints), device="cpu")
        self.runner.before_checkpoint = self._before_checkpoint
        self.runner.add_git_repo_to_log(primitives.__file__)
        if blob:
            self.runner.alg.load(blob, None, strict=True)
        self.runner.current_learning_iteration = learning_iteration(self.iterations)
        self._bar: tqdm | None = None
        self._callback: Callable[[PPOTrainer], None] | None = None

    # -- building ------------------------------------------------------------------------------
    @classmethod
    def create(cls, config: PPORunConfig, run_dir: str | Path) -> PPOTrainer:
        """A new run in ``run_dir``, which must not hold one already; writes ``config.json``."""
        layout = RunLayout(Path(run_dir))
        lock = claim_new_run(layout)
        try:
            atomic_write_json(layout.config, config.to_dict())
            return cls(config, layout.root, lock=lock)
        except BaseException:
            lock.abandon()
            raise

    @classmethod
    def resume(cls, run_dir: str | Path) -> PPOTrainer:
        """The run in ``run_dir``, restored from its newest checkpoint (or restarted if it has none)."""
        layout = RunLayout(Path(run_dir))
        lock = claim_run(layout)
        try:
            config = read_resumable_config(layout, PPORunConfig)
            found = sorted((int(m.group(1)), p) for p in layout.checkpoints.glob("model_*.pt")
                           if (m := CHECKPOINT.fullmatch(p.name)))
            return cls(config, layout.root, resuming=True, checkpoint=found[-1][1] if found else None, lock=lock)
        except BaseException:
            lock.release()
            raise

    # -- the loop ------------------------------------------------------------------------------
    def run(self, *, progress: bool = True, callback: Callable[[PPOTrainer], None] | None = None) -> dict:
        """Train to ``total_steps``; returns the best evaluation. Ctrl-C or SIGTERM: status ``interrupted``.

        ``callback(trainer)`` runs after every iteration (tests use it to interrupt a run).
        """
        hp = self.hp
        self._callback = callback
        self._bar = tqdm(total=hp.iterations * self.spi, initial=self.step, unit="step", disable=not progress,
                         dynamic_ncols=True)
        with lifecycle(self, hp.torch_threads):
            try:
                while True:
                    if self.last_eval_step is None or self.last_eval_step < self.step:
                        self._evaluate()
                    if self.iterations >= hp.iterations:
                        break
                    with self._console():
                        self.runner.learn(min(hp.iterations_per_eval, hp.iterations - self.iterations))
                    self.runner.current_learning_iteration = learning_iteration(self.iterations)
                    self._prune()
                    write_status(self.layout, "running", self.checkpoint_step)
                    if self.live is not None:
                        self.live.update(self.layout)
            finally:
                self._bar.close()
                self.close()
        return dict(self.best or {})

    def close(self) -> None:
        """Release the worlds, the live recording and the run directory (the run cannot continue after this)."""
        self.env.close()
        self.eval_env.close()
        if self.live is not None:
            self.live.close()
        if self.lock is not None:
            self.lock.release()

    def _on_step(self, rewards: np.ndarray, finished: list[FinishedEpisode]) -> None:
        if self.iteration_log.writer is not None:  # a new rollout began: the last iteration's log is complete
            self.iteration_log.writer.flush()
        base = self.step
        for i, reward in enumerate(rewards):
            self.metrics.log("steps", base + i + 1, self.episode, float(reward), None, None)
        for ep in finished:
            self.recent.append(ep.reward)
            row = (ep.length, ep.reward, float(np.mean(self.recent)), ep.terminated, ep.truncated, ep.goal_reached,
                   ep.collided)
            self.metrics.log("episodes", self.episode, base + ep.world + 1, *row)
            self.episode += 1
        self.step = base + len(rewards)

    def _on_iteration(self, step: int, iteration: int, scalars: dict[str, float]) -> None:
        self.iterations = iteration + 1
        self.metrics.log("steps", step, self.episode, None, scalars.get("Loss/value"), scalars.get("Loss/surrogate"))
        if self._bar is not None:
            self._bar.update(step - self._bar.n)
            best = f"{self.best['mean_reward']:.1f}" if self.best else "-"
            self._bar.set_postfix({"train_reward": f"{scalars.get('Training/mean_reward', float('nan')):.1f}",
                                   "best_eval": best}, refresh=False)
        if self._callback is not None:
            self._callback(self)

    def _before_checkpoint(self, iterations_done: int) -> dict[str, Any]:
        if self.iteration_log.writer is not None:
            self.iteration_log.writer.flush()
        self.metrics.flush()
        self.checkpoint_step = iterations_done * self.spi
        return {"iterations": iterations_done, "steps": self.checkpoint_step, "episodes": self.episode,
                "recent": list(self.recent)}

    def _evaluate(self) -> None:
        actor = to_actor(self.runner.alg.get_policy())
        trace = self.layout.evaluation_trace(self.step) if self.trace_evaluations else None
        result = evaluate_traced(actor, self.eval_env, self.eval_seeds, self.step, trace)
        self.best = record_evaluation(result, actor, self.layout, self.metrics, self.best)
        self.metrics.flush()
        self.last_eval_step = self.step

    def _prune(self) -> None:
        found = sorted((int(m.group(1)), p) for p in self.layout.checkpoints.glob("model_*.pt")
                       if (m := CHECKPOINT.fullmatch(p.name)))
        for _, path in found[: -self.hp.keep_checkpoints]:
            remove_checksummed(path)

    @contextlib.contextmanager
    def _console(self) -> Iterator[None]:
        """rsl-rl-lib prints every iteration; that goes to ``metrics/rsl_rl.log``, not the terminal."""
        with (self.layout.metrics / "rsl_rl.log").open("a", encoding="utf-8") as log, contextlib.redirect_stdout(log):
            yield

    def write_report(self) -> None:
        """Plots and the Rerun recording of the run's metrics."""
        self.metrics.flush()
        finish_report(self.layout)

def _load_checkpoint(path: Path) -> dict[str, Any]:
    try:
        blob = torch.load(io.BytesIO(read_verified(path)), map_location="cpu", weights_only=True)
        _ = blob["actor_state_dict"], blob["iter"], blob["infos"]["iterations"], blob["infos"]["episodes"]
    except Exception as error:  # torch raises many types for a damaged file
        raise ValueError(
            f"checkpoint {path} is corrupt or not a PPO checkpoint ({error!r}); move it away to resume from an "
            "older one"
        ) from error
    return blob


def train_ppo(config: PPORunConfig, run_dir: str | Path, *, progress: bool = True,
              callback: Callable | None = None) -> dict:
    """Train a new PPO run of ``config`` into ``run_dir``; returns its best evaluation (``best/evaluation.json``)."""
    return PPOTrainer.create(config, run_dir).run(progress=progress, callback=callback)


def resume_ppo(run_dir: str | Path, *, progress: bool = True, callback: Callable | None = None) -> dict:
    """Continue the PPO run in ``run_dir`` from its newest checkpoint to its ``total_steps``."""
    return PPOTrainer.resume(run_dir).run(progress=progress, callback=callback)
