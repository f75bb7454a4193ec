"""The TD3 and DDPG update rules against hand-computed values on tiny networks."""

import math

import pytest
import torch

from primitives.learners import TD3, Batch, Critic, LearnerConfig, make_ddpg
from primitives.learners.precision import Trained

OBS, ACT = 3, 2


def _config(**overrides) -> LearnerConfig:
    base = dict(hidden_dims=(4, 3), actor_lr=1e-2, critic_lr=1e-2, gamma=0.5, tau=0.25)
    return LearnerConfig(**{**base, **overrides})


def _build(algo: str = "td3", **overrides):
    torch.manual_seed(0)
    if algo == "ddpg":
        return make_ddpg(OBS, ACT, _config(n_critics=1, policy_delay=1, policy_noise=0.0, **overrides))
    return TD3(OBS, ACT, _config(**overrides))


def _batch(rewards=(1.0, 1.0), terminated=(0.0, 1.0)) -> Batch:
    n = len(rewards)
    g = torch.Generator().manual_seed(1)
    return Batch(
        torch.randn(n, OBS, generator=g),
        torch.rand(n, ACT, generator=g) * 2 - 1,
        torch.tensor(rewards).reshape(n, 1),
        torch.randn(n, OBS, generator=g),
        torch.tensor(terminated).reshape(n, 1),
    )


def _constant_critic(critic: Critic, values) -> None:
    """Every weight zero, the last bias ``values``: critic ``i`` outputs ``values[i]`` everywhere."""
    with torch.no_grad():
        for p in critic.parameters():
            p.zero_()
        critic.bias3.copy_(torch.tensor(values, dtype=torch.float32).reshape(-1, 1, 1))


def _constant_actor(actor, value: float) -> None:
    """The actor (target) outputs ``value`` in every action dimension."""
    with torch.no_grad():
        actor.head.weight.zero_()
        actor.head.bias.fill_(math.atanh(value))


class _Recorder:
    """Stands in for the target critic: records the actions it is given, returns ``q``."""

    def __init__(self, q: float = 0.0) -> None:
        self.actions, self.q = [], q

    def __call__(self, obs, action):
        self.actions.append(action.clone())
        return torch.full((1, obs.shape[0], 1), self.q)


@pytest.mark.parametrize(
    ("algo", "target_qs", "expected_loss"),
    [
        # TD3: y = r + gamma (1 - d) min(3, 2) = [1 + 0.5 * 2, 1] = [2, 1]; each critic's MSE against
        # its constant 0 output is (4 + 1) / 2 = 2.5, summed over the two critics = 5.
        ("td3", (3.0, 2.0), 5.0),
        # DDPG: one target critic, y = [1 + 0.5 * 3, 1] = [2.5, 1]; MSE = (6.25 + 1) / 2 = 3.625.
        ("ddpg", (3.0,), 3.625),
    ],
)
def test_critic_target_is_reward_plus_discounted_min_of_target_critics(algo, target_qs, expected_loss):
    learner = _build(algo)
    _constant_critic(learner.critic_target, target_qs)
    _constant_critic(learner.critic, (0.0,) * len(target_qs))
    losses = learner.update(_batch())
    assert losses.critic_loss.item() == pytest.approx(expected_loss)


def test_termination_stops_the_bootstrap_and_truncation_does_not():
    learner = _build()
    _constant_critic(learner.critic_target, (4.0, 4.0))
    _constant_critic(learner.critic, (0.0, 0.0))
    # a truncated transition is stored with terminated = 0: y = 0 + 0.5 * 4 = 2, loss = 2 * 4
    assert learner.update(_batch((0.0,), (0.0,))).critic_loss.item() == pytest.approx(8.0)
    _constant_critic(learner.critic, (0.0, 0.0))
    assert learner.update(_batch((0.0,), (1.0,))).critic_loss.item() == pytest.approx(0.0)


