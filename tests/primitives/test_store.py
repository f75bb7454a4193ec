"""The artifact store: versions, the index, concurrent exports and where the store lives."""

import hashlib
import json
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from _export_support import _build_run_dir, env_observations

import primitives
from primitives.export import (
    STORE_ENV_VAR,
    ArtifactError,
    ArtifactNotFoundError,
    ArtifactStore,
    load,
    parse_ref,
    register_run,
    resolve_store_root,
)

REPO = Path(__file__).resolve().parents[2]


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _register(tmp_path: Path, store: Path, name: str, **overrides) -> dict:
    run = _build_run_dir(tmp_path, name=name, **overrides)
    return register_run(run, store, env_observations=env_observations())


def test_second_export_is_a_new_version_and_leaves_the_first_intact(tmp_path):
    store = tmp_path / "store"
    first = _register(tmp_path, store, "run-a")
    v1 = store / "forward-to-goal" / "1"
    before = {p.name: _digest(p) for p in v1.iterdir()}
    second = _register(tmp_path, store, "run-b", algo="ddpg", seed=3)

    assert (first["version"], second["version"]) == (1, 2)
    assert {p.name: _digest(p) for p in v1.iterdir()} == before
    assert ArtifactStore(store).versions("forward-to-goal") == [1, 2]
    assert load("forward-to-goal", store).version == 2
    policy = load("forward-to-goal@1", store)
    assert (policy.version, policy.manifest["algorithm"], policy.manifest["seed"]) == (1, "td3", 7)
    assert sorted(p.name for p in (store / "forward-to-goal").iterdir()) == ["1", "2"]  # no staging left


def test_a_version_directory_without_index_entry_is_never_reused(tmp_path):
    store = tmp_path / "store"
    _register(tmp_path, store, "run-a")
    orphan = store / "forward-to-goal" / "2"  # as left by a crash between rename and index update
    orphan.mkdir()
    (orphan / "keep").write_text("mine")
    assert _register(tmp_path, store, "run-b")["version"] == 3
    assert (orphan / "keep").read_text() == "mine"


def test_corrupt_index_is_reported_and_can_be_rebuilt(tmp_path):
    store = tmp_path / "store"
    _register(tmp_path, store, "run-a")
    _register(tmp_path, store, "run-b")
    index_path = store / "index.json"
    good = json.loads(index_path.read_text())
    index_path.write_text("{not json")
    with pytest.raises(ArtifactError, match=r"index .*index.json is unreadable .*rebuild_index\(\)"):
        load("forward-to-goal", store)
    with pytest.raises(ArtifactError, match="unreadable"):
        _register(tmp_path, store, "run-c")
    assert sorted(p.name for p in (store / "forward-to-goal").iterdir()) == ["1", "2"]
    ArtifactStore(store).rebuild_index()
    assert json.loads(index_path.read_text()) == good


def test_a_deleted_index_is_read_from_the_versions_and_written_again(tmp_path):
    store = tmp_path / "store"
    _register(tmp_path, store, "run-a")
    _register(tmp_path, store, "run-b", seed=3)
    index_path = store / "index.json"
    good = json.loads(index_path.read_text())
    index_path.unlink()
    assert ArtifactStore(store).versions("forward-to-goal") == [1, 2]
    assert load("forward-to-goal@1", store).manifest["seed"] == 7
    assert _register(tmp_path, store, "run-c")["version"] == 3
    rebuilt = json.loads(index_path.read_text())
    assert sorted(rebuilt["primitives"]["forward-to-goal"]) == ["1", "2", "3"]
    assert {v: rebuilt["primitives"]["forward-to-goal"][v] for v in ("1", "2")} == good["primitives"]["forward-to-goal"]


def test_versions_are_readable_by_every_user(tmp_path):
    store = tmp_path / "store"
    _register(tmp_path, store, "run-a")
    version = store / "forward-to-goal" / "1"
    assert version.stat().st_mode & 0o777 == 0o755
    assert all(p.stat().st_mode & 0o044 == 0o044 for p in version.iterdir())


def test_missing_primitive_and_version_are_named(tmp_path):
    store = tmp_path / "store"
    with pytest.raises(ArtifactNotFoundError, match=r"no exported versions of 'forward-to-goal' .*none"):
        load("forward-to-goal", store)
    _register(tmp_path, store, "run-a")
    with pytest.raises(ArtifactNotFoundError, match=r"forward-to-goal@4 is not in the store .* versions are 1$"):
        load("forward-to-goal@4", store)
    with pytest.raises(ArtifactNotFoundError, match=r"'turn-to-heading' .*exported primitives: forward-to-goal"):
        load("turn-to-heading", store)


@pytest.mark.parametrize(
    ("ref", "expected"),
    [
        ("forward-to-goal", ("forward-to-goal", None)),
        ("forward-to-goal@latest", ("forward-to-goal", None)),
        ("forward-to-goal@3", ("forward-to-goal", 3)),
    ],
)
def test_parse_ref(ref, expected):
    assert parse_ref(ref) == expected


