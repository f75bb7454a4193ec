"""A Ray Tune callback that interrupts a sweep part-way, as Ctrl-C does (imported only where Ray is)."""

import os
import signal
from pathlib import Path

from ray import tune


class InterruptOnce(tune.Callback):
    """Stops the sweep as Ctrl-C does (SIGUSR1, which Tune catches) at the first checkpoint a trial reports
    after another trial completed: one run is finished, another is part-way.

    Tune keeps its callbacks in the experiment state, so the restored sweep has this one too: the
    ``marker`` file makes it fire only once.
    """

    def __init__(self, marker: Path) -> None:
        self.marker = marker
        self.completed = 0

    def on_trial_complete(self, iteration, trials, trial, **info) -> None:
        self.completed += 1

    def on_trial_result(self, iteration, trials, trial, result, **info) -> None:
        if self.completed and result["step"] < result["total_steps"] and not self.marker.exists():
            self.marker.write_text(f"{trial} {result['step']}")
            os.kill(os.getpid(), signal.SIGUSR1)
