"""The replay buffer: pre-allocated arrays of transitions, sampled uniformly into a ``Batch``."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch


class Batch(NamedTuple):
    """Transitions sampled from the buffer, as float32 tensors.

    Attributes:
        obs: ``(batch, obs_dim)`` observations.
        action: ``(batch, action_dim)`` actions taken, in [-1, 1].
        reward: ``(batch, 1)`` rewards received.
        next_obs: ``(batch, obs_dim)`` observations after the action.
        terminated: ``(batch, 1)`` 1.0 where the episode truly ended (a collision: no bootstrap), 0.0
            otherwise, time-limit truncation included (a truncated transition bootstraps).
        demo_action: ``(n_prior, action_dim)`` what the demonstrator would do (its action without the
            warm-up's noise) at the batch's first ``n_prior`` observations, its prior rows; None unless
            the buffer holds demonstrations (``ReplayBuffer.label_prior``) and the batch drew prior rows.
    """

    obs: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor
    demo_action: torch.Tensor | None = None


_FIELDS = ("obs", "action", "reward", "next_obs", "terminated", "truncated")


class ReplayBuffer:
    """A ring of ``capacity`` transitions with its own random stream for sampling.

    Termination and truncation are stored apart: ``terminated`` (the objective ended the episode)
    stops the bootstrap, ``truncated`` (the time limit) is kept only for the record. Rows are
    addressed by an absolute index (the number of transitions added before it), so a checkpoint
    can save only the rows added since the previous one (``rows``) and a resume replays them
    (``load_rows``).
    """

    def __init__(self, capacity: int, obs_dim: int, action_dim: int, seed: np.random.SeedSequence | int) -> None:
        self.capacity = capacity
        # np.zeros is lazily backed by the OS: memory is committed as rows are written.
        self.obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.action = np.zeros((capacity, action_dim), dtype=np.float32)
        self.reward = np.zeros((capacity, 1), dtype=np.float32)
        self.terminated = np.zeros((capacity, 1), dtype=np.float32)
        self.truncated = np.zeros((capacity, 1), dtype=np.float32)
        self.added = 0
        self.rng = np.random.default_rng(seed)
        self.demonstrations: np.ndarray | None = None

    def __len__(self) -> int:
        return min(self.added, self.capacity)

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        terminated: bool,
        truncated: bool,
    ) -> None:
        """Store one transition: ``obs (obs_dim,)``, ``action (action_dim,)``, ``next_obs (obs_dim,)``."""
        i = self.added % self.capacity
        self.obs[i] = obs
        self.action[i] = action
        self.reward[i, 0] = reward
        self.next_obs[i] = next_obs
        self.terminated[i, 0] = float(terminated)
        self.truncated[i, 0] = float(truncated)
        self.added += 1

    def label_prior(self, actions: np.ndarray) -> None:
        """Attach the demonstrator's own actions ``(prior_rows, action_dim)`` to the first transitions.

        Batches then carry them for their prior rows (``Batch.demo_action``). They are not saved with the
        rows: whoever resumes labels the restored rows again.
        """
        actions = np.asarray(actions, dtype=np.float32)
        if actions.ndim != 2 or actions.shape[1] != self.action.shape[1] or not 0 < len(actions) <= self.added:
            raise ValueError(f"demonstrations must be (rows, {self.action.shape[1]}) for 1 to {self.added} stored "
                             f"rows, got shape {actions.shape}")
        self.demonstrations = actions

    def sample(self, batch_size: int, prior_rows: int = 0, prior_share: float = 0.0) -> Batch:
        """``batch_size`` transitions drawn uniformly with replacement from those stored.

        With ``prior_share`` > 0, that share of the batch comes from the first ``prior_rows``
        transitions (prior data, e.g. a scripted warm-up) and the rest from the later ones, as RLPD's
        symmetric sampling; when either part is empty or overwritten, the draw is uniform over all.
        """
        if self.added == 0:
            raise ValueError("cannot sample from an empty replay buffer; add transitions first")
        demo_action = None
        if prior_share > 0.0 and 0 < prior_rows < self.added <= self.capacity:
            n_prior = int(round(batch_size * prior_share))
            prior = self.rng.integers(0, prior_rows, size=n_prior)
            idx = np.concatenate([prior, self.rng.integers(prior_rows, self.added, size=batch_size - n_prior)])
            if self.demonstrations is not None and len(self.demonstrations) == prior_rows:
                demo_action = torch.from_numpy(self.demonstrations[prior])
        else:
            idx = self.rng.integers(0, len(self), size=batch_size)
        return Batch(
            torch.from_numpy(self.obs[idx]),
            torch.from_numpy(self.action[idx]),
            torch.from_numpy(self.reward[idx]),
            torch.from_numpy(self.next_obs[idx]),
            torch.from_numpy(self.terminated[idx]),
            demo_action,
        )

    def rows(self, start: int, end: int) -> dict[str, np.ndarray]:
        """Copies of the rows with absolute indices ``[start, end)`` still held (the newest ``capacity``)."""
        start = max(start, end - self.capacity, 0)
        positions = np.arange(start, end) % self.capacity
        return {"start": np.array(start), **{name: getattr(self, name)[positions] for name in _FIELDS}}

    def load_rows(self, rows: dict[str, np.ndarray]) -> None:
        """Write rows saved by ``rows`` back in place (in the order they were saved)."""
        start = int(rows["start"])
        count = len(rows["obs"])
        positions = np.arange(start, start + count) % self.capacity
        for name in _FIELDS:
            getattr(self, name)[positions] = rows[name]
        self.added = max(self.added, start + count)

    def state(self) -> dict[str, Any]:
        """Counters and the sampling stream (rows are saved separately, see ``rows``)."""
        return {"capacity": self.capacity, "added": self.added, "rng": self.rng.bit_generator.state}

    def load_state(self, state: dict[str, Any]) -> None:
        """Restore what ``state`` returned; the capacity must match."""
        if state["capacity"] != self.capacity:
            raise ValueError(f"replay state has capacity {state['capacity']}, this buffer {self.capacity}")
        self.added = int(state["added"])
        self.rng.bit_generator.state = state["rng"]
