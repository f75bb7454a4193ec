"""Loading and running an exported policy: verification, observation checks, and driving the world."""

import hashlib
import json

import gymnasium as gym
import numpy as np
import pytest
from _export_support import _build_run_dir, env_observations, small_trained_actor

from primitives import get_spec
from primitives.export import (
    ArtifactError,
    IntegrityError,
    ObservationError,
    OnnxPolicy,
    SpecMismatchError,
    load,
    register_run,
)
from primitives.export.contract import spec_hash
from primitives.export.parity import torch_actions


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("policy")
    register_run(_build_run_dir(root), root / "store", env_observations=env_observations())
    return root / "store"


@pytest.fixture
def policy(store):
    return load("forward-to-goal@1", store)


@pytest.fixture
def copied_version(store, tmp_path):
    """A private copy of version 1's directory, to damage."""
    directory = tmp_path / "1"
    directory.mkdir()
    for name in ("actor.onnx", "manifest.json"):
        (directory / name).write_bytes((store / "forward-to-goal" / "1" / name).read_bytes())
    return directory


def test_act_single_and_batch_match_torch(policy):
    obs = env_observations()[:64]
    expected = torch_actions(small_trained_actor(), obs)
    single = policy.act(obs[0])
    assert single.shape == (2,) and single.dtype == np.float32
    np.testing.assert_allclose(single, expected[0], atol=1e-5, rtol=0)
    batch = policy.act(obs)
    assert batch.shape == (64, 2) and batch.dtype == np.float32
    np.testing.assert_allclose(batch, expected, atol=1e-5, rtol=0)
    single[:] = 99.0  # a fresh array per call: the caller may keep or modify it
    np.testing.assert_allclose(policy.act(obs[0]), expected[0], atol=1e-5, rtol=0)
    np.testing.assert_allclose(policy(obs[1]), expected[1], atol=1e-5, rtol=0)


def test_policy_describes_itself(policy):
    spec = get_spec("forward-to-goal")
    assert (policy.ref, policy.obs_size, policy.action_size) == ("forward-to-goal@1", 414, 2)
    assert policy.initiation == spec.initiation and policy.termination == spec.termination
    assert policy.success == spec.success and policy.control_rate_hz == spec.control_rate_hz
    np.testing.assert_array_equal(policy.action_low, [-1, -1])


def test_one_tampered_byte_fails_the_hash_check(copied_version):
    onnx_file = copied_version / "actor.onnx"
    data = bytearray(onnx_file.read_bytes())
    data[len(data) // 2] ^= 0x01
    onnx_file.write_bytes(bytes(data))
    expected = json.loads((copied_version / "manifest.json").read_text())["onnx"]["sha256"]
    message = rf"actor.onnx has sha256 [0-9a-f]{{64}} but its manifest records {expected}: the file is corrupt"
    with pytest.raises(IntegrityError, match=message):
        OnnxPolicy(copied_version)


def test_a_file_onnxruntime_cannot_read_is_reported(copied_version):
    garbage = b"not an onnx model"
    (copied_version / "actor.onnx").write_bytes(garbage)
    manifest = json.loads((copied_version / "manifest.json").read_text())
    manifest["onnx"]["sha256"] = hashlib.sha256(garbage).hexdigest()  # hash matches: the graph itself is bad
    (copied_version / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ArtifactError, match=r"onnxruntime cannot load .*actor.onnx"):
        OnnxPolicy(copied_version)


def test_missing_onnx_file_is_named(copied_version):
    (copied_version / "actor.onnx").unlink()
    with pytest.raises(ValueError, match=r"forward-to-goal@1 has no ONNX file: .*actor.onnx is missing"):
        OnnxPolicy(copied_version)


def test_edited_observation_spec_is_refused(copied_version):
    manifest_path = copied_version / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    manifest["observation"]["slices"]["goal_distance"] = [7, 9]
    manifest_path.write_text(json.dumps(manifest))
    with pytest.raises(SpecMismatchError, match=r"hashes to sha256:.* the manifest was edited"):
        OnnxPolicy(copied_version)

    manifest["observation"]["hash"] = spec_hash(manifest["observation"])  # a consistent but different spec
    manifest_path.write_text(json.dumps(manifest))
    with pytest.raises(SpecMismatchError, match=r"slice 'goal_distance': expected \[7, 8\], got \[7, 9\]"):
        OnnxPolicy(copied_version)


def test_incomplete_manifest_names_the_missing_fields(copied_version):
    manifest_path = copied_version / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    del manifest["control_rate_hz"], manifest["onnx"]["sha256"]
    manifest_path.write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"lacks field\(s\) control_rate_hz, onnx.sha256"):
        OnnxPolicy(copied_version)


@pytest.mark.parametrize(
    ("obs", "message"),
    [
        (np.zeros(410, np.float32), r"shape \(410,\), primitive 'forward-to-goal' expects \(414,\) or \(batch, 414\)"),
        (np.zeros((2, 3, 414), np.float32), r"shape \(2, 3, 414\), .* expects \(414,\)"),
        (np.zeros((0, 414), np.float32), r"shape \(0, 414\)"),
        (np.zeros(414), r"dtype float64, primitive 'forward-to-goal' expects float32"),
        (np.zeros(414).tolist(), r"dtype float64, .* expects float32"),
    ],
)
def test_wrong_observations_are_refused(policy, obs, message):
    with pytest.raises(ObservationError, match=message):
        policy.act(obs)


def test_non_finite_observations_are_refused(policy):
    obs = env_observations()[:4].copy()
    obs[2, 7] = np.nan
    with pytest.raises(ObservationError, match=r"1 non-finite value\(s\), first nan at index \(2, 7\)"):
        policy.act(obs)
    one = env_observations()[0].copy()
    one[300] = np.inf
    with pytest.raises(ObservationError, match=r"first inf at index 300; .* expects finite"):
        policy.act(one)


def test_a_huge_finite_observation_is_refused_and_a_large_one_accepted(policy):
    obs = env_observations()[0].copy()
    obs[200] = 3.4e38  # finite float32, but its layers would overflow to NaN
    with pytest.raises(ObservationError, match=r"1 value\(s\) beyond \+-1e\+06, first 3.*e\+38 at index 200"):
        policy.act(obs)
    with pytest.raises(ObservationError, match="beyond"):
        policy.act(obs[None])
    obs[200] = 9e5  # large, but within the observation space
    action = policy.act(obs)
    assert action.shape == (2,) and np.isfinite(action).all()
    np.testing.assert_array_equal(action, policy.act(obs[None])[0])


def test_exported_policy_drives_the_world_like_the_torch_actor(policy):
    actor = small_trained_actor()
    env = gym.make("DiffDrive/ForwardToGoal-v1")
    obs, _ = env.reset(seed=3)
    start_y, steps = float(obs[1]), 0
    try:
        while steps < 120:
            action = policy.act(obs)
            np.testing.assert_allclose(action, torch_actions(actor, obs[None])[0], atol=1e-5, rtol=0)
            obs, _, terminated, truncated, _ = env.step(action)
            steps += 1
            if terminated or truncated:
                break
    finally:
        env.close()
    assert steps >= 30
    assert float(obs[1]) > start_y + 0.5  # it imitates a lane keeper: it drives forward