@pytest.mark.parametrize("ref", ["forward-to-goal@0", "forward-to-goal@v3", "forward-to-goal@-1", "@2"])
def test_parse_ref_rejects_bad_refs(ref):
    with pytest.raises(ValueError, match=r"expected NAME or NAME@VERSION"):
        parse_ref(ref)


def test_store_location_rule(tmp_path, monkeypatch):
    monkeypatch.delenv(STORE_ENV_VAR, raising=False)
    assert resolve_store_root() == REPO / "exports"  # the project's exports/, wherever the cwd is
    monkeypatch.chdir(tmp_path)
    assert resolve_store_root() == REPO / "exports"
    monkeypatch.setenv(STORE_ENV_VAR, str(tmp_path / "from-env"))
    assert resolve_store_root() == tmp_path / "from-env"
    assert resolve_store_root(tmp_path / "from-flag") == tmp_path / "from-flag"
    assert ArtifactStore().root == tmp_path / "from-env"


def test_top_level_load_uses_the_environment_store(tmp_path, monkeypatch):
    _register(tmp_path, tmp_path / "store", "run-a")
    monkeypatch.setenv(STORE_ENV_VAR, str(tmp_path / "store"))
    assert primitives.load("forward-to-goal").ref == "forward-to-goal@1"
    assert primitives.load("forward-to-goal@1").ref == "forward-to-goal@1"


# -- concurrency: separate processes, started together -----------------------------------------

_WORKER = textwrap.dedent(
    """
    import hashlib, json, sys, time
    from pathlib import Path
    import numpy as np
    from primitives import get_spec
    from primitives.export import register_run
    from primitives.export.manifest import build_manifest
    from primitives.export.source_run import read_finished_run
    from primitives.export.store import Artifact, ArtifactStore

    run_dir, root, obs, count, go = sys.argv[1], sys.argv[2], np.load(sys.argv[3]), int(sys.argv[4]), Path(sys.argv[5])
    tag, run, store = Path(run_dir).name, read_finished_run(run_dir), ArtifactStore(root)
    (go.parent / ("ready-" + tag)).touch()
    while not go.exists():
        time.sleep(0.002)
    register_run(run_dir, root, env_observations=obs)  # a real export ...
    for i in range(count):  # ... then a burst of slow publishes, to make the two processes collide

        def build(version):
            data = f"{tag}-{i}".encode()
            manifest = build_manifest(get_spec("forward-to-goal"), run, version, opset=17, parity={},
                                      sha256=hashlib.sha256(data).hexdigest())
            time.sleep(0.02)  # widen the critical section: without the lock, versions would collide
            return Artifact({"actor.onnx": data, "manifest.json": json.dumps(manifest).encode()}, manifest)

        store.publish("forward-to-goal", build)
    """
)


def test_concurrent_exports_get_distinct_versions_and_a_consistent_index(tmp_path):
    store, obs, go, bursts = tmp_path / "store", tmp_path / "obs.npy", tmp_path / "go", 5
    np.save(obs, env_observations())
    runs = [_build_run_dir(tmp_path, name=name, seed=seed) for name, seed in (("run-a", 1), ("run-b", 2))]
    argv = [[sys.executable, "-c", _WORKER, str(run), str(store), str(obs), str(bursts), str(go)] for run in runs]
    procs = [subprocess.Popen(args) for args in argv]
    deadline = time.monotonic() + 120
    while not all((tmp_path / f"ready-{run.name}").exists() for run in runs):
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs), "workers did not start"
        time.sleep(0.01)
    go.touch()  # both start at once
    assert [p.wait(timeout=120) for p in procs] == [0, 0]

    expected = list(range(1, 2 + 2 * bursts + 1))
    index = json.loads((store / "index.json").read_text())["primitives"]["forward-to-goal"]
    assert sorted(map(int, index)) == expected
    assert sorted(int(p.name) for p in (store / "forward-to-goal").iterdir()) == expected  # no staging left
    for version, entry in index.items():
        directory = store / "forward-to-goal" / version
        manifest = json.loads((directory / "manifest.json").read_text())
        assert manifest["version"] == int(version) == entry["version"]
        assert entry["sha256"] == manifest["onnx"]["sha256"] == _digest(directory / "actor.onnx")
    burst_files = {f"{run.name}-{i}".encode() for run in runs for i in range(bursts)}
    contents = {int(v): (store / "forward-to-goal" / v / "actor.onnx").read_bytes() for v in index}
    assert burst_files <= set(contents.values())
    exported = [v for v, data in contents.items() if data not in burst_files]
    assert sorted(load(f"forward-to-goal@{v}", store).manifest["seed"] for v in exported) == [1, 2]
