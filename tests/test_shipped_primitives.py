"""Every primitive shipped in ``exports/`` loads and verifies; the newest of each meets its rule."""

from pathlib import Path

import pytest

from composer import TaskRunner, load_task
from composer.skill import skill_from_policy, skills_for
from composer.transfer import TransferConfig, evaluate
from primitives import get_spec
from primitives.export import ArtifactStore, OnnxPolicy

SHIPPED = ArtifactStore(Path(__file__).resolve().parents[1] / "exports")


def shipped_refs() -> list[str]:
    return [f"{name}@{version}" for name in SHIPPED.primitives() for version in SHIPPED.versions(name)]


def newest(name: str = "forward-to-goal") -> OnnxPolicy:
    name, version = SHIPPED.resolve(name)
    return OnnxPolicy(SHIPPED.version_dir(name, version))


def test_a_td3_and_a_ddpg_forward_to_goal_are_shipped_and_the_newest_is_td3():
    algorithms = {SHIPPED.manifest(ref)["algorithm"] for ref in shipped_refs() if ref.startswith("forward-to-goal@")}
    assert {"td3", "ddpg"} <= algorithms, f"shipped: {shipped_refs()}"
    assert newest().manifest["algorithm"] == "td3"


@pytest.mark.parametrize("ref", shipped_refs())
def test_a_shipped_primitive_loads_and_verifies(ref):
    name, version = SHIPPED.resolve(ref)
    policy = OnnxPolicy(SHIPPED.version_dir(name, version))  # checks the sha256, observation spec and graph
    assert policy.ref == ref and policy.manifest["onnx"]["sha256"] == SHIPPED.index()[name][version]["sha256"]


@pytest.mark.parametrize(("world", "variations"), [
    ("continuous-path", {"goal_distance": 1.5}),
    ("boundary-free", {"goal_distance": 9.0}),
    ("training", {}),
])
def test_the_newest_forward_to_goal_arrives_at_short_and_long_goals(world, variations):
    config = TransferConfig((world,), episodes=2, seed=0, record_episodes=0, variations=variations)
    row = evaluate([skill_from_policy(newest())], config).rows[0]
    assert (row.arrive_rate, row.collision_rate) == (1.0, 0.0), row
    assert row.median_final_distance <= 0.2, row


@pytest.mark.parametrize("name", ["turn", "reverse", "stop"])
def test_each_shipped_maneuver_meets_its_finish_rule_in_its_evaluation_worlds(name):
    spec = get_spec(name)
    policy = newest(name)
    assert policy.manifest["goal"]["maneuver"] == name and policy.manifest["algorithm"] == "td3"
    for world in spec.transfer_worlds:
        env = spec.make(world)
        for seed in (0, 1):
            obs, _ = env.reset(seed=seed)
            while True:
                obs, _, terminated, truncated, info = env.step(policy.act(obs))
                if terminated or truncated:
                    break
            assert terminated and not info["collided"], (world, seed)  # ended by its finish rule
            assert info["settled"] and info["finish_error"] <= env.unwrapped.objective.finish_tolerance
        env.close()


def test_a_compound_task_finishes_with_the_shipped_primitives():
    task = load_task("dead-end")
    skills = skills_for(task)  # the newest export of each step's primitive
    assert {s.version for s in skills} == {str(SHIPPED.resolve(s.primitive)[1]) for s in skills}
    with TaskRunner(task, skills) as runner:
        result = runner.run_episode(0, seed=0)
    assert result.success and not result.collided, [(s.name, s.outcome) for s in result.steps]
