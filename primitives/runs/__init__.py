"""Run directories: where a training run keeps its config, metrics, checkpoints and best actor."""

from primitives.runs.layout import RunLayout

__all__ = ["RunLayout"]
