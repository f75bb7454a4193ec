"""The thesis's actor and critic (sections 4.6.3 and 4.6.4), built from rsl-rl-lib's modules."""

from __future__ import annotations

import torch
from rsl_rl.modules import MLP, EmpiricalNormalization
from torch import nn

from primitives.learners.encoders import build_encoder


class Actor(nn.Module):
    """Deterministic policy ``obs (batch, obs_dim) float32 -> action (batch, action_dim) in [-1, 1]``.

    Layers as in section 4.6.4: ``obs_dim -> 400 (ReLU) -> 300 (tanh) -> action_dim``, with a final
    tanh that keeps actions in [-1, 1]. An optional fixed observation encoder
    (``primitives.learners.encoders``; ``identity`` by default) and running normaliser (rsl-rl-lib's
    ``EmpiricalNormalization``) sit in front and are part of the module, so an export of the actor
    takes raw observations.
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        hidden_dims: tuple[int, int] = (400, 300),
        normalize_obs: bool = False,
        encoder: str = "identity",
    ) -> None:
        super().__init__()
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.hidden_dims, self.normalize_obs, self.encoder_name = tuple(hidden_dims), normalize_obs, encoder
        self.encoder = build_encoder(encoder, obs_dim)
        self.feature_dim = int(self.encoder.out_dim)
        self.normalizer: nn.Module = EmpiricalNormalization(self.feature_dim) if normalize_obs else nn.Identity()
        first, second = hidden_dims
        self.body = MLP(self.feature_dim, second, [first], activation="relu", last_activation="tanh")
        self.head = nn.Linear(second, action_dim)

    def features(self, obs: torch.Tensor) -> torch.Tensor:
        """What the layers (and the critics) read: ``(batch, feature_dim)``, encoded and normalised."""
        return self.normalizer(self.encoder(obs))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Actions ``(batch, action_dim)`` in [-1, 1] for raw observations ``(batch, obs_dim)``."""
        return torch.tanh(self.head(self.body(self.features(obs))))

    def update_normalizer(self, obs: torch.Tensor) -> None:
        """Feed observations ``(batch, obs_dim)`` to the running normaliser (no-op without one)."""
        if isinstance(self.normalizer, EmpiricalNormalization):
            self.normalizer.update(self.encoder(obs))


class Critic(nn.Module):
    """``n_critics`` Q-networks ``(obs, action) -> (n_critics, batch, 1)``, section 4.6.3.

    Each is ``obs_dim + action_dim -> 400 (ReLU) -> 300 (ReLU) -> 1``. The thesis calls the 300 layer
    "linear"; a linear hidden layer before a linear output would collapse into one, so it gets the
    usual ReLU. TD3 uses two (clipped double-Q), DDPG one. With ``layer_norm`` each hidden layer is
    normalised (LayerNorm without learned scale, before its ReLU), which keeps Q-values from running
    away early in training (Ball et al. 2023, RLPD).

    For speed the critics are evaluated together (rsl-rl's MLP evaluates one network at a time, so it
    is not used here): every layer is one ``(n_critics, fan_in, fan_out)`` weight applied with one
    batched matrix product, and the first layer's weight is kept as an observation part
    ``obs_weight`` and an action part ``action_weight``, so the actor's gradient through a critic
    needs only the small action part. Initialisation is ``nn.Linear``'s: weights and biases uniform
    in ``±1/sqrt(fan_in)`` (``fan_in`` = obs_dim + action_dim for the first layer).
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        hidden_dims: tuple[int, int] = (400, 300),
        n_critics: int = 2,
        layer_norm: bool = False,
    ):
        super().__init__()
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.hidden_dims, self.n_critics, self.layer_norm = tuple(hidden_dims), n_critics, layer_norm
        first, second = hidden_dims

        def uniform(fan_in: int, *shape: int) -> nn.Parameter:
            return nn.Parameter(torch.empty(n_critics, *shape).uniform_(-(fan_in**-0.5), fan_in**-0.5))

        self.obs_weight = uniform(obs_dim + action_dim, obs_dim, first)
        self.action_weight = uniform(obs_dim + action_dim, action_dim, first)
        self.bias1 = uniform(obs_dim + action_dim, 1, first)
        self.weight2, self.bias2 = uniform(first, first, second), uniform(first, 1, second)
        self.weight3, self.bias3 = uniform(second, second, 1), uniform(second, 1, 1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Q-values ``(n_critics, batch, 1)`` for ``obs (batch, obs_dim)`` and ``action (batch, action_dim)``."""
        n = self.n_critics
        h = torch.baddbmm(self.bias1, obs.expand(n, *obs.shape), self.obs_weight)
        h = torch.relu(self._norm(torch.baddbmm(h, action.expand(n, *action.shape), self.action_weight)))
        h = torch.relu(self._norm(torch.baddbmm(self.bias2, h, self.weight2)))
        return torch.baddbmm(self.bias3, h, self.weight3)

    def _norm(self, h: torch.Tensor) -> torch.Tensor:
        return torch.nn.functional.layer_norm(h, h.shape[-1:]) if self.layer_norm else h

    def q1(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """The first critic's Q-values ``(batch, 1)`` only (the actor's objective)."""
        h = torch.addmm(self.bias1[0], obs, self.obs_weight[0])
        h = torch.relu(self._norm(torch.addmm(h, action, self.action_weight[0])))
        h = torch.relu(self._norm(torch.addmm(self.bias2[0], h, self.weight2[0])))
        return torch.addmm(self.bias3[0], h, self.weight3[0])
