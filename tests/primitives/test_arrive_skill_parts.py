"""The tuned forward-to-goal's parts: its objective, its signed goal feature, its encoder, prior sampling."""

import math

import gymnasium as gym
import numpy as np
import pytest
import torch

import primitives  # noqa: F401
from composer.frames import step_frame, step_observation
from envs import OBS_LAYOUT, OBS_SIZE, Situation
from primitives.forward_to_goal import make_env
from primitives.forward_to_goal.features import (
    GoalBearingEncoder,
    GoalBearingFadeEncoder,
    GoalFrameEncoder,
    SteadyGoalBearingEncoder,
)
from primitives.forward_to_goal.objective import ArriveObjective, ForwardToGoalObjective
from primitives.learners.actor_file import load_actor, save_actor
from primitives.learners.buffer import ReplayBuffer
from primitives.learners.networks import Actor, Critic


def _situation(position=(0.0, 1.0), velocity=(0.0, 0.0), goal=(0.0, 4.0), reached=False, yaw_rate=0.0,
               tilt=(0.0, 0.0), clearance=math.inf):
    return Situation(
        position=np.array([*position, 0.05]), orientation=np.array([0.0, 0.0, 0.7071, 0.7071]),
        linear_velocity=np.array([*velocity, 0.0]), angular_velocity=np.array([*tilt, yaw_rate]),
        goal=np.array(goal), start_goal_distance=4.0, top_speed=1.0, collided=False, goal_reached=reached,
        clearance_ahead=clearance,
    )


def test_the_arrive_reward_is_highest_at_rest_on_the_goal_and_flying_past_it_pays_least():
    objective = ArriveObjective()
    at_rest = objective.reward(_situation(position=(0.0, 4.0), reached=True))[0]
    approaching = objective.reward(_situation(position=(0.0, 1.0), velocity=(0.0, 1.0)))[0]
    standing_far = objective.reward(_situation(position=(0.0, 1.0)))[0]
    flying_past = objective.reward(_situation(position=(0.0, 4.2), velocity=(0.0, 1.0), reached=True))[0]
    leaving = objective.reward(_situation(position=(0.0, 5.0), velocity=(0.0, 1.0)))[0]
    assert at_rest > approaching > standing_far and at_rest > flying_past > leaving
    _, parts = objective.reward(_situation(position=(0.0, 4.0), reached=True))
    assert parts["arrival"] == pytest.approx(1.0) and parts["linear_velocity"] == pytest.approx(2.0)
    _, off_centre = objective.reward(_situation(position=(0.0, 4.4), reached=True))
    assert 0.0 < off_centre["arrival"] < parts["arrival"]


def test_a_collision_penalty_charges_only_the_step_of_a_collision():
    from dataclasses import replace

    plain, charged = ArriveObjective(), ArriveObjective(collision_penalty=25.0)
    driving = _situation(position=(0.0, 1.0), velocity=(0.0, 1.0))
    assert charged.reward(driving) == plain.reward(driving)  # no collision: the same reward and components
    crash = replace(driving, collided=True)
    (r_plain, _), (r_charged, parts) = plain.reward(crash), charged.reward(crash)
    assert parts["crash"] == -25.0 and r_charged == pytest.approx(r_plain - 5.0)
    env = make_env("training", reward="arrive", collision_penalty=25.0)
    env.reset(seed=0)
    for _ in range(400):  # full throttle into the front wall
        _, reward, terminated, _, info = env.step(np.array([1.0, 0.0]))
        if terminated:
            break
    env.close()
    assert info["collided"] and info["reward_crash"] == -25.0 and reward < -4.0


def test_the_arrive_envs_goal_feature_turns_negative_past_the_goal():
    env = gym.wrappers.TimeLimit(make_env("boundary-free", reward="arrive", goal_distance=1.0), 400)
    obs, _ = env.reset(seed=0)
    values = [float(obs[7])]
    for _ in range(80):  # full throttle straight through a goal 1 m ahead
        obs, *_ , info = env.step(np.array([1.0, 0.0]))
        values.append(float(obs[7]))
    env.close()
    assert values[0] == pytest.approx(1.0, abs=0.1) and min(abs(v) for v in values) < 0.1
    assert values[-1] < -1.0 and abs(values[-1]) == pytest.approx(info["goal_distance"], abs=1e-5)


