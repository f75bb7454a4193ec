"""The layout of a run directory, shared by the learners (who write it) and the exporter (who reads it).

RUN/config.json            resolved config: primitive, algo, preset, seed, steps, every hyperparameter
RUN/status.json            {"state": "running" | "interrupted" | "finished", "step": int}
RUN/metrics/               machine-readable metrics (steps, episodes, evaluations)
RUN/checkpoints/           resumable checkpoints, one per evaluation
RUN/best/actor.pt          the best-scoring actor (``save_actor`` format)
RUN/best/evaluation.json   its evaluation: step, mean_reward, std_reward, episode_rewards, ...
RUN/plots/                 PNG curves
RUN/training.rrd           Rerun recording of the scalars
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from primitives.atomic import atomic_torch_save
from primitives.learners.networks import Actor

ACTOR_FORMAT = 1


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
    def plots(self) -> Path:
        """``RUN/plots/``."""
        return self.root / "plots"

    @property
    def recording(self) -> Path:
        """``RUN/training.rrd``."""
        return self.root / "training.rrd"


def save_actor(actor: Actor, path: str | Path) -> None:
    """Save ``actor`` with what it takes to rebuild it (sizes, normaliser), atomically."""
    atomic_torch_save(
        path,
        {
            "format": ACTOR_FORMAT,
            "obs_dim": actor.obs_dim,
            "action_dim": actor.action_dim,
            "hidden_dims": list(actor.hidden_dims),
            "normalize_obs": actor.normalize_obs,
            "encoder": actor.encoder_name,
            "state_dict": actor.state_dict(),
        },
    )


def load_actor(path: str | Path) -> Actor:
    """Rebuild an actor saved by ``save_actor``; a missing or corrupt file raises a clear error."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no actor file at {path}")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
        actor = Actor(blob["obs_dim"], blob["action_dim"], tuple(blob["hidden_dims"]), blob["normalize_obs"],
                      blob.get("encoder", "identity"))
        actor.load_state_dict(blob["state_dict"])
    except Exception as error:  # torch raises many types for a damaged file
        raise ValueError(f"actor file {path} is corrupt or not an actor saved by save_actor: {error}") from error
    return actor.eval()
