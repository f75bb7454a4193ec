"""The artifact store: ``<root>/<primitive>/<version>/{actor.onnx, manifest.json}`` plus ``index.json``.

Where the store is (first that applies):

1. an explicit ``store`` argument (the CLI's ``--store DIR``);
2. the ``PRIMITIVES_STORE`` environment variable;
3. ``exports/`` in the project checkout this package runs from (the nearest ancestor of the
   package source whose ``pyproject.toml`` names ``diffdrive-primitives``);
4. ``./exports`` in the current directory (an installed, non-editable package).

Versions are integers from 1 per primitive. ``publish`` holds an exclusive ``fcntl.flock`` on
``<root>/.lock`` while it picks the next version, writes the version into a staging directory,
renames it into place (a directory that exists is never replaced) and rewrites the index through
a temporary file and a rename; concurrent exports therefore get distinct versions, readers never
see a partial version or index, and published versions are never overwritten. Version folders
are readable by every user (0755). Without ``index.json`` the store reads its versions from their
manifests.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from primitives.atomic import atomic_write_bytes, atomic_write_json
from primitives.export.errors import ArtifactError, ArtifactNotFoundError
from primitives.export.manifest import MANIFEST_FILE, index_entry, read_manifest

STORE_ENV_VAR = "PRIMITIVES_STORE"
INDEX_FILE = "index.json"
LOCK_FILE = ".lock"
INDEX_FORMAT = 1
DISTRIBUTION_MARKER = 'name = "diffdrive-primitives"'


def _project_root() -> Path | None:
    for parent in Path(__file__).resolve().parents:
        pyproject = parent / "pyproject.toml"
        if pyproject.is_file() and DISTRIBUTION_MARKER in pyproject.read_text(encoding="utf-8"):
            return parent
    return None


def resolve_store_root(store: str | os.PathLike | None = None) -> Path:
    """The store directory: ``store`` > ``$PRIMITIVES_STORE`` > the project's ``exports/`` > ``./exports``."""
    if store is not None:
        return Path(store).expanduser().resolve()
    if os.environ.get(STORE_ENV_VAR):
        return Path(os.environ[STORE_ENV_VAR]).expanduser().resolve()
    project = _project_root()
    return (project / "exports") if project is not None else (Path.cwd() / "exports").resolve()


def parse_ref(ref: str) -> tuple[str, int | None]:
    """``"name"`` or ``"name@latest"`` -> ``(name, None)``; ``"name@3"`` -> ``(name, 3)``."""
    name, _, version = ref.partition("@")
    if not name:
        raise ValueError(f"{ref!r} names no primitive; expected NAME or NAME@VERSION, e.g. forward-to-goal@3")
    if version in ("", "latest"):
        return name, None
    if not version.isdigit() or int(version) < 1:
        raise ValueError(
            f"version {version!r} in {ref!r} is not a positive integer; expected NAME or NAME@VERSION, "
            "e.g. forward-to-goal@3"
        )
    return name, int(version)


@dataclass(frozen=True)
class Artifact:
    """What ``publish`` writes for one version: file name -> bytes, and its index entry."""

    files: Mapping[str, bytes]
    manifest: Mapping[str, Any]


