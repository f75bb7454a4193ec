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


def test_the_goal_clearance_encoder_reads_the_shields_path_and_the_nearest_wall_either_side_capped():
    from primitives.forward_to_goal import GoalBearingFadeEncoder, GoalClearanceEncoder, NearClearanceEncoder

    encoder = GoalClearanceEncoder()
    scans = np.stack([_scan((1.2, None), (None, 0.5), (None, -0.9)), _scan(), _scan((5.0, None), (None, 4.0))])
    features = encoder(torch.from_numpy(scans))
    assert features.shape == (3, 11)
    torch.testing.assert_close(features[:, :8], GoalBearingFadeEncoder()(torch.from_numpy(scans))[:, :8])
    # path 1.2 m; the left wall's nearest ray is the one at 90 degrees (0.5 m), the right one's 0.9 m
    assert features[0, 8:].numpy() == pytest.approx([1.2, 0.5, 0.9], abs=0.01)
    assert features[1, 8:].numpy() == pytest.approx([3.0, 2.0, 2.0])  # open ground: the caps
    assert features[2, 8:].numpy() == pytest.approx([3.0, 2.0, 2.0])  # walls beyond the caps read the same
    dropped = scans[:1].copy()
    dropped[0, LIDAR.start + NUM_RAYS // 2] = 1.0  # the ray straight ahead reports no hit
    dropped[0, LIDAR.start + 83] = 1.0  # and a ray on the left
    torch.testing.assert_close(encoder(torch.from_numpy(dropped)), features[:1], atol=0.02, rtol=0)
    index, sign = encoder.mirror()
    assert index[9:].tolist() == [10, 9] and sign[[1, 4, 5, 6]].tolist() == [-1.0] * 4
    near = NearClearanceEncoder()(torch.from_numpy(scans))  # side walls only within 0.8 m count
    np.testing.assert_allclose(near[:, 8:].numpy(), [[1.2, 0.5, 0.8], [3.0, 0.8, 0.8], [3.0, 0.8, 0.8]], atol=0.01)


def test_the_goal_line_clearance_reads_the_way_to_the_goal_not_along_the_nose():
    from primitives.forward_to_goal import GoalLineClearanceEncoder, NearClearanceEncoder

    env = make_env("training")
    facing, _ = env.reset(seed=0)  # the goal 4-5 m straight ahead
    env.close()
    blocked, side_wall = facing.copy(), facing.copy()
    blocked[LIDAR] = _scan((1.2, None))[LIDAR]  # a wall across the path 1.2 m ahead: before the goal
    side_wall[LIDAR] = _scan((None, 0.5))[LIDAR]  # a wall along the path 0.5 m to the left
    encoder, both = GoalLineClearanceEncoder(), torch.from_numpy(np.stack([blocked, side_wall]))
    features = encoder(both)
    torch.testing.assert_close(features[:, :11], NearClearanceEncoder()(both))
    assert features[:, 11].numpy() == pytest.approx([1.2, 3.0], abs=0.05)
    turned = side_wall.copy()  # the same car turned to face that wall, 60 degrees left: the goal now to its right
    yaw = math.atan2(2 * (facing[6] * facing[5] + facing[3] * facing[4]), 1 - 2 * (facing[4] ** 2 + facing[5] ** 2))
    turned[3:7] = [0.0, 0.0, math.sin((yaw + math.pi / 3) / 2), math.cos((yaw + math.pi / 3) / 2)]
    normal = np.array([math.sin(math.pi / 3), math.cos(math.pi / 3)])  # the wall's normal in the turned car's frame
    facing_wall = np.cos(ANGLES) * normal[0] + np.sin(ANGLES) * normal[1]
    with np.errstate(divide="ignore"):
        ranges = np.where(facing_wall > 0, 0.5 / facing_wall, MAX_RANGE).clip(max=MAX_RANGE)
    turned[LIDAR] = (ranges - MIN_RANGE) / (MAX_RANGE - MIN_RANGE)
    along_nose, to_goal = encoder(torch.from_numpy(turned[None]))[0, [8, 11]].tolist()
    assert along_nose < 0.6 and to_goal > 1.5  # blocked along the nose, open toward the goal
    index, sign = encoder.mirror()
    assert index[11] == 11 and sign[11] == 1.0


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