def test_the_composer_gives_a_signed_distance_skill_its_sign():
    obs = np.zeros(OBS_SIZE, dtype=np.float32)
    obs[OBS_LAYOUT["orientation"]] = [0.0, 0.0, 0.7071, 0.7071]
    start = obs.copy()
    frame = step_frame(start, np.array([0.0, 3.0]))
    obs[1] = 4.0  # 1 m past a goal 3 m up the path
    assert step_observation(obs, frame, np.array([0.0, 3.0]))[7] == pytest.approx(1.0)
    assert step_observation(obs, frame, np.array([0.0, 3.0]), "signed-distance")[7] == pytest.approx(-1.0)
    with pytest.raises(ValueError, match="goal_feature"):
        step_observation(obs, frame, np.array([0.0, 3.0]), "bearing")


@pytest.mark.parametrize("signed", [1.0, -1.0])
def test_the_goal_frame_encoder_puts_the_goal_in_the_cars_frame(signed):
    rng = np.random.default_rng(0)
    x, y, yaw, gy = 0.3, 1.0, math.radians(100), 3.5
    obs = rng.normal(size=OBS_SIZE).astype(np.float32)
    obs[0:2] = [x, y]
    obs[3:7] = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    goal_y = y + signed * (gy - y)
    distance = math.hypot(x, goal_y - y)
    obs[7] = signed * distance
    obs[8:10] = [0.2, 0.5]
    out = GoalFrameEncoder()(torch.from_numpy(obs)[None])[0].numpy()
    rel = np.array([-x, goal_y - y])
    nose, left = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    assert out.shape == (106,)
    np.testing.assert_allclose(out[:6], [rel @ nose, rel @ left, distance, np.array([0.2, 0.5]) @ nose,
                                         np.array([0.2, 0.5]) @ left, obs[13]], atol=1e-5)
    np.testing.assert_array_equal(out[6:], obs[OBS_LAYOUT["lidar_hit_fraction"]])
    with pytest.raises(ValueError, match="414"):
        GoalFrameEncoder(410)


def test_the_goal_bearing_encoder_adds_the_bearings_sine_and_cosine():
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(3, OBS_SIZE)).astype(np.float32)
    for row, (x, yaw, d) in zip(obs, [(0.0, 90.0, 4.0), (0.5, 80.0, 2.0), (-1.0, 120.0, 9.0)], strict=True):
        row[0], row[7] = x, d
        row[3:7] = [0.0, 0.0, math.sin(math.radians(yaw) / 2), math.cos(math.radians(yaw) / 2)]
    plain, with_bearing = GoalFrameEncoder()(torch.from_numpy(obs)), GoalBearingEncoder()(torch.from_numpy(obs))
    assert with_bearing.shape == (3, 108)
    torch.testing.assert_close(with_bearing[:, :6], plain[:, :6])
    torch.testing.assert_close(with_bearing[:, 8:], plain[:, 6:])
    bearing = torch.atan2(plain[:, 1], plain[:, 0])
    torch.testing.assert_close(with_bearing[:, 6], torch.sin(bearing), atol=1e-5, rtol=0)
    torch.testing.assert_close(with_bearing[:, 7], torch.cos(bearing), atol=1e-5, rtol=0)
    assert abs(with_bearing[0, 6].item()) < 1e-5  # straight at the goal: no bearing


