"""The layout of a run directory, shared by the learners (who write it) and the exporter (who reads it).

RUN/config.json            resolved config: primitive, algo, preset, seed, steps, every hyperparameter
RUN/status.json            {"state": "running" | "interrupted" | "finished", "step": int}
RUN/metrics/               machine-readable metrics (steps, episodes, evaluations)
RUN/checkpoints/           resumable checkpoints, one per evaluation
RUN/best/actor.pt          the run's actor (``primitives.learners.actor_file`` format): the best-scoring evaluated
                           one, or with ``average_actors_over`` the mean of the evaluated ones' weights
RUN/best/evaluation.json   its evaluation: step, mean_reward, std_reward, episode_rewards, ... (and
                           ``averaged_steps``: the steps of the actors averaged)
RUN/evaluations/           what each evaluation's episodes did (``step-<step>.npz``), for the recording, and
                           with ``keep_evaluated_actors`` the actor it evaluated (``step-<step>.pt``)
RUN/plots/                 PNG curves
RUN/training.rrd           Rerun recording: the scalars and every evaluation's behaviour
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class RunLayout:
    """Paths inside one run directory."""

    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "root", Path(self.root))

    @property
    def config(self) -> Path:
        """``RUN/config.json``."""
        return self.root / "config.json"

    @property
    def status(self) -> Path:
        """``RUN/status.json``."""
        return self.root / "status.json"

    @property
    def metrics(self) -> Path:
        """``RUN/metrics/``."""
        return self.root / "metrics"

    @property
    def checkpoints(self) -> Path:
        """``RUN/checkpoints/``."""
        return self.root / "checkpoints"

    @property
    def best(self) -> Path:
        """``RUN/best/``."""
        return self.root / "best"

    @property
    def best_actor(self) -> Path:
        """``RUN/best/actor.pt``."""
        return self.best / "actor.pt"

    @property
    def best_evaluation(self) -> Path:
        """``RUN/best/evaluation.json``."""
        return self.best / "evaluation.json"

    @property
    def evaluations(self) -> Path:
        """``RUN/evaluations/``."""
        return self.root / "evaluations"

    def evaluation_trace(self, step: int) -> Path:
        """``RUN/evaluations/step-<step>.npz``: the evaluation at training step ``step``."""
        return self.evaluations / f"step-{int(step):09d}.npz"

    def evaluated_actor(self, step: int) -> Path:
        """``RUN/evaluations/step-<step>.pt``: the actor evaluated at step ``step`` (``keep_evaluated_actors``)."""
        return self.evaluations / f"step-{int(step):09d}.pt"

    @property
    def plots(self) -> Path:
        """``RUN/plots/``."""
        return self.root / "plots"

    @property
    def recording(self) -> Path:
        """``RUN/training.rrd``."""
        return self.root / "training.rrd"
