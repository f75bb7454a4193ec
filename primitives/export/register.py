"""Finished run -> a new verified version in the store (``primitives export`` and ``train --register``)."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from primitives.export.manifest import MANIFEST_FILE, ONNX_FILE, build_manifest, onnx_metadata
from primitives.export.onnx_export import export_actor
from primitives.export.policy import OnnxPolicy
from primitives.export.source_run import read_finished_run
from primitives.export.store import Artifact, ArtifactStore
from primitives.learners.actor_file import load_actor
from primitives.registry import get_spec


def register_run(
    run_dir: str | os.PathLike,
    store: str | os.PathLike | None = None,
    *,
    env_observations: np.ndarray | None = None,
) -> dict[str, Any]:
    """Export the best actor of the finished run ``run_dir`` as the next version of its primitive.

    Checks the graph and its parity with torch (``export_actor``; ``env_observations`` ``(n, 414)``
    float32 replaces the 1,000 recorded from the env), writes ``actor.onnx`` and ``manifest.json`` to
    ``<store>/<primitive>/<version>/`` (store rule: ``resolve_store_root``), loads it back through
    ``OnnxPolicy`` to verify it, and returns the manifest. Works for TD3 and DDPG runs alike.
    """
    run = read_finished_run(Path(run_dir))
    spec = get_spec(run.config["primitive"])
    exported = export_actor(load_actor(run.actor_path), spec, env_observations=env_observations)

    def build(version: int) -> Artifact:
        manifest = build_manifest(spec, run, version, sha256="", opset=exported.opset, parity=exported.parity)
        data = exported.serialize(onnx_metadata(manifest), version, manifest["package_version"])
        manifest["onnx"]["sha256"] = hashlib.sha256(data).hexdigest()
        encoded = (json.dumps(manifest, indent=2) + "\n").encode("utf-8")
        return Artifact(files={ONNX_FILE: data, MANIFEST_FILE: encoded}, manifest=manifest)

    artifacts = ArtifactStore(store)
    version = artifacts.publish(spec.name, build)
    return OnnxPolicy(artifacts.version_dir(spec.name, version)).manifest


__all__ = ["register_run"]
