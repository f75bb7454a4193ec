"""ONNX export of a run's best actor: graph, parity, manifest, errors, and the export CLI."""

import argparse
import hashlib
import json
from importlib.metadata import version as distribution_version

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
from _export_support import _build_run_dir, env_observations, small_trained_actor

from primitives import get_spec
from primitives.cli import catalog, export
from primitives.export import ParityError, SpecMismatchError, export_actor, register_run
from primitives.export.parity import random_observations, torch_actions
from primitives.learners import Actor

# The manifest fields the issue lists, written out here rather than imported from the code.
ISSUE_FIELDS = {
    "primitive": None,
    "version": None,
    "observation": ("size", "slices", "frame", "sensor", "hash"),
    "control_rate_hz": None,
    "initiation": None,
    "termination": None,
    "action": ("size", "names", "low", "high"),
    "algorithm": None,
    "preset": None,
    "seed": None,
    "training_steps": None,
    "evaluation": ("mean_reward", "std_reward", "episode_rewards", "success_rate", "collision_rate"),
    "source_run": ("path",),
    "package_version": None,
    "onnx": ("opset", "sha256"),
}


def _cli(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="primitives")
    sub = parser.add_subparsers(dest="command", required=True)
    export.add_parsers(sub)
    catalog.add_parsers(sub)
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A store holding forward-to-goal@1, exported with parity on freshly recorded env observations."""
    root = tmp_path_factory.mktemp("export")
    manifest = register_run(_build_run_dir(root), root / "store")  # default path: records 1,000 env obs
    return root / "store", manifest


def test_round_trip_passes_checker_and_parity(exported):
    store, manifest = exported
    path = store / "forward-to-goal" / "1" / "actor.onnx"
    model = onnx.load(path)
    onnx.checker.check_model(model, full_check=True)
    assert [o.version for o in model.opset_import if o.domain in ("", "ai.onnx")] == [manifest["onnx"]["opset"]]
    dims = model.graph.input[0].type.tensor_type.shape.dim
    assert dims[0].dim_param and not dims[0].HasField("dim_value") and dims[1].dim_value == 414
    assert {"Sub", "Div"} <= {node.op_type for node in model.graph.node}  # normaliser folded into the graph

    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    actor = small_trained_actor()
    for obs in (random_observations(env_observations(), 1000, seed=1), env_observations()):
        onnx_actions = session.run(None, {"obs": obs})[0]
        assert np.abs(onnx_actions - torch_actions(actor, obs)).max() <= 1e-5
        assert onnx_actions.shape == (1000, 2) and np.abs(onnx_actions).max() <= 1.0
    assert max(manifest["onnx"]["parity"].values()) <= 1e-5


def test_manifest_is_complete_and_hash_verified(exported):
    store, manifest = exported
    on_disk = json.loads((store / "forward-to-goal" / "1" / "manifest.json").read_text())
    assert on_disk == manifest
    for key, inner in ISSUE_FIELDS.items():
        assert key in manifest, key
        for sub in inner or ():
            assert sub in manifest[key], f"{key}.{sub}"
    spec = get_spec("forward-to-goal")
    assert manifest["observation"]["slices"]["lidar_hit_point"] == [114, 414]
    assert manifest["observation"]["sensor"] == {
        "beams": 100,
        "field_of_view_deg": 270.0,
        "min_range_m": 0.25,
        "max_range_m": 8.0,
    }
    assert manifest["initiation"] == [c.to_dict() for c in spec.initiation]
    assert manifest["termination"] == [c.to_dict() for c in spec.termination]
    assert (manifest["algorithm"], manifest["preset"], manifest["seed"]) == ("td3", "thesis", 7)
    assert manifest["training_steps"] == 2000 and manifest["evaluation"]["mean_reward"] == 123.5
    assert manifest["package_version"] == distribution_version("diffdrive-primitives")
    data = (store / "forward-to-goal" / "1" / "actor.onnx").read_bytes()
    assert manifest["onnx"]["sha256"] == hashlib.sha256(data).hexdigest()


def test_essential_fields_are_onnx_metadata(exported):
    store, manifest = exported
    model = onnx.load(store / "forward-to-goal" / "1" / "actor.onnx")
    props = {p.key: p.value for p in model.metadata_props}
    assert props["primitive"] == "forward-to-goal" and props["version"] == "1"
    assert props["observation_hash"] == manifest["observation"]["hash"]
    assert json.loads(props["action_low"]) == [-1.0, -1.0] and props["algorithm"] == "td3"
    assert model.model_version == 1


def test_export_without_normaliser(tmp_path):
    actor = small_trained_actor(normalize_obs=False, steps=50)
    result = export_actor(actor, get_spec("forward-to-goal"), env_observations=env_observations())
    assert {"Sub", "Div"}.isdisjoint(node.op_type for node in result.model.graph.node)
    assert max(result.parity.values()) <= 1e-5


class _BatchDependentActor(Actor):
    """Behaves differently for batch 1 (what the tracer sees) and larger batches: parity must break."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        actions = super().forward(obs)
        return actions if obs.shape[0] == 1 else -actions


