"""What a person watching a sweep reads while it runs: one line per trial (state, step, last evaluation), refreshed.

The summary table at the end is ``primitives.sweep.summary``'s.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from collections.abc import Sequence
from typing import Any, TextIO

from ray.tune import Callback

STATES = ("RUNNING", "PENDING", "PAUSED", "TERMINATED", "ERROR")
"""Tune's trial states, in the order the header counts them."""


def _eval_text(result: dict[str, Any]) -> str:
    if "eval_reward" not in result:
        return "no evaluation yet"
    return (f"eval {result['eval_reward']:8.1f} @ {int(result['eval_step']):>7}  success "
            f"{result['success_rate']:4.0%}  collisions {result['collision_rate']:4.0%}")


class TrialLines(Callback):
    """Prints the sweep's trials, one line each (state, step, last evaluation), when they change.

    At most once per ``interval`` seconds for new results; at once when a trial starts, finishes or
    fails.
    """

    def __init__(self, name: str, interval: float = 15.0, stream: TextIO | None = None) -> None:
        # kept in the experiment state (pickled), so ``stream`` None means the sys.stdout of the time
        self.name, self.interval, self.stream = name, interval, stream
        self.started = time.monotonic()
        self.printed_at = 0.0
        self.changed = False

    def setup(self, **info: Any) -> None:
        """The sweep (or its restored remainder) starts: the clock starts."""
        self.started = time.monotonic()

    def on_trial_start(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        """A trial began: show the table now."""
        self._print(trials)

    def on_trial_result(self, iteration: int, trials: list, trial: Any, result: dict, **info: Any) -> None:
        """A trial reported: show the table if ``interval`` has passed."""
        self.changed = True
        if time.monotonic() - self.printed_at >= self.interval:
            self._print(trials)

    def on_trial_complete(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        """A trial finished: show the table now."""
        self._print(trials)

    def on_trial_error(self, iteration: int, trials: list, trial: Any, **info: Any) -> None:
        """A trial failed: show the table now."""
        self._print(trials)

    def on_step_end(self, iteration: int, trials: list, **info: Any) -> None:
        """Between Tune's steps: show pending changes once ``interval`` has passed."""
        if self.changed and time.monotonic() - self.printed_at >= self.interval:
            self._print(trials)

    def _print(self, trials: Sequence[Any]) -> None:
        self.printed_at, self.changed = time.monotonic(), False
        counts = Counter(t.status for t in trials)
        elapsed = int(time.monotonic() - self.started)
        state = ", ".join(f"{counts[s]} {s.lower()}" for s in STATES if counts[s])
        lines = [f"== sweep {self.name}: {len(trials)} trials: {state} "
                 f"[{elapsed // 3600:d}:{elapsed // 60 % 60:02d}:{elapsed % 60:02d}]"]
        width = max((len(str(t)) for t in trials), default=0)
        for trial in trials:
            result = trial.last_result or {}
            step = f"{int(result['step']):>7}/{int(result['total_steps'])}" if "step" in result else f"{'-':>7}"
            lines.append(f"  {str(trial):<{width}}  {trial.status:<10}  step {step:<15}  {_eval_text(result)}")
        print("\n".join(lines), file=self.stream or sys.stdout, flush=True)


__all__ = ["TrialLines"]
