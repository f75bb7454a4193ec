"""PPO's actor as rsl-rl-lib model whose mean network is the project's ``Actor``, and the conversion back.

rsl-rl-lib's ``MLPModel`` is ``obs -> normaliser -> mlp -> Gaussian(mean = mlp output, learned std)``.
``ActorMeanModel`` keeps all of that and swaps the ``mlp`` for an ``Actor`` without its own
normaliser, so the Gaussian's mean is ``tanh(head(body(normalised obs)))`` in [-1, 1] (samples are
clipped to [-1, 1] by the adapter). Its deterministic output, what rsl-rl-lib's own exporters
(``as_onnx``, ``as_jit``) emit, is then exactly an ``Actor`` with a normaliser: ``to_actor`` copies
the weights and the running statistics into one, for ``save_actor``, the evaluation and the ONNX
exporter, with no change to the ``Actor`` class.

With an observation ``encoder`` (``primitives.learners.encoders``, e.g. ``goal-bearing``) the model's
``obs_normalizer`` becomes ``EncodedNormalization``: the encoder, then the running normaliser over its
features, which is the order inside an ``Actor``. rsl-rl-lib calls ``obs_normalizer(obs)`` and
``obs_normalizer.update(obs)`` with the raw observations, so its own code needs no change.
"""

from __future__ import annotations

import copy

import torch
from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization
from tensordict import TensorDict

from primitives.learners.encoders import build_encoder
from primitives.learners.networks import Actor


class EncodedNormalization(torch.nn.Module):
    """``encoder`` then ``normalizer`` (an ``EmpiricalNormalization`` or identity), updated on raw observations."""

    def __init__(self, encoder: torch.nn.Module, normalizer: torch.nn.Module) -> None:
        super().__init__()
        self.encoder, self.normalizer = encoder, normalizer

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Normalised features ``(batch, encoder.out_dim)`` of raw observations ``(batch, obs_dim)``."""
        return self.normalizer(self.encoder(obs))

    def update(self, obs: torch.Tensor) -> None:
        """Feed the features of raw observations to the running normaliser (no-op without one)."""
        if isinstance(self.normalizer, EmpiricalNormalization):
            self.normalizer.update(self.encoder(obs))


class ActorMeanModel(MLPModel):
    """rsl-rl-lib actor model: normaliser, then an ``Actor`` (no normaliser of its own) as the mean network.

    Args (as ``MLPModel``'s, given by rsl-rl-lib from the ``"actor"`` section of the runner config):
        obs: observations ``{"policy": (num_envs, obs_dim)}``, for the sizes.
        obs_groups, obs_set: which groups this model reads.
        output_dim: action size.
        hidden_dims: the Actor's two widths (ReLU, then tanh).
        obs_normalization: running mean/std normalisation in front.
        distribution_cfg: a distribution whose mean is the network output (``GaussianDistribution``).
        encoder: fixed observation encoder in front of the normaliser ("identity": none).
    """

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, int] | list[int] = (400, 300),
        obs_normalization: bool = False,
        distribution_cfg: dict | None = None,
        encoder: str = "identity",
    ) -> None:
        if len(hidden_dims) != 2:
            raise ValueError(f"ActorMeanModel has the Actor's two hidden layers, got hidden_dims={list(hidden_dims)}")
        if distribution_cfg is None:
            raise ValueError("ActorMeanModel is PPO's stochastic actor and needs a distribution_cfg (Gaussian)")
        super().__init__(
            obs,
            obs_groups,
            obs_set,
            output_dim,
            hidden_dims=hidden_dims,
            activation="relu",
            obs_normalization=obs_normalization,
            distribution_cfg=distribution_cfg,
        )
        if self.distribution.input_dim != output_dim:
            raise ValueError(
                f"ActorMeanModel needs a distribution whose mean is the network output (input_dim {output_dim}); "
                f"{type(self.distribution).__name__} takes {self.distribution.input_dim}"
            )
        self.encoder_name = encoder
        features = self.obs_dim
        if encoder != "identity":
            coder = build_encoder(encoder, self.obs_dim)
            features = int(coder.out_dim)
            normalizer = EmpiricalNormalization(features) if obs_normalization else torch.nn.Identity()
            self.obs_normalizer = EncodedNormalization(coder, normalizer)
        self.mlp = Actor(features, output_dim, (int(hidden_dims[0]), int(hidden_dims[1])), normalize_obs=False)


def to_actor(model: ActorMeanModel) -> Actor:
    """The deterministic policy of ``model`` as a new ``Actor`` (normaliser included), in eval mode, on the CPU.

    ``to_actor(model)(obs["policy"])`` equals ``model(obs)`` (the Gaussian's mean): same weights,
    same running statistics.
    """
    if not isinstance(model, ActorMeanModel):
        raise TypeError(f"to_actor converts an ActorMeanModel, got {type(model).__name__}")
    mean = model.mlp
    actor = Actor(model.obs_dim, mean.action_dim, mean.hidden_dims, normalize_obs=model.obs_normalization,
                  encoder=model.encoder_name)
    actor.body.load_state_dict(copy.deepcopy(mean.body.state_dict()))
    actor.head.load_state_dict(copy.deepcopy(mean.head.state_dict()))
    if model.obs_normalization:
        normalizer = model.obs_normalizer
        if isinstance(normalizer, EncodedNormalization):
            normalizer = normalizer.normalizer
        if not isinstance(normalizer, EmpiricalNormalization):
            raise TypeError(f"expected rsl-rl's EmpiricalNormalization, got {type(normalizer).__name__}")
        actor.normalizer.load_state_dict(copy.deepcopy(normalizer.state_dict()))
    return actor.to(torch.device("cpu")).eval()