@pytest.mark.filterwarnings("ignore::torch.jit.TracerWarning")  # the tracer's own hint at the problem
def test_export_fails_when_parity_breaks():
    actor = _BatchDependentActor(414, 2, normalize_obs=True)
    actor.load_state_dict(small_trained_actor().state_dict())
    with pytest.raises(ParityError, match=r"differs from the torch actor by .* expected at most 1e-05"):
        export_actor(actor.eval(), get_spec("forward-to-goal"), env_observations=env_observations())


def test_export_refuses_an_actor_of_the_wrong_size():
    with pytest.raises(SpecMismatchError, match=r"410 observations .* expects 414 -> 2"):
        export_actor(Actor(410, 2), get_spec("forward-to-goal"))


@pytest.mark.parametrize(
    ("overrides", "error", "message"),
    [
        ({"state": "running"}, ValueError, r"is 'running' \(status.json\), expected 'finished'"),
        ({"primitive": "reverse-park"}, ValueError, r"unknown primitive 'reverse-park'"),
    ],
)
def test_register_run_checks_the_run(tmp_path, overrides, error, message):
    run = _build_run_dir(tmp_path, **overrides)
    with pytest.raises(error, match=message):
        register_run(run, tmp_path / "store", env_observations=env_observations())
    assert not (tmp_path / "store" / "forward-to-goal").exists()


def test_register_run_reports_missing_files(tmp_path):
    run = _build_run_dir(tmp_path)
    (run / "best" / "actor.pt").unlink()
    with pytest.raises(FileNotFoundError, match=r"has no best actor: .*actor.pt is missing"):
        register_run(run, tmp_path / "store", env_observations=env_observations())
    (run / "config.json").write_text(json.dumps({"primitive": "forward-to-goal"}))
    with pytest.raises(ValueError, match=r"lacks algo, preset, seed, total_steps, world"):
        register_run(run, tmp_path / "store", env_observations=env_observations())


def test_cli_export_list_and_show(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("primitives.export.register.export_actor", _export_with_cached_observations)
    store = tmp_path / "store"
    assert _cli("export", str(_build_run_dir(tmp_path, algo="ddpg", preset="tuned")), "--store", str(store)) == 0
    out = capsys.readouterr().out
    assert "registered forward-to-goal@1" in out and "ddpg (preset tuned)" in out and str(store) in out

    assert _cli("list", "--store", str(store)) == 0
    out = capsys.readouterr().out
    assert "forward-to-goal  1        ddpg  tuned   7" in out and "123.50 ± 4.25" in out and "50%" in out

    assert _cli("show", "forward-to-goal@1", "--store", str(store)) == 0
    out = capsys.readouterr().out
    assert out.startswith("forward-to-goal@1\n") and "(verified)" in out and "100 beams, 270.0°" in out
    assert "speed <= 0.6" in out and "collided == 1" in out and "opset 17" in out

    assert _cli("show", "forward-to-goal", "--json", "--store", str(store)) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["algorithm"] == "ddpg"
    assert shown["source_run"]["path"] == str(tmp_path / "run")  # outside the working directory: absolute

    monkeypatch.chdir(tmp_path)  # a run under the working directory is named relative to it, as in a checkout
    assert _cli("export", "run", "--store", "store") == 0
    assert json.loads((store / "forward-to-goal" / "2" / "manifest.json").read_text())["source_run"]["path"] == "run"


def _export_with_cached_observations(actor, spec, env_observations=None, **kwargs):
    return export_actor(actor, spec, env_observations=_cached_observations(), **kwargs)


_cached_observations = env_observations