def test_smoothing_noise_is_clipped_at_noise_clip_and_actions_at_their_bounds():
    learner = _build(policy_noise=10.0, noise_clip=0.5)
    _constant_actor(learner.actor_target, 0.9)
    recorder = _Recorder()
    learner._critic_target.module = recorder
    learner.update(_batch(rewards=(0.0,) * 16, terminated=(0.0,) * 16))
    actions = recorder.actions[0]
    # noise of std 10 is almost always beyond ±0.5: 0.9 - 0.5 = 0.4, 0.9 + 0.5 = 1.4 -> clipped to 1
    assert {round(v, 5) for v in actions.flatten().tolist()} == {0.4, 1.0}


def test_smoothing_noise_is_drawn_per_sample_and_per_action_dimension():
    learner = _build(policy_noise=0.1, noise_clip=0.5)
    _constant_actor(learner.actor_target, 0.5)
    recorder = _Recorder()
    learner._critic_target.module = recorder
    batch = _batch(rewards=(0.0,) * 6, terminated=(0.0,) * 6)
    torch.manual_seed(7)
    expected = (0.5 + (torch.randn(6, ACT) * 0.1).clamp(-0.5, 0.5)).clamp(-1.0, 1.0)
    torch.manual_seed(7)
    learner.update(batch)
    torch.testing.assert_close(recorder.actions[0], expected)
    assert len(set(expected.flatten().tolist())) == 6 * ACT


def test_ddpg_target_action_is_the_target_actors_own():
    learner = _build("ddpg")
    _constant_actor(learner.actor_target, 0.3)
    recorder = _Recorder()
    learner._critic_target.module = recorder
    learner.update(_batch())
    torch.testing.assert_close(recorder.actions[0], torch.full((2, ACT), 0.3))
    assert learner.critic(torch.zeros(5, OBS), torch.zeros(5, ACT)).shape == (1, 5, 1)


def test_actor_loss_is_minus_mean_q_of_the_first_critic():
    learner = _build(policy_delay=1)
    _constant_critic(learner.critic, (2.5, -7.0))
    # the critic moves in its own step first; with lr 0 it stays constant
    for group in learner._critic.optimizer.param_groups:
        group["lr"] = 0.0
    losses = learner.update(_batch())
    assert losses.actor_loss.item() == pytest.approx(-2.5)


@pytest.mark.parametrize("algo", ["td3", "ddpg"])
def test_actor_and_targets_move_only_every_policy_delay_updates(algo):
    delay = 3 if algo == "td3" else 1
    learner = _build(algo, policy_delay=delay) if algo == "td3" else _build(algo)
    flats = {"actor": learner._actor, "critic": learner._critic, "actor_target": learner._actor_target,
             "critic_target": learner._critic_target}
    for update in range(1, 8):
        before = {name: t.flat.clone() for name, t in flats.items()}
        losses = learner.update(_batch())
        moved = {name: not torch.equal(before[name], t.flat) for name, t in flats.items()}
        on_schedule = update % delay == 0
        assert moved == {"actor": on_schedule, "critic": True, "actor_target": on_schedule,
                         "critic_target": on_schedule}, f"update {update}"
        assert (losses.actor_loss is not None) == on_schedule


def test_targets_move_tau_of_the_way_to_the_online_networks():
    learner = _build(policy_delay=1, tau=0.25)
    old_actor_target, old_critic_target = learner._actor_target.flat.clone(), learner._critic_target.flat.clone()
    learner.update(_batch())
    torch.testing.assert_close(learner._actor_target.flat, 0.75 * old_actor_target + 0.25 * learner._actor.flat)
    torch.testing.assert_close(learner._critic_target.flat, 0.75 * old_critic_target + 0.25 * learner._critic.flat)


def test_a_step_gives_other_networks_in_the_graph_no_gradient():
    torch.manual_seed(0)
    actor_net, critic_net = torch.nn.Linear(3, 2), torch.nn.Linear(2, 1)
    actor, critic = Trained(actor_net, torch.float32, lr=0.1), Trained(critic_net, torch.float32, lr=0.1)
    before = critic.flat.clone()
    actor.step(-critic.module(actor.module(torch.ones(4, 3))).mean())
    assert not critic.flat.grad.any() and torch.equal(critic.flat, before)
    assert actor.flat.grad.any()


