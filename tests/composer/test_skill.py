import numpy as np
import pytest
from _composer_support import SPEC, Constant

from composer import Skill, parse_skill_ref, scripted_skill, skills_for
from composer.skill import skill_from_policy
from composer.task_parser import parse_task


class FakeExport:
    """What ``primitives.load`` returns, as far as the composer uses it: ``act`` and ``manifest``."""

    def __init__(self, **manifest):
        self.manifest = {"primitive": "forward-to-goal", "version": 3, "algorithm": "td3",
                         "initiation": [{"quantity": "speed", "op": "<=", "value": 0.2, "description": "slow"}],
                         "success": [c.to_dict() for c in SPEC.success], **manifest}

    def act(self, obs):
        return np.array([0.5, -0.25], dtype=np.float32)


def test_a_loaded_export_becomes_a_skill_with_its_manifest_conditions():
    skill = skill_from_policy(FakeExport())
    assert (skill.ref, skill.algorithm) == ("forward-to-goal@3", "TD3")
    assert skill.initiation[0].quantity == "speed" and skill.initiation[0].value == 0.2
    assert skill.success == SPEC.success
    np.testing.assert_array_equal(skill.act(np.zeros(414, dtype=np.float32)), [0.5, -0.25])
    with pytest.raises(ValueError, match=r"condition .* is malformed"):
        skill_from_policy(FakeExport(initiation=[{"quantity": "speed"}]))


def test_a_skill_refuses_bad_observations_and_actions():
    skill = Skill("forward-to-goal", "x", Constant(np.nan))
    with pytest.raises(ValueError, match=r"observation has shape \(410,\), primitive 'forward-to-goal@x' expects"):
        skill.act(np.zeros(410))
    with pytest.raises(ValueError, match="returned \\[nan, 0.0\\]; expected 2 finite values"):
        skill.act(np.zeros(414))


def test_refs_and_the_scripted_skill():
    assert parse_skill_ref("forward-to-goal@7") == ("forward-to-goal", "7") and parse_skill_ref("x") == ("x", None)
    with pytest.raises(ValueError, match="expected NAME or NAME@VERSION"):
        parse_skill_ref("forward-to-goal@")
    scripted = scripted_skill()
    assert scripted.ref == "forward-to-goal@scripted" and scripted.initiation == SPEC.initiation
    with pytest.raises(ValueError, match="unknown primitive 'swim'"):
        scripted_skill("swim")
    assert scripted_skill("turn").policy.__class__.__name__ == "TurnController"


def test_skills_for_loads_each_version_once_and_names_the_line_of_a_failure():
    text = "[world]\nname = \"training\"\n" + "".join(
        f'\n[[step]]\nprimitive = "forward-to-goal{v}"\ngoal = "world"\nuntil = {{ timeout = 5 }}\n'
        for v in ("", "@2", ""))
    task = parse_task(text, "t.toml")
    calls = []

    def loader(name, version):
        calls.append(version)
        if version == "2":
            raise FileNotFoundError("no version 2 in the store")
        return Skill(name, version or "latest", Constant(0.0))

    with pytest.raises(ValueError, match=r"t.toml:9: step 2 'step-2': cannot load 'forward-to-goal@2': no version 2"):
        skills_for(task, loader=loader)
    calls.clear()
    skills = skills_for(task, loader=lambda n, v: calls.append(v) or Skill(n, v or "latest", Constant(0.0)))
    assert calls == [None, "2"] and [s.version for s in skills] == ["latest", "2", "latest"]
    assert skills[0] is skills[2]  # one loaded policy per version
    scripted = skills_for(task, scripted=True, loader=lambda n, v: Skill(n, v, Constant(0.0)))
    assert [s.version for s in scripted] == ["scripted"] * 3
