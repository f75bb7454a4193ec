"""Off-policy learners of the thesis (TD3, DDPG): networks, update rules, the shared loop, checkpoints."""

# Imported on first use, so that ``import primitives`` (and loading an ONNX primitive) never pays for torch.
from importlib import import_module
from typing import Any

_HOMES = {
    "ALGORITHMS": "primitives.learners.resolve",
    "Actor": "primitives.learners.networks",
    "Batch": "primitives.learners.buffer",
    "Critic": "primitives.learners.networks",
    "DDPG_SETTINGS": "primitives.learners.ddpg",
    "Evaluation": "primitives.learners.evaluation",
    "LearnerConfig": "primitives.learners.config",
    "LocalEnv": "primitives.learners.env_worker",
    "Losses": "primitives.learners.algorithm",
    "OffPolicyAlgorithm": "primitives.learners.algorithm",
    "OffPolicyTrainer": "primitives.learners.loop",
    "ReplayBuffer": "primitives.learners.buffer",
    "RunConfig": "primitives.learners.config",
    "SubprocessEnv": "primitives.learners.env_worker",
    "TD3": "primitives.learners.td3",
    "build_algorithm": "primitives.learners.resolve",
    "load_actor": "primitives.learners.actor_file",
    "save_actor": "primitives.learners.actor_file",
    "check_ddpg_config": "primitives.learners.ddpg",
    "evaluate": "primitives.learners.evaluation",
    "make_ddpg": "primitives.learners.ddpg",
    "make_run_env": "primitives.learners.env_worker",
    "preset_config": "primitives.learners.resolve",
    "resolve_config": "primitives.learners.resolve",
    "resume": "primitives.learners.loop",
    "train": "primitives.learners.loop",
}


def __getattr__(name: str) -> Any:
    try:
        home = _HOMES[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    return getattr(import_module(home), name)


__all__ = [
    "ALGORITHMS",
    "DDPG_SETTINGS",
    "TD3",
    "Actor",
    "Batch",
    "Critic",
    "Evaluation",
    "LearnerConfig",
    "LocalEnv",
    "Losses",
    "OffPolicyAlgorithm",
    "OffPolicyTrainer",
    "ReplayBuffer",
    "RunConfig",
    "SubprocessEnv",
    "build_algorithm",
    "check_ddpg_config",
    "evaluate",
    "make_ddpg",
    "load_actor",
    "make_run_env",
    "preset_config",
    "resolve_config",
    "resume",
    "save_actor",
    "train",
]