def test_bfloat16_updates_match_float32_closely():
    losses = {}
    for dtype in ("float32", "bfloat16"):
        learner = _build(matmul_dtype=dtype, hidden_dims=(64, 64))
        losses[dtype] = [learner.update(_batch()).critic_loss.item() for _ in range(3)]
    assert losses["bfloat16"] == pytest.approx(losses["float32"], rel=0.03)


def test_critic_evaluates_its_networks_together_and_q1_is_the_first():
    torch.manual_seed(0)
    critic = Critic(OBS, ACT, (5, 4), n_critics=2)
    obs, action = torch.randn(7, OBS), torch.rand(7, ACT)
    q = critic(obs, action)
    assert q.shape == (2, 7, 1)
    torch.testing.assert_close(critic.q1(obs, action), q[0])
    assert not torch.allclose(q[0], q[1])


def test_ddpg_refuses_a_td3_config_naming_the_fields():
    with pytest.raises(ValueError, match=r"n_critics=1.*policy_delay=1.*n_critics=2.*policy_delay=2"):
        make_ddpg(OBS, ACT, _config())


@pytest.mark.parametrize(("field", "pair"), [("smoothness_temporal", "next"), ("smoothness_spatial", "nearby")])
def test_caps_smoothness_adds_the_action_jump_to_the_actor_loss_and_shrinks_it(field, pair):
    batch = _batch()
    jumps = {}
    for weight in (0.0, 1.0):
        learner = _build(policy_delay=1, smoothness_sigma=0.5, **{field: weight})
        _constant_critic(learner.critic, (2.5, -7.0))  # flat Q: only the regulariser can move the actor
        for group in learner._critic.optimizer.param_groups:
            group["lr"] = 0.0

        def jump(learner=learner):
            with torch.no_grad():
                obs = learner.actor.features(batch.obs)
                other = learner.actor.features(batch.next_obs) if pair == "next" else obs + 0.5 * torch.randn(
                    obs.shape, generator=torch.Generator().manual_seed(3))
                policy = learner._actor.module
                return (policy(obs) - policy(other)).norm(dim=-1).mean().item()

        before = jump()
        losses = learner.update(batch)
        assert losses.actor_loss.item() > -2.5 if weight else losses.actor_loss.item() == pytest.approx(-2.5)
        for _ in range(30):
            learner.update(batch)
        jumps[weight] = (before, jump())
    assert jumps[0.0][1] == pytest.approx(jumps[0.0][0])  # flat Q, no regulariser: the actor does not move
    assert jumps[1.0][1] < 0.5 * jumps[1.0][0]


def test_cloning_the_prior_pulls_the_actor_to_the_demonstrators_actions_on_prior_rows():
    demo = torch.tensor([[0.6, -0.4]])
    batch = _batch()._replace(demo_action=demo)  # the first row is a prior row
    gaps = {}
    for weight in (0.0, 1.0):
        learner = _build(policy_delay=1, prior_bc_weight=weight, warmup="scripted", prior_fraction=0.5)
        _constant_critic(learner.critic, (2.5, -7.0))  # flat Q (|Q_1| = 2.5): only the cloning moves the actor
        for group in learner._critic.optimizer.param_groups:
            group["lr"] = 0.0
        losses = learner.update(batch)
        for _ in range(200):
            learner.update(batch)
        with torch.no_grad():
            gaps[weight] = (learner._actor.module(learner.actor.features(batch.obs[:1])) - demo).abs().max().item()
        first_gap = losses.actor_loss.item() + 2.5
        assert first_gap > 0.0 if weight else first_gap == pytest.approx(0.0)
    assert gaps[1.0] < 0.05 < gaps[0.0]