def test_the_fading_bearing_is_the_bearing_away_from_the_goal_and_continuous_across_it():
    def facing_the_goal(signed_distances, x=0.002):  # the car on the +y axis, nose along +y, the goal 2 mm aside
        obs = np.zeros((len(signed_distances), OBS_SIZE), dtype=np.float32)
        obs[:, 0], obs[:, 7] = x, signed_distances
        obs[:, 3:7] = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]
        return torch.from_numpy(obs)

    far = facing_the_goal([4.0, 0.6, -0.3])
    torch.testing.assert_close(GoalBearingFadeEncoder()(far), GoalBearingEncoder()(far))
    rocking = facing_the_goal([0.005, -0.005])  # 5 mm before the goal, then 5 mm past it
    sharp, faded = GoalBearingEncoder()(rocking), GoalBearingFadeEncoder()(rocking)
    assert sharp[0, 7] - sharp[1, 7] > 1.5  # the cosine flips from about +0.9 to -0.9
    assert (faded[:, 6:8].abs() < 0.03).all()  # 5 mm over 0.25 m: nearly zero on both sides
    torch.testing.assert_close(faded[:, :6], sharp[:, :6])
    torch.testing.assert_close(faded[:, 8:], sharp[:, 8:])


def test_the_dropout_proof_encoder_fills_dropped_rays_from_their_neighbours_and_keeps_the_rest():
    from primitives.forward_to_goal import DropoutProofEncoder

    env = make_env("training")
    obs, _ = env.reset(seed=0)
    env.close()
    rays = OBS_LAYOUT["lidar_hit_fraction"]
    seen = torch.from_numpy(obs[None])
    dropped = seen.clone()
    dropped[0, rays.start + 49:rays.start + 51] = 1.0  # the two rays straight ahead report no hit
    dropped[0, rays.start] = 1.0  # and the fan's first
    plain, proof = GoalBearingFadeEncoder()(seen), DropoutProofEncoder()(dropped)
    torch.testing.assert_close(proof[:, :8], plain[:, :8])
    wall = plain[0, 8:]
    assert (wall < 1.0).all()  # the training world's corridor: every ray hits
    assert (proof[0, 8:] <= wall + 1e-6).all() and proof[0, 8 + 49] < 1.0 and proof[0, 8] < 1.0
    window = DropoutProofEncoder.window
    expected = torch.stack([wall[max(0, i - window):i + window + 1].min() for i in range(len(wall))])
    torch.testing.assert_close(DropoutProofEncoder()(seen)[0, 8:], expected)


def test_the_steady_encoder_is_goal_bearing_without_the_rates_the_rocking_chassis_shakes():
    rng = np.random.default_rng(2)
    obs = torch.from_numpy(rng.normal(size=(4, OBS_SIZE)).astype(np.float32))
    full, steady = GoalBearingEncoder()(obs), SteadyGoalBearingEncoder()(obs)
    assert steady.shape == (4, SteadyGoalBearingEncoder().out_dim) == (4, 106)
    torch.testing.assert_close(steady, torch.cat([full[:, :4], full[:, 6:]], dim=1))
    shaken = obs.clone()
    shaken[:, 13] += 0.3  # yaw rate
    shaken[:, 8:10] += torch.tensor([0.05, -0.05])  # a sideways jolt of the velocity
    moved = SteadyGoalBearingEncoder()(shaken)
    assert not torch.allclose(GoalBearingEncoder()(shaken)[:, 4:6], full[:, 4:6])
    torch.testing.assert_close(moved[:, 4:], steady[:, 4:])  # bearing and lidar untouched


def test_the_tilt_rate_scale_charges_rolling_and_pitching_only_when_set():
    rocking = _situation(yaw_rate=0.02, tilt=(0.1, -0.05))
    yaw_only = ArriveObjective(yaw_rate_scale=0.1).reward(rocking)[1]["angular_velocity"]
    with_tilt = ArriveObjective(yaw_rate_scale=0.1, tilt_rate_scale=0.5).reward(rocking)[1]["angular_velocity"]
    assert yaw_only == pytest.approx(1.0 - 0.2)
    assert with_tilt == pytest.approx(1.0 - 0.2 - 0.15 / 0.5)
    env = make_env("training", reward="arrive", tilt_rate_scale=0.5)
    assert env.objective.tilt_rate_scale == 0.5
    env.close()


