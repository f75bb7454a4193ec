"""The replay buffer and the learner config."""

import dataclasses

import numpy as np
import pytest

from primitives.forward_to_goal.presets import PRESETS
from primitives.learners import LearnerConfig, ReplayBuffer, RunConfig, resolve_config
from primitives.learners.config import field_docs, parse_value
from primitives.learners.hyperparameters import Hyperparameters, hyperparameter


def _build_buffer(capacity=4, seed=0) -> ReplayBuffer:
    return ReplayBuffer(capacity, obs_dim=3, action_dim=2, seed=seed)


def _add(buffer, i, terminated=False, truncated=False):
    buffer.add(np.full(3, i, np.float32), np.full(2, i / 10, np.float32), float(i), np.full(3, i + 1, np.float32),
               terminated, truncated)


def test_truncation_is_stored_apart_from_termination_and_bootstraps():
    buffer = _build_buffer(capacity=2)
    _add(buffer, 1, truncated=True)
    _add(buffer, 2, terminated=True)
    batch = buffer.sample(64)
    by_reward = {float(r): float(d) for r, d in zip(batch.reward[:, 0], batch.terminated[:, 0], strict=True)}
    assert by_reward == {1.0: 0.0, 2.0: 1.0}
    assert buffer.truncated[:, 0].tolist() == [1.0, 0.0]


def test_ring_overwrites_the_oldest_and_samples_only_what_is_stored():
    buffer = _build_buffer(capacity=4)
    for i in range(6):
        _add(buffer, i)
    assert len(buffer) == 4 and buffer.added == 6
    assert set(buffer.sample(200).reward[:, 0].tolist()) == {2.0, 3.0, 4.0, 5.0}
    batch = buffer.sample(5)
    assert batch.obs.shape == (5, 3) and batch.action.shape == (5, 2) and batch.terminated.shape == (5, 1)


def test_rows_and_state_restore_an_identical_buffer():
    buffer = _build_buffer(capacity=4, seed=3)
    for i in range(3):
        _add(buffer, i)
    first = buffer.rows(0, buffer.added)
    for i in range(3, 7):
        _add(buffer, i)
    second = buffer.rows(3, buffer.added)
    copy = _build_buffer(capacity=4, seed=99)
    copy.load_rows(first)
    copy.load_rows(second)
    copy.load_state(buffer.state())
    for name in ("obs", "action", "reward", "next_obs", "terminated", "truncated"):
        np.testing.assert_array_equal(getattr(copy, name), getattr(buffer, name))
    np.testing.assert_array_equal(copy.sample(8).obs.numpy(), buffer.sample(8).obs.numpy())


def test_prior_rows_of_a_batch_carry_the_demonstrators_labels_and_only_they():
    buffer = ReplayBuffer(100, obs_dim=3, action_dim=2, seed=0)
    for i in range(50):
        _add(buffer, i)
    labels = np.stack([np.arange(20), -np.arange(20)], axis=1).astype(np.float32)  # row i: (i, -i)
    assert buffer.sample(8, prior_rows=20, prior_share=0.5).demo_action is None  # not labelled yet
    buffer.label_prior(labels)
    batch = buffer.sample(8, prior_rows=20, prior_share=0.5)
    rows = batch.obs[:, 0].numpy()
    assert (rows[:4] < 20).all() and (rows[4:] >= 20).all()
    np.testing.assert_array_equal(batch.demo_action.numpy(), labels[rows[:4].astype(int)])
    assert buffer.sample(8).demo_action is None  # uniform draws have no prior rows
    with pytest.raises(ValueError, match=r"demonstrations must be \(rows, 2\) for 1 to 50 stored rows"):
        buffer.label_prior(np.zeros((60, 2)))


