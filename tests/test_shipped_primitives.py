"""Every primitive shipped in ``exports/`` loads, verifies its manifest and hash, and does its job."""

from pathlib import Path

import pytest

from composer.skill import skill_from_policy
from composer.transfer import TransferConfig, evaluate
from primitives.export import ArtifactStore, OnnxPolicy

SHIPPED = ArtifactStore(Path(__file__).resolve().parents[1] / "exports")


def shipped_refs() -> list[str]:
    return [f"{name}@{version}" for name in SHIPPED.primitives() for version in SHIPPED.versions(name)]


def test_a_td3_and_a_ddpg_forward_to_goal_are_shipped():
    algorithms = {SHIPPED.manifest(ref)["algorithm"] for ref in shipped_refs() if ref.startswith("forward-to-goal@")}
    assert {"td3", "ddpg"} <= algorithms, f"shipped: {shipped_refs()}"


@pytest.mark.parametrize("ref", shipped_refs())
def test_a_shipped_primitive_verifies_and_reaches_the_goal_in_the_training_world(ref):
    name, version = SHIPPED.resolve(ref)
    policy = OnnxPolicy(SHIPPED.version_dir(name, version))  # checks the sha256, observation spec and graph
    assert policy.ref == ref and policy.manifest["onnx"]["sha256"] == SHIPPED.index()[name][version]["sha256"]
    report = evaluate([skill_from_policy(policy)], TransferConfig(("training",), episodes=1, seed=0, record_episodes=0))
    row = report.rows[0]
    assert (row.success_rate, row.collision_rate) == (1.0, 0.0), row
