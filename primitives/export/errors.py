"""What can go wrong with an exported primitive, as exception types the caller can tell apart."""

from __future__ import annotations


class ArtifactError(ValueError):
    """An exported artifact (manifest, ONNX file, index) is malformed or inconsistent."""


class IntegrityError(ArtifactError):
    """``actor.onnx`` does not have the sha256 its manifest records (corrupt or modified)."""


class SpecMismatchError(ArtifactError):
    """The artifact's observation or action spec differs from what the caller or the registry expects."""


class ParityError(ArtifactError):
    """onnxruntime's actions differ from the torch actor's by more than the tolerance."""


class ArtifactNotFoundError(FileNotFoundError):
    """The store holds no such primitive or version."""


class ObservationError(ValueError):
    """An observation handed to a policy has the wrong shape or dtype, or is not finite."""