def test_sampling_an_empty_buffer_is_a_clear_error():
    with pytest.raises(ValueError, match="empty replay buffer"):
        _build_buffer().sample(2)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"batch_size": 0}, "batch_size must be >= 1, got 0"),
        ({"gamma": 1.5}, r"gamma must be in \[0, 1\], got 1.5"),
        ({"hidden_dims": (400,)}, "hidden_dims must be two positive widths"),
        ({"matmul_dtype": "float16"}, "matmul_dtype must be one of"),
        ({"actor_lr": 0.0}, "actor_lr must be > 0"),
        ({"buffer_size": 1, "batch_size": 100}, r"buffer_size must be >= batch_size \(100\)"),
        ({"prior_bc_weight": 0.4}, "prior_bc_weight must be 0 unless warmup is scripted and prior_fraction > 0"),
    ],
)
def test_config_refuses_bad_values_saying_what_is_expected(overrides, message):
    with pytest.raises(ValueError, match=message):
        LearnerConfig(**overrides)


def test_every_field_has_a_docstring_and_unknown_overrides_are_refused():
    assert list(field_docs()) == [f.name for f in dataclasses.fields(LearnerConfig)]
    assert all(field_docs().values())
    with pytest.raises(ValueError, match="unknown hyperparameter.*learning_rate"):
        LearnerConfig().replace(learning_rate=1e-3)


def test_a_field_without_help_is_still_a_hyperparameter():
    @dataclasses.dataclass(frozen=True)
    class Sketch(Hyperparameters):
        width: int = hyperparameter(3, "documented")
        depth: int = 2

    assert Sketch.field_docs() == {"width": "documented", "depth": ""}
    assert Sketch().replace(depth=5).depth == 5 and Sketch.parse_value("depth", "7") == 7
    assert Sketch.from_dict(Sketch(4, 1).to_dict()) == Sketch(4, 1)


def test_command_line_values_parse_to_the_field_types():
    assert parse_value("hidden_dims", "64,32") == (64, 32)
    assert parse_value("normalize_obs", "true") is True
    assert parse_value("total_steps", "2e5") == 200_000
    assert parse_value("actor_lr", "3e-4") == pytest.approx(3e-4)
    with pytest.raises(ValueError, match="batch_size expects a int"):
        parse_value("batch_size", "many")


def test_thesis_presets_are_tables_3_and_4():
    td3, ddpg = PRESETS["thesis"]["td3"], PRESETS["thesis"]["ddpg"]
    table3 = dict(batch_size=100, eval_every=5000, exploration_noise=0.1, gamma=0.99, policy_noise=0.2,
                  noise_clip=0.5, learning_starts=10_000, policy_delay=2, seed=0, tau=0.005)
    assert {k: getattr(td3, k) for k in table3} == table3
    assert (td3.actor_lr, td3.critic_lr, td3.total_steps, td3.hidden_dims) == (1e-6, 1e-6, 200_000, (400, 300))
    assert (ddpg.actor_lr, ddpg.critic_lr, ddpg.total_steps) == (1e-4, 1e-2, 250_000)
    assert (ddpg.policy_delay, ddpg.n_critics, ddpg.policy_noise) == (1, 1, 0.0)


def test_run_config_round_trips_and_refuses_inconsistent_copies():
    config = resolve_config("forward-to-goal", "ddpg", "thesis", seed=4, max_episode_steps=50,
                            env_kwargs={"goal_distance": 2.0})
    data = config.to_dict()
    assert {k: data[k] for k in ("primitive", "algo", "preset", "seed", "total_steps", "world")} == {
        "primitive": "forward-to-goal", "algo": "ddpg", "preset": "thesis", "seed": 4, "total_steps": 250_000,
        "world": "training"}
    assert RunConfig.from_dict(data) == config
    with pytest.raises(ValueError, match="seed 5 but hyperparameters.seed 4"):
        RunConfig.from_dict({**data, "seed": 5})


def test_resolving_names_a_bad_preset_algo_or_ddpg_override():
    with pytest.raises(ValueError, match="no preset 'fast'; its presets: thesis, tuned"):
        resolve_config("forward-to-goal", "td3", "fast")
    with pytest.raises(ValueError, match="unknown algorithm 'sac'"):
        resolve_config("forward-to-goal", "sac", "tuned")
    with pytest.raises(ValueError, match="DDPG needs n_critics=1"):
        resolve_config("forward-to-goal", "ddpg", "tuned", n_critics=2)
