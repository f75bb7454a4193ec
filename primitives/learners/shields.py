"""Action shields: fixed (not learned) filters between an actor's layers and the actions it sends.

A shield sits after the actor's layers and is part of the actor (``Actor(shield=...)``), so an exported
actor sends shielded actions and the ONNX contract does not change. ``none`` is the thesis's: the layers'
action as it is. A primitive registers its own (``register_shield``), e.g. forward-to-goal's
``front-clearance``, which caps the throttle by the clearance the lidar sees in the car's path.

Training treats a shield as part of the world the actor acts in (Alshiekh et al. 2018, "Safe
reinforcement learning via shielding", the shield placed after the agent): the off-policy loop stores
the unshielded action with its exploration noise in the replay buffer and steps the env with the
shielded one, so the critics learn what an action does through the shield and the actor's layers are
trained on actions the critics have seen.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import nn

from primitives.learners.modules_table import ModuleTable


class NoShield(nn.Module):
    """The action as it is: ``(obs, action) -> action``."""

    def __init__(self, obs_dim: int) -> None:
        super().__init__()
        self.obs_dim = obs_dim

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """``action`` unchanged."""
        return action


_SHIELDS = ModuleTable("action shield", {"none": NoShield})


def register_shield(name: str, factory: Callable[[int], nn.Module]) -> None:
    """Make ``factory(obs_dim) -> module(obs, action) -> action`` available as ``shield=name`` (idempotent)."""
    _SHIELDS.register(name, factory)


def build_shield(name: str, obs_dim: int) -> nn.Module:
    """The shield called ``name`` for ``obs_dim`` observations, or a ValueError listing the known ones."""
    return _SHIELDS.build(name, obs_dim)