def test_with_a_stop_clearance_the_speed_term_pays_for_stopping_before_a_wall_in_front_of_the_goal():
    blind, aware = ArriveObjective(), ArriveObjective(stop_clearance=0.5)
    waiting = _situation(clearance=0.5)  # at rest, the goal 3 m ahead, a wall 0.5 m ahead
    assert blind.reward(waiting)[1]["linear_velocity"] == pytest.approx(-2.0)
    assert aware.reward(waiting)[1]["linear_velocity"] == pytest.approx(2.0)
    charging = _situation(velocity=(0.0, 1.0), clearance=0.8)
    assert aware.reward(charging)[1]["linear_velocity"] < blind.reward(charging)[1]["linear_velocity"] - 1.0
    open_road = _situation(velocity=(0.0, 1.0))
    assert aware.reward(open_road) == blind.reward(open_road)


def test_a_wall_approach_time_sets_the_stop_before_a_wall_apart_from_the_stop_at_the_goal():
    shared = ArriveObjective(approach_time=0.3, stop_clearance=0.5)
    own = ArriveObjective(approach_time=0.3, stop_clearance=0.5, wall_approach_time=0.6)
    braking = _situation(velocity=(0.0, 0.5), clearance=0.8)  # v* = 0.3 m / T_wall: 1.0 m/s or 0.5 m/s
    assert shared.reward(braking)[1]["linear_velocity"] == pytest.approx(2.0 - 4.0 * 0.5)
    assert own.reward(braking)[1]["linear_velocity"] == pytest.approx(2.0)
    near_goal = _situation(position=(0.0, 3.85), velocity=(0.0, 0.5))  # v* = 0.15 m / 0.3 s, no wall
    assert own.reward(near_goal) == shared.reward(near_goal)
    assert own.reward(near_goal)[1]["linear_velocity"] == pytest.approx(2.0)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="wall_approach_time must be a finite number of seconds > 0"):
            ArriveObjective(wall_approach_time=bad)
    env = make_env("training", reward="arrive", wall_approach_time=0.6)
    assert env.objective.wall_approach_time == 0.6
    env.close()


def test_an_approach_deceleration_asks_for_a_stop_in_finite_time_not_a_creep():
    linear = ArriveObjective(approach_time=0.6)
    braking = ArriveObjective(approach_time=0.15, approach_deceleration=1.0)
    creeping = _situation(position=(0.0, 3.8), velocity=(0.0, 0.1))  # 0.2 m out at 0.1 m/s
    assert linear.reward(creeping)[1]["linear_velocity"] == pytest.approx(2.0 - 4.0 * (0.2 / 0.6 - 0.1))
    assert braking.reward(creeping)[1]["linear_velocity"] == pytest.approx(2.0 - 4.0 * (math.sqrt(0.4) - 0.1))
    on_profile = _situation(position=(0.0, 3.7), velocity=(0.0, math.sqrt(0.6)))  # v* = sqrt(2 a d) at 0.3 m
    assert braking.reward(on_profile)[1]["linear_velocity"] == pytest.approx(2.0)
    cruising = _situation(position=(0.0, 3.0), velocity=(0.0, 1.0))  # 1 m out: sqrt(2 a d) > top speed
    assert braking.reward(cruising) == linear.reward(cruising)
    settling = _situation(position=(0.0, 3.99), velocity=(0.0, 0.01 / 0.15))  # d / T below sqrt(2 a d) at 1 cm
    assert braking.reward(settling)[1]["linear_velocity"] == pytest.approx(2.0)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="approach_deceleration must be a finite number of m/s\\^2 > 0"):
            ArriveObjective(approach_deceleration=bad)
    env = make_env("training", reward="arrive", approach_deceleration=1.5)
    assert env.objective.approach_deceleration == 1.5
    env.close()


