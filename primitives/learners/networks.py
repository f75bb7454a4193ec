"""The thesis's actor and critic (sections 4.6.3 and 4.6.4), built from rsl-rl-lib's modules."""

from __future__ import annotations

import torch
from rsl_rl.modules import MLP, EmpiricalNormalization
from torch import nn


class Actor(nn.Module):
    """Deterministic policy ``obs (batch, obs_dim) float32 -> action (batch, action_dim) in [-1, 1]``.

    Layers as in section 4.6.4: ``obs_dim -> 400 (ReLU) -> 300 (tanh) -> action_dim``, with a final
    tanh that keeps actions in [-1, 1]. An optional running observation normaliser
    (rsl-rl-lib's ``EmpiricalNormalization``) sits in front and is part of the module, so an export
    of the actor takes raw observations.
    """

    def __init__(
        self, obs_dim: int, action_dim: int, hidden_dims: tuple[int, int] = (400, 300), normalize_obs: bool = False
    ) -> None:
        super().__init__()
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.hidden_dims, self.normalize_obs = tuple(hidden_dims), normalize_obs
        self.normalizer: nn.Module = EmpiricalNormalization(obs_dim) if normalize_obs else nn.Identity()
        first, second = hidden_dims
        self.body = MLP(obs_dim, second, [first], activation="relu", last_activation="tanh")
        self.head = nn.Linear(second, action_dim)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Actions ``(batch, action_dim)`` in [-1, 1] for raw observations ``(batch, obs_dim)``."""
        return torch.tanh(self.head(self.body(self.normalizer(obs))))

    def update_normalizer(self, obs: torch.Tensor) -> None:
        """Feed observations ``(batch, obs_dim)`` to the running normaliser (no-op without one)."""
        if isinstance(self.normalizer, EmpiricalNormalization):
            self.normalizer.update(obs)


class Critic(nn.Module):
    """``n_critics`` Q-networks ``(obs, action) -> (n_critics, batch, 1)``, section 4.6.3.

    Each is ``obs_dim + action_dim -> 400 (ReLU) -> 300 (ReLU) -> 1``. The thesis calls the 300 layer
    "linear"; a linear hidden layer before a linear output would collapse into one, so it gets the
    usual ReLU. TD3 uses two (clipped double-Q), DDPG one.
    """

    def __init__(self, obs_dim: int, action_dim: int, hidden_dims: tuple[int, int] = (400, 300), n_critics: int = 2):
        super().__init__()
        self.n_critics = n_critics
        self.q_networks = nn.ModuleList(
            MLP(obs_dim + action_dim, 1, list(hidden_dims), activation="relu") for _ in range(n_critics)
        )

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q-values ``(n_critics, batch, 1)``."""
        x = torch.cat([obs, action], dim=-1)
        return torch.stack([q(x) for q in self.q_networks])
