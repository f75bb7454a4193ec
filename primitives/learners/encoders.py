"""Observation encoders: fixed (not learned) maps from a primitive's observation to what its networks read.

An encoder sits in front of the actor's normaliser and is part of the actor, so an exported actor
still takes the primitive's whole observation (forward-to-goal: the thesis's 414 values) and the
ONNX contract does not change. ``identity`` is the thesis's: the networks read every value.
A primitive registers its own (``register_encoder``), e.g. forward-to-goal's ``goal-frame``.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import nn

from primitives.learners.modules_table import ModuleTable


class Identity(nn.Module):
    """The observation as it is: ``(batch, obs_dim) -> (batch, obs_dim)``."""

    def __init__(self, obs_dim: int) -> None:
        super().__init__()
        self.obs_dim = self.out_dim = obs_dim

    def forward(self, obs):
        """``obs`` unchanged."""
        return obs


def mirror_reflection(out_dim: int, odd: tuple[int, ...], lidar_start: int | None = None
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """Index and sign of a left-right reflection of ``out_dim`` features, for an encoder's ``mirror()``.

    The ``odd`` features flip sign; the lidar block from ``lidar_start`` to the end (rays from the right
    to the left) reverses its order. ``M g = g[:, index] * sign``.
    """
    index = torch.arange(out_dim)
    if lidar_start is not None:
        index[lidar_start:] = torch.arange(out_dim - 1, lidar_start - 1, -1)
    sign = torch.ones(out_dim)
    sign[list(odd)] = -1.0
    return index, sign


_ENCODERS = ModuleTable("observation encoder", {"identity": Identity})


def register_encoder(name: str, factory: Callable[[int], nn.Module]) -> None:
    """Make ``factory(obs_dim) -> module with out_dim`` available as ``encoder=name`` (idempotent per factory)."""
    _ENCODERS.register(name, factory)


def build_encoder(name: str, obs_dim: int) -> nn.Module:
    """The encoder called ``name`` for ``obs_dim`` inputs, or a ValueError listing the known ones."""
    return _ENCODERS.build(name, obs_dim)