def test_a_wall_creep_charge_makes_creeping_toward_a_wall_before_the_goal_cost_closeness():
    blind, charged = ArriveObjective(stop_clearance=0.7), ArriveObjective(stop_clearance=0.7, wall_creep_charge=2.0)
    closeness = [[objective.reward(_situation(position=(0.0, y), clearance=3.0 - y))[1]["closeness"]
                  for y in (2.3, 2.5, 2.7)] for objective in (blind, charged)]  # a wall at 3 m, the goal at 4 m
    assert closeness[0] == sorted(closeness[0])  # without it, every step toward the wall pays
    assert closeness[1][0] == closeness[0][0]  # at the clearance nothing changes yet
    assert closeness[1] == sorted(closeness[1], reverse=True)  # inside it, each step costs
    assert closeness[1][2] == pytest.approx(1.0 - (1.3 + 2.0 * 0.4) / 4.0)
    goal_before_wall = _situation(position=(0.0, 3.8), clearance=0.4)  # the goal 0.2 m ahead, a wall 0.4 m
    assert charged.reward(goal_before_wall) == blind.reward(goal_before_wall)
    with pytest.raises(ValueError, match="wall_creep_charge must be a finite number >= 0"):
        ArriveObjective(wall_creep_charge=-1.0)


def test_a_speed_tolerance_charges_small_speed_errors_quadratically_and_large_ones_less_half_the_tolerance():
    exact, huber = ArriveObjective(), ArriveObjective(speed_tolerance=0.2)
    on_goal = dict(position=(0.0, 4.0), reached=True)  # v* = 0: the speed is the error
    for speed, charged in ((0.0, 0.0), (0.05, 0.05 ** 2 / 0.4), (0.2, 0.1), (0.6, 0.5)):
        rocking = _situation(velocity=(0.0, speed), **on_goal)
        assert huber.reward(rocking)[1]["linear_velocity"] == pytest.approx(2.0 - 4.0 * charged)
        assert exact.reward(rocking)[1]["linear_velocity"] == pytest.approx(2.0 - 4.0 * speed)
    with pytest.raises(ValueError, match="speed_tolerance must be a finite number >= 0"):
        ArriveObjective(speed_tolerance=-0.1)
    env = make_env("training", reward="arrive", speed_tolerance=0.2)
    assert env.objective.speed_tolerance == 0.2
    env.close()


def test_the_arrive_envs_yaw_rate_scale_sets_how_much_turning_costs():
    gentle, strict = make_env("training", reward="arrive"), make_env("training", reward="arrive", yaw_rate_scale=0.1)
    turning = _situation(yaw_rate=0.05)
    assert gentle.objective.reward(turning)[1]["angular_velocity"] == pytest.approx(0.95)
    assert strict.objective.reward(turning)[1]["angular_velocity"] == pytest.approx(0.5)
    gentle.close(), strict.close()


def test_prior_sampling_draws_its_share_from_the_warm_up_rows():
    buffer = ReplayBuffer(1000, 1, 1, 0)
    for i in range(500):
        buffer.add(np.array([i]), np.zeros(1), 0.0, np.array([i]), False, False)
    batch = buffer.sample(100, prior_rows=50, prior_share=0.5)
    drawn = batch.obs[:, 0].numpy()
    assert (drawn < 50).sum() == 50 and (drawn >= 50).sum() == 50
    uniform = buffer.sample(1000).obs[:, 0].numpy()
    assert (uniform < 50).mean() < 0.2


def test_a_layer_normed_critic_keeps_its_shapes_and_q1():
    critic = Critic(6, 2, (8, 8), n_critics=2, layer_norm=True)
    obs, action = torch.randn(5, 6), torch.rand(5, 2)
    q = critic(obs, action)
    assert q.shape == (2, 5, 1)
    torch.testing.assert_close(critic.q1(obs, action), q[0])
    assert Critic(6, 2, (8, 8), 1, layer_norm=False)(obs, action).shape == (1, 5, 1)


def _mirrored(obs: np.ndarray) -> np.ndarray:
    """The observation of the world reflected across the task frame's y axis (a car without roll or pitch)."""
    mirrored = obs.copy()
    mirrored[0], mirrored[8], mirrored[13] = -obs[0], -obs[8], -obs[13]
    mirrored[3:7] = [0.0, 0.0, obs[6], obs[5]]  # heading theta -> pi - theta
    mirrored[OBS_LAYOUT["lidar_hit_fraction"]] = obs[OBS_LAYOUT["lidar_hit_fraction"]][::-1]
    return mirrored


@pytest.mark.parametrize("encoder", ["goal-frame", "goal-bearing", "goal-bearing-fade", "goal-bearing-steady",
                                     "goal-bearing-dropout-proof", "goal-clearance",
                                     "goal-clearance-near", "goal-clearance-line"])
