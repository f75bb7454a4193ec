"""Sweeps: seeds x presets x hyperparameters as ordinary run directories, scheduled by Ray Tune."""

from primitives.sweep.config import Dimension, SchedulerConfig, SweepConfig
from primitives.sweep.parser import SweepError, load_sweep, parse_sweep
from primitives.sweep.results import SweepRun, read_sweep_config, sweep_runs

__all__ = [
    "Dimension",
    "SchedulerConfig",
    "SweepConfig",
    "SweepError",
    "SweepRun",
    "load_sweep",
    "parse_sweep",
    "read_sweep_config",
    "sweep_runs",
]
