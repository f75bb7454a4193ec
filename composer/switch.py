"""Hand-offs between skills: the start-condition wait and the action rate limit.

Rules, at each switch from one task step to the next:

1. Wait. The next step's start conditions (its primitive's initiation conditions plus the step's own
   ``start_when``) are checked on the car's state. While one fails, the composer brakes (action
   [0, 0]) for up to ``max_wait`` env steps, re-checking after each; if they still fail the step
   ends as ``not-started`` (a failure). Braking fixes a car that is too fast; it cannot fix a goal
   outside the start cone, which is what the static chaining check is for.
2. Rate limit. From the first action of the new primitive on, the applied action moves toward the
   primitive's action by at most ``max_delta`` per component per env step (0.2 at 25 Hz: a full
   swing from -1 to 1 takes 0.4 s), until it has caught up (both components within ``max_delta``);
   from then on the primitive's actions pass through unchanged. The first step of an episode is
   not a switch (the car starts at rest), so a primitive run alone is never filtered.

The safety guard acts after the rate limit and is not limited: a brake is applied at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SwitchConfig:
    """Settings of the hand-off between two skills (see the module docstring)."""

    enabled: bool = True
    """Whether the rate limit applies at switches (the wait always does)."""
    max_delta: float = 0.2
    """Largest change of throttle or steering per env step while a switch is being smoothed."""
    max_wait: int = 25
    """Env steps the composer brakes, waiting for the next step's start conditions (25 = 1 s)."""

    def __post_init__(self) -> None:
        if not 0.0 < self.max_delta <= 2.0:
            raise ValueError(f"switch max_delta must be in (0, 2] per step, got {self.max_delta}")
        if self.max_wait < 0:
            raise ValueError(f"switch max_wait must be >= 0 env steps, got {self.max_wait}")


class ActionSwitch:
    """Tracks the last applied action and rate-limits the first actions after a switch."""

    def __init__(self, config: SwitchConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        """A new episode: the car is at rest and no switch is pending."""
        self.last = np.zeros(2)
        self.limiting = False

    def begin_switch(self) -> None:
        """A new skill takes over from another: limit its actions until they meet the applied ones."""
        self.limiting = self.config.enabled

    def filter(self, action: np.ndarray) -> tuple[np.ndarray, bool]:
        """The action (2,) to apply for the primitive's ``action`` (2,), and whether it was limited."""
        if not self.limiting:
            return action, False
        delta = np.asarray(action, dtype=np.float64) - self.last
        step = self.config.max_delta
        if np.all(np.abs(delta) <= step):
            self.limiting = False
            return action, False
        return self.last + np.clip(delta, -step, step), True

    def commit(self, applied: np.ndarray) -> None:
        """Record the action (2,) that was finally applied (after the guard)."""
        self.last = np.asarray(applied, dtype=np.float64).copy()


__all__ = ["ActionSwitch", "SwitchConfig"]
