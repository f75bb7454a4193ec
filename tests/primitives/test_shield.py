"""Action shields: forward-to-goal's front-clearance cap, the actor that carries it, its export and its training."""

import math

import numpy as np
import pytest
import torch
from _export_support import env_observations

import primitives  # noqa: F401
from composer.variations import apply_variations
from envs import NUM_RAYS, OBS_LAYOUT, OBS_SIZE
from envs.lidar import MAX_RANGE, MIN_RANGE
from primitives import get_spec
from primitives.export import export_actor
from primitives.forward_to_goal import FrontClearanceShield, make_env
from primitives.learners import OffPolicyTrainer, resolve_config
from primitives.learners.actor_file import load_actor, save_actor
from primitives.learners.evaluation import is_better
from primitives.learners.networks import Actor
from primitives.learners.shields import build_shield

LIDAR = OBS_LAYOUT["lidar_hit_fraction"]
ANGLES = np.linspace(-0.75 * np.pi, 0.75 * np.pi, NUM_RAYS)


def _scan(*walls: tuple[float, float]) -> np.ndarray:
    """A (414,) observation whose lidar sees each ``(ahead, left)`` wall: a line across (left None) or along."""
    obs = np.zeros(OBS_SIZE, np.float32)
    ranges = np.full(NUM_RAYS, MAX_RANGE)
    for ahead, left in walls:
        with np.errstate(divide="ignore"):
            if left is None:  # a wall across the path, ``ahead`` m in front of the lidar
                hit = np.where(np.cos(ANGLES) > 0, ahead / np.cos(ANGLES), np.inf)
            else:  # a wall along the path, ``left`` m to the side (negative: right)
                hit = np.where(np.sin(ANGLES) * np.sign(left) > 0, abs(left) / np.abs(np.sin(ANGLES)), np.inf)
        ranges = np.minimum(ranges, hit)
    obs[LIDAR] = np.clip((ranges - MIN_RANGE) / (MAX_RANGE - MIN_RANGE), 0.0, 1.0)
    return obs


def _shielded(obs: np.ndarray, action) -> np.ndarray:
    return FrontClearanceShield()(torch.from_numpy(obs[None]), torch.tensor([action], dtype=torch.float32))[0].numpy()


def test_the_shield_caps_the_throttle_by_the_clearance_in_the_path_and_passes_the_rest():
    shield = FrontClearanceShield()
    for distance in (0.6, 1.0, 3.0):
        clearance = shield.clearance(torch.from_numpy(_scan((distance, None))[None]))[0].item()
        assert clearance == pytest.approx(distance, abs=1e-4)
    assert _shielded(_scan((0.7, None)), [1.0, 0.3]) == pytest.approx([0.5, 0.3], abs=1e-4)  # (0.7 - 0.45) / 0.5
    assert _shielded(_scan((0.4, None)), [1.0, -0.8]) == pytest.approx([0.0, -0.8])
    assert _shielded(_scan((0.4, None)), [-0.6, 0.2]) == pytest.approx([-0.6, 0.2])  # braking and reversing pass
    assert _shielded(_scan(), [1.0, 0.5]) == pytest.approx([1.0, 0.5])  # nothing seen: full speed
    corridor = _scan((None, 0.3), (None, -0.3))  # a 0.6 m corridor, walls 0.3 m either side of the lidar
    assert _shielded(corridor, [1.0, 0.0]) == pytest.approx([1.0, 0.0])


