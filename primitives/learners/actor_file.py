"""An actor on disk: its weights with what it takes to rebuild it (``RUN/best/actor.pt``)."""

from __future__ import annotations

from pathlib import Path

import torch

from primitives.atomic import atomic_torch_save
from primitives.learners.networks import Actor

ACTOR_FORMAT = 1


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
            "symmetric": actor.symmetric,
            "shield": actor.shield_name,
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
                      blob.get("encoder", "identity"), bool(blob.get("symmetric", False)),
                      blob.get("shield", "none"))
        actor.load_state_dict(blob["state_dict"])
    except Exception as error:  # torch raises many types for a damaged file
        raise ValueError(f"actor file {path} is corrupt or not an actor saved by save_actor: {error}") from error
    return actor.eval()
