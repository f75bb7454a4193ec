"""What the scripted controllers share: a rule written for one observation, applied to a batch."""

from __future__ import annotations

import numpy as np


class PerObservationController:
    """A controller whose ``_act_one(obs (414,)) -> (2,)`` ``act`` applies to ``(414,)`` or ``(batch, 414)``."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions ``(..., 2)`` float32 for observations ``(..., 414)``."""
        obs = np.asarray(obs, dtype=np.float64)
        batch = obs.reshape(-1, obs.shape[-1])
        actions = np.stack([self._act_one(o) for o in batch]).astype(np.float32)
        return actions.reshape(*obs.shape[:-1], 2)

    def _act_one(self, obs: np.ndarray) -> np.ndarray:
        raise NotImplementedError


__all__ = ["PerObservationController"]
