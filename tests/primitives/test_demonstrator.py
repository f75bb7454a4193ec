"""The scripted warm-up's demonstrator: the baseline with changed settings (``primitives.learners.demonstrator``)."""

import numpy as np
import pytest

from primitives.forward_to_goal.controller import GoalSeekingController
from primitives.learners import OffPolicyTrainer, resolve_config
from primitives.learners.config import LearnerConfig
from primitives.learners.demonstrator import make_demonstrator


def test_settings_change_the_baseline_and_an_unknown_one_is_refused_with_the_known_ones():
    assert make_demonstrator(GoalSeekingController, "") == GoalSeekingController()
    changed = make_demonstrator(GoalSeekingController, "slow_radius=0.6, cruise=0.9")
    assert (changed.slow_radius, changed.cruise, changed.k_heading) == (0.6, 0.9, GoalSeekingController.k_heading)
    with pytest.raises(ValueError, match="no setting 'slow_radiu'; known: brake_time, cruise"):
        make_demonstrator(GoalSeekingController, "slow_radiu=0.6")
    with pytest.raises(ValueError, match="slow_radius must be a number"):
        make_demonstrator(GoalSeekingController, "slow_radius=far")


@pytest.mark.parametrize(("settings", "match"), [
    ({"demonstrator": "slow_radius=0.6"}, "empty unless warmup is scripted"),
    ({"warmup": "scripted", "demonstrator": "slow_radius"}, "expects KEY=VALUE"),
])
def test_the_config_refuses_a_demonstrator_without_a_scripted_warmup_or_without_values(settings, match):
    with pytest.raises(ValueError, match=match):
        LearnerConfig(**settings)


def test_the_warmup_drives_and_labels_the_prior_with_the_changed_controller(tmp_path):
    config = resolve_config("forward-to-goal", "td3", "tuned", max_episode_steps=50, total_steps=80,
                            learning_starts=60, eval_every=80, eval_episodes=1, batch_size=16, hidden_dims=(32, 32),
                            buffer_size=1000, demonstrator="slow_radius=50.0")
    trainer = OffPolicyTrainer.create(config, tmp_path / "run")
    assert trainer.baseline == GoalSeekingController(slow_radius=50.0)
    trainer.run(progress=False)
    obs = trainer.buffer.obs[:60]
    labels = trainer.buffer.demonstrations
    np.testing.assert_allclose(labels, GoalSeekingController(slow_radius=50.0).act(obs), atol=1e-6)
    default = GoalSeekingController().act(obs)
    assert np.abs(labels[:, 0] - default[:, 0]).max() > 0.1  # a 50 m slow radius throttles down on every goal
