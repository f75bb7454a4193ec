"""Torch actor -> checked ONNX graph: raw float32 observations in, actions in [-1, 1] out."""

from __future__ import annotations

import copy
import io
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import onnx
import torch

from primitives.export.errors import SpecMismatchError
from primitives.export.manifest import INPUT_NAME, OUTPUT_NAME
from primitives.export.parity import (
    PARITY_ATOL,
    PARITY_SAMPLES,
    check_parity,
    random_observations,
    record_observations,
)
from primitives.learners.networks import Actor
from primitives.spec import PrimitiveSpec

ONNX_OPSET = 17
"""Opset of exported graphs (supported by onnxruntime >= 1.14)."""
PRODUCER = "diffdrive-primitives"


@dataclass(frozen=True)
class ExportedActor:
    """A checked ONNX graph of an actor, before it gets its manifest metadata.

    Attributes:
        model: the graph: input ``obs (batch, obs_dim) float32``, output ``action (batch, action_dim)``.
        opset: its ONNX opset.
        parity: observation set name -> max |onnxruntime - torch| on it.
    """

    model: onnx.ModelProto
    opset: int
    parity: Mapping[str, float]

    def serialize(self, metadata: Mapping[str, str], version: int, producer_version: str) -> bytes:
        """The ONNX file's bytes with ``metadata`` as ``metadata_props`` and ``version`` as model_version."""
        model = onnx.ModelProto()
        model.CopyFrom(self.model)
        del model.metadata_props[:]
        for key, value in metadata.items():
            model.metadata_props.add(key=key, value=value)
        model.model_version = int(version)
        model.producer_name, model.producer_version = PRODUCER, producer_version
        return model.SerializeToString()


def _check_dims(actor: Actor, spec: PrimitiveSpec) -> None:
    action_dim = len(spec.action_low)
    if (actor.obs_dim, actor.action_dim) != (spec.obs_size, action_dim):
        raise SpecMismatchError(
            f"actor maps {actor.obs_dim} observations to {actor.action_dim} actions; primitive {spec.name!r} "
            f"expects {spec.obs_size} -> {action_dim}"
        )


def _to_onnx(actor: torch.nn.Module, obs_dim: int, opset: int) -> bytes:
    buffer = io.BytesIO()
    with torch.no_grad(), warnings.catch_warnings():
        # The TorchScript exporter is deprecated in torch 2.9+ but is ~50x faster here, needs no
        # extra dependencies and gives the same 8-node graph as the dynamo exporter.
        warnings.filterwarnings("ignore", category=DeprecationWarning)
        torch.onnx.export(
            actor,
            (torch.zeros(1, obs_dim),),
            buffer,
            input_names=[INPUT_NAME],
            output_names=[OUTPUT_NAME],
            dynamic_axes={INPUT_NAME: {0: "batch"}, OUTPUT_NAME: {0: "batch"}},
            opset_version=opset,
            dynamo=False,
        )
    return buffer.getvalue()


def export_actor(
    actor: Actor,
    spec: PrimitiveSpec,
    *,
    env_observations: np.ndarray | None = None,
    opset: int = ONNX_OPSET,
    atol: float = PARITY_ATOL,
) -> ExportedActor:
    """Export ``actor`` (its observation normaliser folded in) and prove the graph right.

    The graph passes ``onnx.checker.check_model(full_check=True)``, and onnxruntime matches torch
    within ``atol`` on ``env_observations`` ``(n, obs_size)`` float32 (default: 1,000 recorded from
    ``spec``'s training world, a few seconds) and on 1,000 random observations spanning their
    per-feature ranges (``parity.random_observations``). A mismatch
    raises ParityError, a wrong actor size SpecMismatchError. ``actor`` itself is not modified.
    """
    _check_dims(actor, spec)
    module = copy.deepcopy(actor).cpu().eval()
    model_bytes = _to_onnx(module, spec.obs_size, opset)
    model = onnx.load_from_string(model_bytes)
    onnx.checker.check_model(model, full_check=True)
    if env_observations is None:
        env_observations = record_observations(spec, PARITY_SAMPLES)
    env_observations = np.ascontiguousarray(env_observations, dtype=np.float32)
    if env_observations.ndim != 2 or env_observations.shape[1] != spec.obs_size or len(env_observations) == 0:
        raise ValueError(f"env_observations has shape {env_observations.shape}, expected (n, {spec.obs_size})")
    observation_sets = {"random": random_observations(env_observations, PARITY_SAMPLES), "env": env_observations}
    parity = check_parity(module, model_bytes, observation_sets, atol=atol, input_name=INPUT_NAME)
    return ExportedActor(model=model, opset=opset, parity=parity)
