"""Exported primitives: ONNX export of a run's best actor, the artifact store, and loading a policy."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from primitives.export.errors import (
    ArtifactError,
    ArtifactNotFoundError,
    IntegrityError,
    ObservationError,
    ParityError,
    SpecMismatchError,
)
from primitives.export.policy import OnnxPolicy, load
from primitives.export.store import STORE_ENV_VAR, ArtifactStore, parse_ref, resolve_store_root

if TYPE_CHECKING:
    from primitives.export.onnx_export import ExportedActor, export_actor
    from primitives.export.register import register_run

_NEEDS_TORCH = {
    "ExportedActor": "primitives.export.onnx_export",
    "export_actor": "primitives.export.onnx_export",
    "register_run": "primitives.export.register",
}
"""Imported on first use, so loading and running a policy never imports torch or onnx."""


def __getattr__(name: str) -> Any:
    if name in _NEEDS_TORCH:
        import importlib

        return getattr(importlib.import_module(_NEEDS_TORCH[name]), name)
    raise AttributeError(f"module 'primitives.export' has no attribute {name!r}")


__all__ = [
    "STORE_ENV_VAR",
    "ArtifactError",
    "ArtifactNotFoundError",
    "ArtifactStore",
    "ExportedActor",
    "IntegrityError",
    "ObservationError",
    "OnnxPolicy",
    "ParityError",
    "SpecMismatchError",
    "export_actor",
    "load",
    "parse_ref",
    "register_run",
    "resolve_store_root",
]
