"""PPO through rsl-rl-lib: its OnPolicyRunner on vectorised worlds, writing the shared run layout."""

# Imported on first use, so that ``import primitives`` (and loading an ONNX primitive) never pays for torch.
from importlib import import_module
from typing import Any

_HOMES = {
    "ActorMeanModel": "primitives.learners.ppo.model",
    "FinishedEpisode": "primitives.learners.ppo.vec_env",
    "OBS_GROUP": "primitives.learners.ppo.vec_env",
    "PPOConfig": "primitives.learners.ppo.config",
    "PPORunConfig": "primitives.learners.ppo.run_config",
    "PPOTrainer": "primitives.learners.ppo.runner",
    "PPO_PRESETS": "primitives.learners.ppo.config",
    "WorldFactory": "primitives.learners.ppo.vec_env",
    "WorldVecEnv": "primitives.learners.ppo.vec_env",
    "evaluation_seeds": "primitives.learners.evaluation",
    "make_world_vec_env": "primitives.learners.ppo.vec_env",
    "preset_ppo_config": "primitives.learners.ppo.run_config",
    "resolve_ppo_config": "primitives.learners.ppo.run_config",
    "resume_ppo": "primitives.learners.ppo.runner",
    "to_actor": "primitives.learners.ppo.model",
    "train_ppo": "primitives.learners.ppo.runner",
}


def __getattr__(name: str) -> Any:
    try:
        home = _HOMES[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    return getattr(import_module(home), name)


__all__ = [
    "OBS_GROUP",
    "PPO_PRESETS",
    "ActorMeanModel",
    "FinishedEpisode",
    "PPOConfig",
    "PPORunConfig",
    "PPOTrainer",
    "WorldFactory",
    "WorldVecEnv",
    "evaluation_seeds",
    "make_world_vec_env",
    "preset_ppo_config",
    "resolve_ppo_config",
    "resume_ppo",
    "to_actor",
    "train_ppo",
]
