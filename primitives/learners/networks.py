"""The thesis's actor and critic (sections 4.6.3 and 4.6.4), built from rsl-rl-lib's modules."""

from __future__ import annotations

import torch
from rsl_rl.modules import MLP, EmpiricalNormalization
from torch import nn

from primitives.learners.encoders import build_encoder
from primitives.learners.shields import build_shield


def mirror_average(
    policy, features: torch.Tensor, index: torch.Tensor, sign: torch.Tensor, action_sign: torch.Tensor
) -> torch.Tensor:
    """``(policy(g) + action_sign * policy(M g)) / 2``: ``policy`` made exactly left-right symmetric.

    ``M g = g[:, index] * sign`` is the reflection of the features ``(batch, n)``; ``action_sign`` is
    the reflection of an action (+1 for what a mirror keeps, such as throttle, -1 for what it turns
    round, such as steering). Both halves run as one batch of ``2 * batch``.
    """
    n = features.shape[0]
    both = policy(torch.cat([features, features[:, index] * sign], dim=0))
    return 0.5 * (both[:n] + both[n:] * action_sign)


class MirroredPolicy(nn.Module):
    """``layers`` (features -> action) behind ``mirror_average``; its parameters are ``layers``' alone."""

    def __init__(self, layers: nn.Module, index: torch.Tensor, sign: torch.Tensor, action_sign: torch.Tensor):
        super().__init__()
        self.layers = layers
        self.register_buffer("index", index, persistent=False)
        self.register_buffer("sign", sign, persistent=False)
        self.register_buffer("action_sign", action_sign, persistent=False)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """Actions ``(batch, action_dim)`` for normalised features ``(batch, n)``."""
        return mirror_average(self.layers, features, self.index, self.sign, self.action_sign)


class Actor(nn.Module):
    """Deterministic policy ``obs (batch, obs_dim) float32 -> action (batch, action_dim) in [-1, 1]``.

    Layers as in section 4.6.4: ``obs_dim -> 400 (ReLU) -> 300 (tanh) -> action_dim``, with a final
    tanh that keeps actions in [-1, 1]. An optional fixed observation encoder
    (``primitives.learners.encoders``; ``identity`` by default) and running normaliser (rsl-rl-lib's
    ``EmpiricalNormalization``) sit in front and are part of the module, so an export of the actor
    takes raw observations.

    With ``symmetric`` the actor is exactly left-right symmetric: steering for a mirrored world is the
    mirror of its steering, so on the corridor's axis, heading straight, it steers exactly 0
    (``mirror_average``). The encoder defines the reflection (``mirror()`` and ``action_mirror``, as
    forward-to-goal's ``goal-bearing`` does); its running normaliser sees each observation and its
    mirror, so that normalising and mirroring commute.

    An optional fixed action shield (``primitives.learners.shields``; ``none`` by default) sits after the
    layers and is part of the module too: ``forward`` sends the shielded action, ``unshielded`` the
    layers' own (what training stores and the update trains).
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        hidden_dims: tuple[int, int] = (400, 300),
        normalize_obs: bool = False,
        encoder: str = "identity",
        symmetric: bool = False,
        shield: str = "none",
    ) -> None:
        super().__init__()
        self.obs_dim, self.action_dim = obs_dim, action_dim
        self.hidden_dims, self.normalize_obs, self.encoder_name = tuple(hidden_dims), normalize_obs, encoder
        self.symmetric, self.shield_name = symmetric, shield
        self.encoder = build_encoder(encoder, obs_dim)
        self.shield = build_shield(shield, obs_dim)
        if symmetric:
            if not hasattr(self.encoder, "mirror"):
                raise ValueError(f"a symmetric actor needs an encoder that defines its mirror; {encoder!r} does not "
                                 "(forward-to-goal's goal-frame and goal-bearing encoders do)")
            index, sign = self.encoder.mirror()
            self.register_buffer("mirror_index", index, persistent=False)
            self.register_buffer("mirror_sign", sign, persistent=False)
            self.register_buffer("action_sign", torch.tensor(self.encoder.action_mirror), persistent=False)
        self.feature_dim = int(self.encoder.out_dim)
        self.normalizer: nn.Module = EmpiricalNormalization(self.feature_dim) if normalize_obs else nn.Identity()
        first, second = hidden_dims
        self.body = MLP(self.feature_dim, second, [first], activation="relu", last_activation="tanh")
        self.head = nn.Linear(second, action_dim)

    def features(self, obs: torch.Tensor) -> torch.Tensor:
        """What the layers (and the critics) read: ``(batch, feature_dim)``, encoded and normalised."""
        return self.normalizer(self.encoder(obs))

    def policy(self) -> nn.Module:
        """The layers after the normaliser, normalised features -> action, sharing this actor's weights."""
        layers = nn.Sequential(self.body, self.head, nn.Tanh())
        if not self.symmetric:
            return layers
        return MirroredPolicy(layers, self.mirror_index, self.mirror_sign, self.action_sign)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Shielded actions ``(batch, action_dim)`` in [-1, 1] for raw observations ``(batch, obs_dim)``."""
        return self.shield(obs, self.unshielded(obs))

    def unshielded(self, obs: torch.Tensor) -> torch.Tensor:
        """The layers' actions ``(batch, action_dim)`` in [-1, 1], before the shield."""
        features = self.features(obs)
        if self.symmetric:
            return mirror_average(self._layers, features, self.mirror_index, self.mirror_sign, self.action_sign)
        return self._layers(features)

    def _layers(self, features: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.head(self.body(features)))

    def update_normalizer(self, obs: torch.Tensor) -> None:
        """Feed observations ``(batch, obs_dim)`` to the running normaliser (no-op without one)."""
        if isinstance(self.normalizer, EmpiricalNormalization):
            features = self.encoder(obs)
            if self.symmetric:
                features = torch.cat([features, features[:, self.mirror_index] * self.mirror_sign], dim=0)
            self.normalizer.update(features)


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
