"""Run directories: where a training run keeps its config, metrics, checkpoints and best actor."""

from primitives.runs.layout import RunLayout, load_actor, save_actor

__all__ = ["RunLayout", "load_actor", "save_actor"]
