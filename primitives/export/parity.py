"""Observations to compare onnxruntime with torch on, and the comparison itself."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import onnxruntime as ort
import torch

from primitives.export.errors import ParityError
from primitives.spec import PrimitiveSpec

PARITY_ATOL = 1e-5
"""Largest allowed |onnxruntime - torch| on any action component."""
PARITY_SAMPLES = 1000
"""Random observations and recorded observations each."""


def random_observations(reference: np.ndarray, n: int = PARITY_SAMPLES, seed: int = 0) -> np.ndarray:
    """``(n, obs_size)`` float32, each value uniform in its feature's range over ``reference``, widened.

    Features are drawn independently, so the vectors are combinations no drive produces, at the
    magnitudes real observations have: each feature's ``[min, max]`` over ``reference``
    ``(m, obs_size)`` is widened by 10% of its span and 0.01 each side. (Unbounded draws, say
    N(0, 2²), would push near-constant features hundreds of standard deviations past an observation
    normaliser, where float32 rounding differences between two correct runtimes exceed 1e-5.)
    """
    low, high = reference.min(axis=0), reference.max(axis=0)
    margin = 0.1 * (high - low) + 0.01
    rng = np.random.default_rng(seed)
    return rng.uniform(low - margin, high + margin, (n, reference.shape[1])).astype(np.float32)


def record_observations(spec: PrimitiveSpec, n: int = PARITY_SAMPLES, seed: int = 0) -> np.ndarray:
    """``(n, obs_size)`` float32 observations of ``spec``'s training world under a seeded wandering drive.

    The drive holds a mostly forward throttle and a slowly drifting steering, so episodes cover
    straight runs, turns and collisions; an episode that ends is reset with the next seed.
    """
    rng = np.random.default_rng(seed)
    env = spec.make()
    try:
        out = np.empty((n, spec.obs_size), dtype=np.float32)
        obs, _ = env.reset(seed=seed)
        steering, episode = 0.0, 0
        for i in range(n):
            out[i] = obs
            steering = float(np.clip(0.9 * steering + rng.normal(0.0, 0.3), -1.0, 1.0))
            action = np.array([rng.uniform(-0.3, 1.0), steering], dtype=np.float32)
            obs, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                episode += 1
                obs, _ = env.reset(seed=seed + episode)
    finally:
        env.close()
    return out


def torch_actions(actor: torch.nn.Module, obs: np.ndarray) -> np.ndarray:
    """``(batch, action_dim)`` float32 actions of ``actor`` (in eval mode) for ``obs (batch, obs_dim)``."""
    with torch.inference_mode():
        return actor(torch.tensor(obs, dtype=torch.float32)).numpy()


def check_parity(
    actor: torch.nn.Module,
    model_bytes: bytes,
    observation_sets: Mapping[str, np.ndarray],
    *,
    atol: float = PARITY_ATOL,
    input_name: str = "obs",
) -> dict[str, float]:
    """Max |onnxruntime - torch| per observation set; a ParityError when any exceeds ``atol``.

    Each set is run as one batch and, for its first 8 rows, one observation at a time (the
    composer's case), so both the dynamic batch axis and batch 1 are covered.
    """
    session = ort.InferenceSession(model_bytes, providers=["CPUExecutionProvider"])
    errors: dict[str, float] = {}
    for name, obs in observation_sets.items():
        expected = torch_actions(actor, obs)
        batched = session.run(None, {input_name: obs})[0]
        n_single = min(8, len(obs))
        singles = np.concatenate([session.run(None, {input_name: row[None]})[0] for row in obs[:n_single]])
        if batched.shape != expected.shape:
            raise ParityError(f"onnxruntime gave actions of shape {batched.shape}, torch {expected.shape}")
        worst_batched = np.abs(batched - expected).max()
        worst_single = np.abs(singles - expected[:n_single]).max()
        errors[name] = float(max(worst_batched, worst_single))
    bad = {name: err for name, err in errors.items() if not err <= atol}
    if bad:
        detail = ", ".join(f"{err:.3g} on {name} observations" for name, err in bad.items())
        raise ParityError(f"onnxruntime differs from the torch actor by {detail}; expected at most {atol:g}")
    return errors