def test_a_symmetric_actor_steers_the_mirror_image_of_its_steering_in_a_mirrored_world(encoder, tmp_path):
    env = make_env("varied", reward="arrive")
    obs, _ = env.reset(seed=4)
    for _ in range(30):
        obs, *_ = env.step(np.array([1.0, 0.4], np.float32))
    env.close()
    obs[3:7] = np.array([0.0, 0.0, obs[5], obs[6]]) / math.hypot(obs[5], obs[6])
    torch.manual_seed(0)
    actor = Actor(OBS_SIZE, 2, (32, 32), normalize_obs=True, encoder=encoder, symmetric=True)
    actor.update_normalizer(torch.randn(64, OBS_SIZE))
    both = actor(torch.from_numpy(np.stack([obs, _mirrored(obs)])))
    torch.testing.assert_close(both[1], both[0] * torch.tensor([1.0, -1.0]), atol=1e-6, rtol=0)
    assert abs(both[0, 1].item()) > 1e-3  # the world is not symmetric, so neither is the steering
    save_actor(actor, tmp_path / "actor.pt")
    torch.testing.assert_close(load_actor(tmp_path / "actor.pt")(torch.from_numpy(obs[None])), both[:1])
    plain = Actor(OBS_SIZE, 2, (32, 32), normalize_obs=True, encoder=encoder)
    plain.load_state_dict(actor.state_dict())  # the same weights: symmetry adds none
    assert not torch.allclose(plain(torch.from_numpy(obs[None])), both[:1])


def test_a_symmetric_actor_needs_an_encoder_that_defines_its_mirror():
    with pytest.raises(ValueError, match="defines its mirror"):
        Actor(OBS_SIZE, 2, (32, 32), encoder="identity", symmetric=True)


def test_the_thesis_angular_term_is_equation_4_inside_the_arrive_objective():
    calm, rocking = _situation(yaw_rate=0.02, tilt=(0.01, -0.02)), _situation(yaw_rate=0.02, tilt=(0.1, -0.05))
    thesis = ArriveObjective(angular_term="thesis")
    assert thesis.reward(calm)[1]["angular_velocity"] == pytest.approx(1.0 - 0.05)
    assert thesis.reward(rocking)[1]["angular_velocity"] == -1.0  # 0.17 rad/s summed is over 0.09
    for s in (calm, rocking):
        assert thesis.reward(s)[1]["angular_velocity"] == ForwardToGoalObjective().reward(s)[1]["angular_velocity"]
    with pytest.raises(ValueError, match="yaw-ramp, thesis, thesis-approach"):
        ArriveObjective(angular_term="pitch")
    env = make_env("training", reward="arrive", angular_term="thesis")
    assert env.objective.angular_term == "thesis"
    env.close()


def test_the_approach_only_angular_term_charges_rocking_near_the_goal_and_ramps_the_yaw_rate_elsewhere():
    objective = ArriveObjective(angular_term="thesis-approach", approach_time=0.9, yaw_rate_scale=0.1)
    ramp = ArriveObjective(approach_time=0.9, yaw_rate_scale=0.1)
    launching = _situation(position=(0.0, 1.0), velocity=(0.0, 0.3), tilt=(0.2, 0.0), yaw_rate=0.01)
    braking = _situation(position=(0.0, 3.3), velocity=(0.0, 0.5), tilt=(0.2, 0.0), yaw_rate=0.01)
    assert objective.reward(launching)[1]["angular_velocity"] == pytest.approx(0.9)  # 3 m out: the yaw ramp
    assert ramp.reward(braking)[1]["angular_velocity"] == pytest.approx(0.9)
    assert objective.reward(braking)[1]["angular_velocity"] == -1.0  # 0.7 m out, within 0.9 s: equation 4
    calm = _situation(position=(0.0, 3.95), reached=True, tilt=(0.01, 0.0), yaw_rate=0.02)
    assert objective.reward(calm)[1]["angular_velocity"] == pytest.approx(1.0 - 0.03)