class ArtifactStore:
    """Exported primitives under one root directory (see the module doc for layout and safety)."""

    def __init__(self, root: str | os.PathLike | None = None) -> None:
        self.root = resolve_store_root(root)

    def __repr__(self) -> str:
        return f"ArtifactStore({str(self.root)!r})"

    @property
    def index_path(self) -> Path:
        """``<root>/index.json``."""
        return self.root / INDEX_FILE

    def version_dir(self, primitive: str, version: int) -> Path:
        """``<root>/<primitive>/<version>``."""
        return self.root / primitive / str(int(version))

    # -- reading ------------------------------------------------------------------------------
    def index(self) -> dict[str, dict[int, dict[str, Any]]]:
        """Map primitive -> version -> index entry; an empty dict when nothing was exported yet.

        A missing ``index.json`` is read from the version folders' manifests instead, so versions
        are never hidden by a deleted index (the next ``publish`` writes it again).
        """
        if not self.index_path.exists():
            return self._scan_manifests()
        try:
            data = json.loads(self.index_path.read_text(encoding="utf-8"))
            return {
                name: {int(v): entry for v, entry in versions.items()} for name, versions in data["primitives"].items()
            }
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as error:
            raise ArtifactError(
                f"store index {self.index_path} is unreadable ({error}); restore it, or rebuild it from "
                "the manifests with ArtifactStore(...).rebuild_index()"
            ) from error

    def primitives(self) -> list[str]:
        """Primitives with at least one version, sorted."""
        return sorted(name for name, versions in self.index().items() if versions)

    def versions(self, primitive: str) -> list[int]:
        """Versions of ``primitive`` in the index, ascending (empty if none)."""
        return sorted(self.index().get(primitive, {}))

    def resolve(self, ref: str) -> tuple[str, int]:
        """``"name[@version]"`` -> ``(name, version)`` of an indexed version; the latest if none given."""
        name, version = parse_ref(ref)
        versions = self.versions(name)
        if not versions:
            known = ", ".join(self.primitives()) or "none"
            raise ArtifactNotFoundError(
                f"no exported versions of {name!r} in the store at {self.root} "
                f"(exported primitives: {known}); "
                "export a finished run with `primitives export RUN_DIR`"
            )
        if version is None:
            return name, versions[-1]
        if version not in versions:
            raise ArtifactNotFoundError(
                f"{name}@{version} is not in the store at {self.root}; its versions are {', '.join(map(str, versions))}"
            )
        return name, version

    def manifest(self, ref: str) -> dict[str, Any]:
        """The checked manifest of ``ref`` (not verifying the ONNX file; ``OnnxPolicy`` does)."""
        name, version = self.resolve(ref)
        return read_manifest(self.version_dir(name, version) / MANIFEST_FILE)

    # -- writing ------------------------------------------------------------------------------
    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        self.root.mkdir(parents=True, exist_ok=True)
        with open(self.root / LOCK_FILE, "a+b") as lock:
            fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock.fileno(), fcntl.LOCK_UN)

    def _next_version(self, primitive: str, index: Mapping[str, Mapping[int, Any]]) -> int:
        taken = set(index.get(primitive, {}))
        primitive_dir = self.root / primitive
        if primitive_dir.is_dir():  # a version left behind by a crash before its index update
            taken |= {int(p.name) for p in primitive_dir.iterdir() if p.name.isdigit()}
        return max(taken, default=0) + 1

    def _write_index(self, index: Mapping[str, Mapping[int, Any]]) -> None:

        data = {
            "format": INDEX_FORMAT,
            "primitives": {
                name: {str(v): versions[v] for v in sorted(versions)} for name, versions in sorted(index.items())
            },
        }
        atomic_write_json(self.index_path, data)

    def publish(self, primitive: str, build: Callable[[int], Artifact]) -> int:
        """Add the next version of ``primitive``: ``build(version)`` makes its files; returns the version.

        ``build`` runs under the store's lock, so it should only serialise (milliseconds).
        """
        if not primitive or "/" in primitive or primitive.startswith("."):
            raise ValueError(f"primitive name {primitive!r} cannot name a store directory")

        with self._locked():
            index = self.index()
            version = self._next_version(primitive, index)
            artifact = build(version)
            target = self.version_dir(primitive, version)
            target.parent.mkdir(parents=True, exist_ok=True)
            staging = Path(tempfile.mkdtemp(prefix=f".staging-{version}-", dir=target.parent))
            try:
                staging.chmod(0o755)  # mkdtemp makes it owner-only; a version is for every user to load
                for name, data in artifact.files.items():
                    atomic_write_bytes(staging / name, data)
                if target.exists():
                    raise FileExistsError(f"{target} already exists; versions are never overwritten")
                os.rename(staging, target)
            except BaseException:
                shutil.rmtree(staging, ignore_errors=True)
                raise
            index.setdefault(primitive, {})[version] = index_entry(artifact.manifest)
            self._write_index(index)
        return version

    def rebuild_index(self) -> dict[str, dict[int, dict[str, Any]]]:
        """Rewrite the index from the manifests on disk (after a crash or a damaged index)."""
        with self._locked():
            index = self._scan_manifests()
            self._write_index(index)
        return index

    def _scan_manifests(self) -> dict[str, dict[int, dict[str, Any]]]:
        index: dict[str, dict[int, dict[str, Any]]] = {}
        for manifest_path in sorted(self.root.glob(f"*/*/{MANIFEST_FILE}")):
            if manifest_path.parent.name.isdigit():
                manifest = read_manifest(manifest_path)
                versions = index.setdefault(manifest["primitive"], {})
                versions[int(manifest["version"])] = index_entry(manifest)
        return index
