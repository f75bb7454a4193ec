"""The checkpoint spread: every kept actor of a run measured, and a clear refusal of a run that kept none."""

import json

import pytest
from checkpoint_spread import CASES, kept_actors, tables

from primitives.learners import resolve_config, train
from primitives.runs import RunLayout


@pytest.fixture(scope="module")
def kept_run(tmp_path_factory):
    config = resolve_config(
        "forward-to-goal", "td3", "tuned", max_episode_steps=40, total_steps=200, learning_starts=60,
        eval_every=100, eval_episodes=2, batch_size=16, hidden_dims=(16, 16), buffer_size=500,
        keep_evaluated_actors=True)
    root = tmp_path_factory.mktemp("runs") / "kept"
    train(config, root, progress=False)
    return root


def test_a_run_that_kept_no_actor_is_refused_with_the_flag_to_use(tmp_path):
    RunLayout(tmp_path).evaluations.mkdir(parents=True)
    with pytest.raises(SystemExit, match="--keep-evaluated-actors true"):
        kept_actors(tmp_path, 0)


def test_kept_actors_are_found_by_step_and_the_table_marks_the_best(kept_run):
    assert sorted(kept_actors(kept_run, 0)) == [100, 200]
    assert sorted(kept_actors(kept_run, 150)) == [200]
    best = json.loads(RunLayout(kept_run).best_evaluation.read_text())["step"]
    results = [{"run": kept_run.name, "step": step, "case": case, "arrive_rate": 1.0, "collision_rate": 0.0,
                "thesis_reward": 240.0 + step / 100} for step in (100, 200) for case in CASES]
    text = tables(results, [kept_run], 1)
    assert f"| {best} (best) |" in text
    assert "| 241.0 | 241.5 | 242.0 |" in text  # min, median and max of boundary-free over the two actors


def test_an_evaluated_actor_file_is_a_candidate_that_acts_as_that_actor(kept_run):
    import numpy as np
    import torch
    from variation_sweep import skill_for

    from primitives.learners.actor_file import load_actor

    path = RunLayout(kept_run).evaluated_actor(100)
    skill = skill_for(str(path))
    assert skill.version == f"kept/{path.stem}"
    obs = np.random.default_rng(0).normal(size=414).astype(np.float32)
    with torch.no_grad():
        expected = load_actor(path)(torch.from_numpy(obs)[None])[0].numpy()
    np.testing.assert_allclose(skill.policy.act(obs), expected, atol=1e-6)
    assert skill_for(str(kept_run)).version == "kept"


def test_a_run_whose_name_holds_a_plus_is_that_run_and_a_shield_after_it_still_applies(kept_run, tmp_path):
    import shutil

    from variation_sweep import skill_for

    plus = tmp_path / "tuned+rolling"
    shutil.copytree(kept_run, plus)
    assert skill_for(str(plus)).version == "tuned+rolling"
    assert skill_for(f"{plus}+front-clearance").version == "tuned+rolling+front-clearance"
