"""Running an exported primitive: ``OnnxPolicy`` (an onnxruntime session) and ``load``."""

from __future__ import annotations

import hashlib
import os
import threading
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort

from envs.layout import OBS_LIMIT
from primitives.export.contract import conditions_from_data, observation_spec, spec_differences, spec_hash
from primitives.export.errors import ArtifactError, IntegrityError, ObservationError, SpecMismatchError
from primitives.export.manifest import MANIFEST_FILE, onnx_metadata, read_manifest
from primitives.export.store import ArtifactStore
from primitives.registry import get_spec, primitive_names
from primitives.spec import Condition


def _session_options() -> ort.SessionOptions:
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1  # a 414 -> 400 -> 300 -> 2 MLP: threads cost more than they save
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    return options


class OnnxPolicy:
    """An exported primitive's actor, verified, behind an onnxruntime session.

    ``OnnxPolicy(directory)`` reads ``manifest.json`` and ``actor.onnx`` of one version, checks the
    file's sha256 against the manifest, the manifest's observation spec against its own hash and
    against the primitive as registered in this package (when it is), and the graph's inputs and
    metadata against the manifest. Any mismatch raises (IntegrityError, SpecMismatchError,
    ArtifactError) naming what differs. ``verify_spec=False`` skips the comparison with the
    registered primitive (for inspecting an artifact of an older spec); the hash is always checked.

    The session runs on one thread with all graph optimisations; a single observation goes through
    preallocated, bound input and output buffers (guarded by a lock, so threads may share a policy).

    Attributes:
        manifest: the version's manifest (see ``primitives.export.manifest``).
        directory: the version's directory.
        obs_size, action_size: 414 and 2 for forward-to-goal.
        action_low, action_high: ``(action_size,)`` float32 bounds.
    """

    def __init__(self, directory: str | os.PathLike, *, verify_spec: bool = True) -> None:
        self.directory = Path(directory)
        self.manifest: dict[str, Any] = read_manifest(self.directory / MANIFEST_FILE)
        model_bytes = self._verified_bytes()
        if verify_spec:
            self._verify_observation_spec()
        try:
            self._session = ort.InferenceSession(model_bytes, _session_options(), providers=["CPUExecutionProvider"])
        except Exception as error:  # onnxruntime raises its own types for a bad graph
            raise ArtifactError(f"onnxruntime cannot load {self._onnx_path}: {error}") from error
        self._verify_graph()
        self.obs_size = int(self.manifest["observation"]["size"])
        self.action_size = int(self.manifest["action"]["size"])
        self.action_low = np.asarray(self.manifest["action"]["low"], dtype=np.float32)
        self.action_high = np.asarray(self.manifest["action"]["high"], dtype=np.float32)
        self._input, self._output = self.manifest["onnx"]["input"], self.manifest["onnx"]["output"]
        self._prepare_single()

    # -- verification -------------------------------------------------------------------------
    @property
    def _onnx_path(self) -> Path:
        return self.directory / self.manifest["onnx"]["file"]

    def _verified_bytes(self) -> bytes:
        path = self._onnx_path
        if not path.is_file():
            raise ArtifactError(f"{self.ref} has no ONNX file: {path} is missing")
        data = path.read_bytes()
        digest, expected = hashlib.sha256(data).hexdigest(), self.manifest["onnx"]["sha256"]
        if digest != expected:
            raise IntegrityError(
                f"{path} has sha256 {digest} but its manifest records {expected}: the file is corrupt or was "
                "modified; restore it or re-export the run with `primitives export RUN_DIR`"
            )
        return data

    def _verify_observation_spec(self) -> None:
        found = self.manifest["observation"]
        if spec_hash(found) != found["hash"]:
            raise SpecMismatchError(
                f"observation spec in {self.directory / MANIFEST_FILE} hashes to {spec_hash(found)}, but the "
                f"manifest records {found['hash']}: the manifest was edited; re-export the run"
            )
        if self.primitive not in primitive_names():
            return  # a primitive this package does not define: the manifest is the only contract
        expected = observation_spec(get_spec(self.primitive))
        if expected["hash"] != found["hash"]:
            differences = "; ".join(spec_differences(expected, found)) or "hashes differ"
            raise SpecMismatchError(
                f"{self.ref} was exported for another observation spec than primitive {self.primitive!r} has "
                f"now ({differences}); expected hash {expected['hash']}, artifact has {found['hash']}; "
                "re-export a run trained with the current spec"
            )

    def _verify_graph(self) -> None:
        inputs, outputs = self._session.get_inputs(), self._session.get_outputs()
        onnx_info = self.manifest["onnx"]
        size = self.manifest["observation"]["size"]
        input_names, output_names = [i.name for i in inputs], [o.name for o in outputs]
        if input_names != [onnx_info["input"]] or output_names != [onnx_info["output"]]:
            raise SpecMismatchError(
                f"{self._onnx_path} has inputs {input_names} and outputs {output_names}; "
                f"its manifest expects [{onnx_info['input']!r}] -> [{onnx_info['output']!r}]"
            )
        shape, dtype = inputs[0].shape, inputs[0].type
        if len(shape) != 2 or shape[1] != size or isinstance(shape[0], int) or dtype != "tensor(float)":
            raise SpecMismatchError(
                f"{self._onnx_path} takes {dtype} of shape {shape}; its manifest expects float32 of shape "
                f"(batch, {size}) with a dynamic batch axis"
            )
        metadata = self._session.get_modelmeta().custom_metadata_map
        expected = onnx_metadata(self.manifest)
        essential = ("primitive", "version", "observation_hash")
        wrong = [key for key in essential if metadata.get(key) != expected[key]]
        if wrong:
            found = {key: metadata.get(key) for key in wrong}
            raise SpecMismatchError(
                f"{self._onnx_path} metadata {found} does not match its manifest "
                f"({ {key: expected[key] for key in wrong} })"
            )

    # -- running ------------------------------------------------------------------------------
    def _prepare_single(self) -> None:
        self._lock = threading.Lock()
        self._single_shape = (self.obs_size,)
        self._single_in = np.zeros((1, self.obs_size), dtype=np.float32)
        self._single_out = np.zeros((1, self.action_size), dtype=np.float32)
        self._binding = self._session.io_binding()
        self._binding.bind_ortvalue_input(self._input, ort.OrtValue.ortvalue_from_numpy(self._single_in))
        self._binding.bind_ortvalue_output(self._output, ort.OrtValue.ortvalue_from_numpy(self._single_out))

    def _observation_error(self, obs: np.ndarray) -> ObservationError | None:
        if obs.dtype != np.float32:
            return ObservationError(
                f"observation has dtype {obs.dtype}, primitive {self.primitive!r} expects float32; "
                "convert it with obs.astype(np.float32)"
            )
        if obs.ndim not in (1, 2) or obs.shape[-1] != self.obs_size or obs.size == 0:
            return ObservationError(
                f"observation has shape {obs.shape}, primitive {self.primitive!r} expects ({self.obs_size},) "
                f"or (batch, {self.obs_size})"
            )
        finite = np.isfinite(obs)
        if not finite.all():
            bad = ~finite
            where = np.argwhere(bad)[0].tolist()
            return ObservationError(
                f"observation holds {int(bad.sum())} non-finite value(s), first {obs[tuple(where)]} at index "
                f"{tuple(where) if obs.ndim == 2 else where[0]}; primitive {self.primitive!r} expects finite "
                "float32 values"
            )
        beyond = np.abs(obs) > OBS_LIMIT
        if beyond.any():
            where = np.argwhere(beyond)[0].tolist()
            return ObservationError(
                f"observation holds {int(beyond.sum())} value(s) beyond +-{OBS_LIMIT:g}, first {obs[tuple(where)]} at "
                f"index {tuple(where) if obs.ndim == 2 else where[0]}; primitive {self.primitive!r} expects values "
                f"within +-{OBS_LIMIT:g} (m, m/s, rad/s)"
            )
        return None

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions for one observation or a batch of them.

        ``obs``: ``(obs_size,)`` -> ``(action_size,)``, or ``(B, obs_size)`` -> ``(B, action_size)``.
        It must be float32, finite and within +-``OBS_LIMIT``; otherwise an ObservationError says what is wrong and what
        is expected. Actions are float32 in ``[action_low, action_high]`` (a fresh array per call).
        """
        obs = np.asarray(obs)
        # The composer's case first, with the fewest checks; anything else gets the full diagnosis.
        if obs.shape == self._single_shape and obs.dtype == np.float32 and (np.abs(obs) <= OBS_LIMIT).all():
            with self._lock:
                self._single_in[0] = obs
                self._session.run_with_iobinding(self._binding)
                return self._single_out[0].copy()
        error = self._observation_error(obs)
        if error is not None:
            raise error
        return self._session.run([self._output], {self._input: np.ascontiguousarray(obs)})[0]

    __call__ = act

    # -- description --------------------------------------------------------------------------
    @property
    def primitive(self) -> str:
        """The primitive's registry name."""
        return self.manifest["primitive"]

    @property
    def version(self) -> int:
        """The exported version."""
        return int(self.manifest["version"])

    @property
    def ref(self) -> str:
        """``"<primitive>@<version>"``."""
        return f"{self.primitive}@{self.version}"

    @property
    def control_rate_hz(self) -> float:
        """Env steps per second the actor was trained at."""
        return float(self.manifest["control_rate_hz"])

    @property
    def initiation(self) -> tuple[Condition, ...]:
        """When the primitive may start."""
        return conditions_from_data(self.manifest["initiation"])

    @property
    def termination(self) -> tuple[Condition, ...]:
        """What ends it."""
        return conditions_from_data(self.manifest["termination"])

    @property
    def success(self) -> tuple[Condition, ...]:
        """When it succeeded."""
        return conditions_from_data(self.manifest["success"])

    def __repr__(self) -> str:
        return f"OnnxPolicy({self.ref!r}, {self.obs_size} -> {self.action_size}, {str(self.directory)!r})"


def load(ref: str, store: str | os.PathLike | None = None, *, verify_spec: bool = True) -> OnnxPolicy:
    """The exported policy ``"name"`` (latest version) or ``"name@version"`` from the store.

    ``store`` defaults to ``primitives.export.resolve_store_root()``'s rule. A missing primitive or
    version raises ArtifactNotFoundError listing what the store has; verification errors are those of
    ``OnnxPolicy``.
    """
    artifacts = ArtifactStore(store)
    name, version = artifacts.resolve(ref)
    return OnnxPolicy(artifacts.version_dir(name, version), verify_spec=verify_spec)


__all__ = ["OnnxPolicy", "load"]
