"""Exploration noise as an object: Gaussian, optionally correlated over time, with the std it says."""

from __future__ import annotations

import math

import numpy as np


class CorrelatedGaussianNoise:
    """Zero-mean Gaussian action noise whose stationary std is ``std``, correlated over ``1/theta`` steps.

    ``n_t = rho n_{t-1} + sqrt(1 - rho^2) std eps_t`` with ``rho = 1 - theta`` and ``eps_t ~ N(0, 1)``
    per action dimension: an AR(1) (discrete Ornstein-Uhlenbeck) process. Its std at every step is
    ``std``, whatever ``theta``: ``reset`` draws the first value from that stationary distribution.
    ``theta = 1`` is independent noise per step (TD3's), smaller values wander more slowly.

    Args:
        std: standard deviation of every sample, per action dimension (>= 0).
        theta: in (0, 1]; the lag-1 autocorrelation is ``1 - theta``.
        dim: action dimensions.
        rng: the generator every draw comes from (the run's, so resume repeats them).
    """

    def __init__(self, std: float, theta: float, dim: int, rng: np.random.Generator) -> None:
        if not (math.isfinite(std) and std >= 0.0):
            raise ValueError(f"noise std must be a finite number >= 0, got {std}")
        if not (math.isfinite(theta) and 0.0 < theta <= 1.0):
            raise ValueError(f"noise theta must be in (0, 1], got {theta}")
        self.std, self.theta, self.dim, self.rng = float(std), float(theta), int(dim), rng
        self.rho = 1.0 - self.theta
        self.innovation_std = self.std * math.sqrt(1.0 - self.rho * self.rho)
        self._value = np.zeros(self.dim)

    def reset(self) -> None:
        """Start a new episode's noise: a fresh stationary draw (nothing to draw when independent)."""
        self._value = np.zeros(self.dim) if self.rho == 0.0 else self.rng.normal(0.0, self.std, self.dim)

    def __call__(self) -> np.ndarray:
        """The next sample ``(dim,)``; the first after ``reset`` is that reset's draw moved one step."""
        if self.rho == 0.0:  # the same draws as the loop made before this class existed
            self._value = self.rng.normal(0.0, self.std, self.dim)
        else:
            self._value = self.rho * self._value + self.rng.normal(0.0, self.innovation_std, self.dim)
        return self._value

    def __repr__(self) -> str:
        return f"CorrelatedGaussianNoise(std={self.std}, theta={self.theta}, dim={self.dim})"
