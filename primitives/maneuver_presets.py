"""Training presets shared by the maneuver primitives (``turn``, ``reverse``, ``stop``).

``thesis``: the thesis's TD3 and DDPG hyperparameters (table 3 and table 4's learning rates), as
forward-to-goal's ``thesis`` preset, in the maneuver's training distribution with its objective: the
thesis says nothing about these primitives beyond its networks and learners.

``tuned``: forward-to-goal's tuned TD3 and DDPG (scripted warm-up kept as prior data with the BC pull,
LayerNorm critics, 64x64 networks, correlated noise of std 0.3), with the maneuver's own encoder
(``primitives.maneuver_features``; forward-to-goal's ``goal-bearing`` assumes a goal point ahead) and a
left-right symmetric actor, 16 cars in one world with half an update per env step, and a short budget: a
maneuver lasts 1-8 s.
"""

from __future__ import annotations

from primitives.forward_to_goal.presets import THESIS_DDPG, THESIS_TD3, TUNED_DDPG, TUNED_PPO, TUNED_TD3
from primitives.learners.encoders import register_encoder
from primitives.learners.ppo.config import PPO_PRESETS
from primitives.maneuver_features import HeadingManeuverEncoder, ManeuverEncoder
from primitives.spec import TrainingSetup


def maneuver_presets(encoder: str, total_steps: int = 40_000) -> dict:
    """Preset name -> algorithm -> learner config for a maneuver read by ``encoder``, ``total_steps`` env steps."""
    tuned = {"encoder": encoder, "symmetric_actor": True, "total_steps": total_steps, "learning_starts": 5_000,
             "num_envs": 16, "updates_per_step": 0.5, "eval_every": 5_000, "eval_episodes": 20}
    return {
        "thesis": {"td3": THESIS_TD3, "ddpg": THESIS_DDPG, "ppo": PPO_PRESETS["thesis"]},
        "tuned": {"td3": TUNED_TD3.replace(**tuned), "ddpg": TUNED_DDPG.replace(**tuned),
                  "ppo": TUNED_PPO.replace(encoder=encoder, total_steps=10 * total_steps)},
    }


def register_maneuver_encoders() -> None:
    """Make ``maneuver-heading`` and ``maneuver-distance`` known to the learners (idempotent)."""
    register_encoder("maneuver-heading", HeadingManeuverEncoder)
    register_encoder("maneuver-distance", ManeuverEncoder)


def maneuver_training(world: str) -> dict[str, TrainingSetup]:
    """Both presets train in the maneuver's ``world`` distribution on its own objective."""
    return {"thesis": TrainingSetup(world), "tuned": TrainingSetup(world)}


__all__ = ["maneuver_presets", "maneuver_training", "register_maneuver_encoders"]

register_maneuver_encoders()