def test_a_dropped_ray_does_not_open_the_path_it_was_one_of():
    obs = _scan((0.8, None))
    dropped = obs.copy()
    dropped[LIDAR.start + NUM_RAYS // 2] = 1.0  # the ray straight ahead reports no hit
    assert _shielded(dropped, [1.0, 0.0]) == pytest.approx(_shielded(obs, [1.0, 0.0]), abs=2e-3)
    assert _shielded(obs, [1.0, 0.0])[0] < 0.75


@pytest.mark.parametrize("variations", [
    {"goal_distance": 4.0, "front_wall": 1.5},
    {"goal_distance": 6.0, "front_wall": 3.0, "lidar_dropout": 0.15, "lidar_noise_std": 0.06},
], ids=["wall 1.5 m ahead", "wall 3 m ahead, 15% dropout, 6 cm noise"])
def test_full_throttle_through_the_shield_stops_before_a_wall_and_never_touches_it(variations):
    world, env_kwargs = apply_variations("continuous-path", variations)
    env = make_env(world, **env_kwargs)
    shield = FrontClearanceShield()
    for seed in range(2):
        obs, _ = env.reset(seed=seed)
        for _ in range(200):
            action = shield(torch.from_numpy(obs[None]), torch.tensor([[1.0, 0.0]]))[0].numpy()
            obs, _, terminated, _, info = env.step(action)
            assert not info["collided"] and not terminated
        assert info["speed"] < 0.05
        assert 0.35 < env.unwrapped.lidar.clearance_ahead() < 0.7
    env.close()


def test_an_unknown_shield_is_refused_with_the_known_ones():
    with pytest.raises(ValueError, match="unknown action shield 'brakes'; known: front-clearance, none"):
        build_shield("brakes", OBS_SIZE)


def test_an_actor_with_a_shield_sends_the_shielded_action_keeps_it_on_disk_and_in_its_onnx_export(tmp_path):
    torch.manual_seed(0)
    actor = Actor(OBS_SIZE, 2, (32, 32), encoder="goal-bearing-fade", shield="front-clearance").eval()
    with torch.no_grad():
        actor.head.bias.copy_(torch.tensor([3.0, 0.0]))  # full throttle wherever it is
    obs = torch.from_numpy(np.stack([_scan((0.6, None)), _scan()]))
    with torch.no_grad():
        sent, own = actor(obs), actor.unshielded(obs)
    assert own[:, 0].min() > 0.9
    assert sent[0, 0] == pytest.approx(0.3, abs=1e-3) and sent[1, 0] == pytest.approx(own[1, 0].item())
    torch.testing.assert_close(sent[:, 1], own[:, 1])
    save_actor(actor, tmp_path / "actor.pt")
    with torch.no_grad():
        torch.testing.assert_close(load_actor(tmp_path / "actor.pt")(obs), sent)
    result = export_actor(actor, get_spec("forward-to-goal"), env_observations=env_observations())
    assert max(result.parity.values()) <= 1e-5


def test_training_stores_the_layers_action_and_steps_the_env_with_the_shielded_one(tmp_path):
    config = resolve_config(
        "forward-to-goal", "td3", "tuned", world="blocked-close", max_episode_steps=100, total_steps=200,
        learning_starts=200, prior_bc_weight=0.0, eval_every=200, eval_episodes=1, batch_size=16,
        hidden_dims=(16, 16), buffer_size=300, shield="front-clearance")
    trainer = OffPolicyTrainer.create(config, tmp_path / "run")
    stepped = []
    step_async = trainer.env.step_async
    trainer.env.step_async = lambda action: (stepped.append(np.array(action)), step_async(action))[1]
    trainer.run(progress=False)
    stored, obs = trainer.buffer.action[:200], trainer.buffer.obs[:200]
    expected = FrontClearanceShield()(torch.from_numpy(obs), torch.from_numpy(stored)).numpy()
    np.testing.assert_allclose(np.stack(stepped), expected, atol=1e-6)
    capped = np.abs(expected[:, 0] - stored[:, 0]) > 1e-3
    assert 0 < capped.sum() < len(stored)  # the noisy warm-up throttle, capped near the wall ahead only
    np.testing.assert_array_equal(expected[:, 1], stored[:, 1])


def test_arrive_selection_keeps_the_actor_that_arrives_where_reward_selection_keeps_the_fast_one():
    arriving = {"success_rate": 1.0, "collision_rate": 0.0, "mean_reward": 250.0}
    fast = {"success_rate": 0.6, "collision_rate": 0.1, "mean_reward": 300.0}
    assert is_better(fast, arriving, "reward") and not is_better(arriving, fast, "reward")
    assert is_better(arriving, fast, "arrive") and not is_better(fast, arriving, "arrive")
    assert is_better({**arriving, "mean_reward": 251.0}, arriving, "arrive")  # a tie goes to the reward
    assert is_better(fast, None, "arrive")
    later = {**arriving, "mean_reward": 240.0}  # as many arrivals, less reward: the latest of a tie is kept
    assert is_better(later, arriving, "arrive-latest") and not is_better(fast, arriving, "arrive-latest")
    assert not is_better(later, arriving, "arrive")
    with pytest.raises(ValueError, match="select_by"):
        resolve_config("forward-to-goal", "td3", "tuned", select_by="luck")


def test_the_shields_rays_point_where_the_lidars_do():
    env = make_env("training")
    angles = [math.atan2(span[1], span[0]) for span in env.unwrapped.lidar.local_rays[1]]
    env.close()
    np.testing.assert_allclose(angles, ANGLES, atol=1e-6)
    shield = FrontClearanceShield()
    np.testing.assert_allclose(torch.atan2(shield.sin, shield.cos).numpy(), ANGLES, atol=1e-6)
