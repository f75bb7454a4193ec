import numpy as np
import pytest

import primitives  # noqa: F401
from envs.world_distribution import VARIED, WorldDistribution, resolve_world
from primitives.forward_to_goal import make_env


def _rollout(env, seed, steps=80):
    obs, _ = env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 2))
    out = [obs]
    for a in actions:
        obs, *_ = env.step(a)
        out.append(obs)
    return np.array(out)


def test_a_seed_gives_the_same_world_friction_and_trajectory_after_other_episodes():
    a, b = make_env("varied"), make_env("varied")
    first = _rollout(a, 5)
    layout, friction = a.layout, a.wheel_friction
    _rollout(b, 11)  # another world and friction first
    assert b.layout != layout
    second = _rollout(b, 5)
    assert b.layout == layout and b.wheel_friction == friction
    np.testing.assert_array_equal(first, second)
    a.close(), b.close()


def test_seeds_draw_different_worlds_across_the_distribution():
    env = make_env("varied")
    layouts = []
    for seed in range(40):
        env.reset(seed=seed)
        layouts.append(env.layout)
    env.close()
    distances = [np.hypot(lay.goal[0] - lay.start[0], lay.goal[1] - lay.start[1]) for lay in layouts]
    assert min(distances) < 3.0 and max(distances) > 8.0
    assert {lay.side_walls for lay in layouts} == {True, False}
    assert {lay.front_wall is None for lay in layouts} == {True, False}
    frictions = [lay.wheel_friction for lay in layouts]
    assert VARIED.wheel_friction[0] <= min(frictions) < max(frictions) <= VARIED.wheel_friction[1]


def test_the_goal_is_on_the_task_frames_axis_and_walls_touch_as_walls():
    env = make_env("varied")
    obs, info = env.reset(seed=3)
    assert info["goal"][0] == 0.0 and info["goal_distance"] == pytest.approx(np.hypot(*env.layout.goal), abs=0.3)
    env.close()
    narrow = WorldDistribution("narrow", "", half_width=(0.6, 0.6), side_walls=1.0, yaw_jitter=0.0,
                               start_lateral=(0.0, 0.0), goal_lateral=(0.0, 0.0))
    env = make_env(narrow)
    env.reset(seed=0)
    hit = False
    for _ in range(120):  # full throttle, full left: into the side wall
        _, _, terminated, _, info = env.step(np.array([1.0, 1.0]))
        hit |= info["collided"]
        if terminated:
            break
    assert hit and terminated
    env.close()


def test_fixed_worlds_take_a_friction_range_drawn_per_reset():
    env = make_env("continuous-path", wheel_friction=(0.5, 1.5))
    drawn = set()
    for seed in (0, 1, 0):
        env.reset(seed=seed)
        drawn.add((seed, env.wheel_friction))
    assert len(drawn) == 2 and all(0.5 <= f <= 1.5 for _, f in drawn)
    env.close()


@pytest.mark.parametrize("bad", [{"half_width": (0.1, 1.0)}, {"front_wall": 1.5}, {"yaw_jitter": 2.0},
                                 {"goal_distance": (float("nan"), 1.0)}])
def test_a_bad_distribution_is_refused_with_the_field(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        VARIED.with_overrides(**bad)


def test_unknown_world_names_list_every_world_and_distribution():
    with pytest.raises(ValueError, match="varied"):
        resolve_world("moon")
    with pytest.raises(ValueError, match="wheel_friction"):
        make_env("training", wheel_friction=0.0)
    with pytest.raises(ValueError, match="lidar_noise_std"):
        make_env("training", lidar_noise_std=float("nan"))


def test_a_blocked_episode_puts_the_front_wall_between_start_and_goal_and_changes_nothing_else():
    from envs.world_distribution import VARIED_BLOCKED

    blocked = 0
    for seed in range(400):
        open_layout = VARIED.sample(np.random.default_rng(seed))
        layout = VARIED_BLOCKED.sample(np.random.default_rng(seed))
        assert not open_layout.blocked
        if layout.blocked:
            assert layout.front_wall < layout.goal[1]
            blocked += 1
            assert layout.front_wall >= VARIED_BLOCKED.BLOCK_MIN
        else:
            assert layout == open_layout  # the same draws: only the wall moves
        assert (layout.start, layout.goal, layout.wheel_friction) == (
            open_layout.start, open_layout.goal, open_layout.wheel_friction)
    assert 0.10 < blocked / 400 < 0.20  # blocked = 0.15, less the 1 m goals a wall cannot stand before
    with pytest.raises(ValueError, match="blocked must be a probability"):
        WorldDistribution("bad", "", blocked=1.5)


def test_forward_to_goal_trains_where_its_preset_says_or_where_asked():
    spec = primitives.get_spec("forward-to-goal")
    assert spec.run_setup("tuned")[0] == "varied-blocked-rolling"
    assert spec.run_setup("tuned", "varied")[0] == "varied"
    assert spec.run_setup("tuned", "varied-blocked")[0] == "varied-blocked"
    with pytest.raises(ValueError, match="has no world 'varied-closed'; expected one of .*varied-blocked"):
        spec.run_setup("tuned", "varied-closed")


def test_a_mixed_distribution_draws_its_parts_by_weight_and_each_episode_from_its_seed():
    from envs.world_distribution import BLOCKED_CLOSE, VARIED_BLOCKED_35, VARIED_BLOCKED_CLOSE, MixedDistribution

    layouts = [VARIED_BLOCKED_CLOSE.sample(np.random.default_rng(seed)) for seed in range(600)]
    close = [lay for lay in layouts if lay.side_walls and lay.half_width <= 1.0 and lay.blocked
             and lay.goal[1] <= 4.0]
    assert 0.15 <= len(close) / 600 < 0.25  # the 15% corner, plus the wider part's own draws of it
    assert all(lay.front_wall >= BLOCKED_CLOSE.BLOCK_MIN for lay in close)
    again = [VARIED_BLOCKED_CLOSE.sample(np.random.default_rng(seed)) for seed in range(20)]
    assert again == layouts[:20]
    only_wide = MixedDistribution("wide", "", ((VARIED_BLOCKED_35, 1.0),))
    rng, reference = np.random.default_rng(3), np.random.default_rng(3)
    reference.uniform()  # the part's pick
    assert only_wide.sample(rng) == VARIED_BLOCKED_35.sample(reference)
    short = VARIED_BLOCKED_CLOSE.with_overrides(goal_distance=2.0)
    assert {part.goal_distance for part, _ in short.parts} == {(2.0, 2.0)}
    with pytest.raises(ValueError, match="weight > 0"):
        MixedDistribution("bad", "", ((VARIED, 0.0),))
    with pytest.raises(ValueError, match="no field"):
        VARIED_BLOCKED_CLOSE.with_overrides(goal_radius=1.0)
    spec = primitives.get_spec("forward-to-goal")
    assert spec.run_setup("tuned", "varied-blocked-close")[0] == "varied-blocked-close"


def test_the_cone_distribution_starts_as_far_off_as_forward_to_goals_initiation_cone():
    import math

    from envs.world_distribution import VARIED_BLOCKED_35, VARIED_BLOCKED_CONE
    from primitives.forward_to_goal.spec import GOAL_CONE

    def offsets(distribution):
        rng = np.random.default_rng(0)
        layouts = [distribution.sample(rng) for _ in range(500)]
        return [abs(lay.yaw - math.atan2(lay.goal[1], lay.goal[0])) for lay in layouts]  # from the goal's direction

    assert max(offsets(VARIED_BLOCKED_35)) < 0.46
    assert 0.75 < max(offsets(VARIED_BLOCKED_CONE)) <= GOAL_CONE


def test_the_wide_distribution_reaches_every_knob_the_user_variation_sweep_draws():
    import sys
    from pathlib import Path

    from envs.world_distribution import VARIED_BLOCKED_35, VARIED_BLOCKED_WIDE

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from variation_sweep import RANGES

    user, beyond = RANGES["user"], RANGES["beyond"]
    wide, narrow = VARIED_BLOCKED_WIDE, VARIED_BLOCKED_35
    assert wide.goal_distance[1] >= user.goal > narrow.goal_distance[1]
    assert wide.wheel_friction[0] <= user.grip[0] < narrow.wheel_friction[0]
    assert wide.wheel_friction[1] >= user.grip[1] > narrow.wheel_friction[1]
    assert wide.lidar_noise_std[1] >= user.noise > narrow.lidar_noise_std[1]
    assert wide.lidar_dropout[1] >= user.dropout > narrow.lidar_dropout[1]
    assert wide.half_width[0] <= user.half_width[0] and wide.half_width[1] >= user.half_width[1]
    # the beyond sweep draws past the wide distribution in every knob it stretches
    assert beyond.goal > wide.goal_distance[1] and beyond.dropout > wide.lidar_dropout[1]
    assert beyond.noise > wide.lidar_noise_std[1] and beyond.half_width[1] > wide.half_width[1]
    assert beyond.grip[0] < wide.wheel_friction[0] and beyond.grip[1] > wide.wheel_friction[1]
    rng = np.random.default_rng(0)
    layouts = [wide.sample(rng) for _ in range(400)]
    assert max(lay.lidar_dropout for lay in layouts) > 0.14 and max(lay.goal[1] for lay in layouts) > 11.5
    assert any(lay.front_wall is not None and lay.front_wall < lay.goal[1] for lay in layouts)


def test_rolling_starts_draw_after_the_layout_and_the_car_starts_at_the_drawn_speed():
    from envs.world_distribution import VARIED_BLOCKED_ROLLING, VARIED_BLOCKED_WIDE

    # a distribution without rolling starts draws its 13 numbers and no more: earlier runs' streams stay
    rng, reference = np.random.default_rng(4), np.random.default_rng(4)
    VARIED_BLOCKED_WIDE.sample(rng)
    reference.uniform(size=13)
    assert rng.uniform() == reference.uniform()
    # with them, the layout is the wide one's and only the start's motion is added
    layouts = [VARIED_BLOCKED_ROLLING.sample(np.random.default_rng(seed)) for seed in range(300)]
    for seed, layout in enumerate(layouts[:20]):
        still = VARIED_BLOCKED_WIDE.sample(np.random.default_rng(seed))
        assert (layout.start, layout.yaw, layout.goal, layout.front_wall) == (
            still.start, still.yaw, still.goal, still.front_wall)
    rolling = [lay for lay in layouts if lay.start_speed > 0.0]
    assert 0.4 < len(rolling) / 300 < 0.6
    assert all(0.1 <= lay.start_speed <= 0.6 and abs(lay.start_yaw_rate) <= 0.3 for lay in rolling)
    assert all(lay.start_yaw_rate == 0.0 for lay in layouts if lay.start_speed == 0.0)
    env = make_env("varied-blocked-rolling")
    seed = next(s for s, lay in enumerate(layouts) if lay.start_speed > 0.4)
    obs, info = env.reset(seed=seed)
    assert info["speed"] == pytest.approx(layouts[seed].start_speed, rel=0.02)
    assert obs[13] == pytest.approx(layouts[seed].start_yaw_rate, abs=1e-3)  # the yaw rate, task frame z
    np.testing.assert_array_equal(_rollout(env, seed), _rollout(env, seed))
    env.close()
    with pytest.raises(ValueError, match="start_speed must be a range"):
        WorldDistribution("bad", "", start_speed=(0.2, 1.5))
    with pytest.raises(ValueError, match="rolling_start must be a probability"):
        WorldDistribution("bad", "", rolling_start=2.0)


def test_a_fixed_world_starts_rolling_when_varied_so_and_refuses_a_bad_speed():
    from composer.variations import apply_variations

    world, _ = apply_variations("continuous-path", {"start_speed": 0.5})
    env = make_env(world)
    _, info = env.reset(seed=0)
    assert info["speed"] == pytest.approx(0.5, rel=0.02)
    env.close()
    with pytest.raises(ValueError, match="start_speed must be a finite number, got 'fast'"):
        apply_variations("continuous-path", {"start_speed": "fast"})
    with pytest.raises(ValueError, match=r"start_speed must be in \[0, 1\] m/s"):
        apply_variations("continuous-path", {"start_speed": 3.0})


def test_side_openings_draw_after_everything_else_and_open_only_standing_side_walls():
    from dataclasses import replace

    from envs.world_distribution import VARIED_BLOCKED_JUNCTION, VARIED_BLOCKED_ROLLING

    layouts = [VARIED_BLOCKED_JUNCTION.sample(np.random.default_rng(seed)) for seed in range(400)]
    for seed, layout in enumerate(layouts[:30]):  # the rolling distribution's layout, an opening added
        assert replace(layout, opening=None) == VARIED_BLOCKED_ROLLING.sample(np.random.default_rng(seed))
    opened = [lay for lay in layouts if lay.opening is not None]
    assert all(lay.side_walls for lay in opened)
    assert 0.2 < len(opened) / sum(lay.side_walls for lay in layouts) < 0.4
    assert {lay.opening[0] for lay in opened} == {-1, 1}
    assert all(0.5 <= near <= 6.0 and 1.2 <= far - near <= 3.0 for _, near, far in (lay.opening for lay in opened))
    assert not VARIED_BLOCKED_ROLLING.side_openings and VARIED_BLOCKED_JUNCTION.side_openings
    with pytest.raises(ValueError, match="side_opening must be a probability"):
        WorldDistribution("bad", "", side_opening=1.5)


def test_an_opening_leaves_a_gap_in_its_side_wall_with_a_branch_walled_on_both_sides():
    env = make_env("varied-blocked-junction")
    env.reset(seed=3)
    side, near, far = env.layout.opening
    inner = env.layout.half_width
    boxes = env.arena.wall_boxes()
    along_side = [(c, h) for c, h in boxes if abs(c[0] - side * (inner + 0.05)) < 1e-6 and h[1] > 1.0]
    assert len(along_side) == 2  # the side wall before the opening and after it
    spans = sorted((c[1] - h[1], c[1] + h[1]) for c, h in along_side)
    assert spans[0][1] == pytest.approx(near) and spans[1][0] == pytest.approx(far)
    branch = [(c, h) for c, h in boxes if side * (c[0] - h[0] * side) >= inner - 1e-6 and h[0] > 1.0]
    faces = sorted(c[1] + (h[1] if c[1] < near else -h[1]) for c, h in branch)
    assert faces == pytest.approx([near, far])
    np.testing.assert_array_equal(_rollout(env, 3), _rollout(env, 3))
    env.close()


def test_open_ground_stands_no_wall_and_the_open_mixes_draw_it_in_a_fifth_more_of_their_episodes():
    from envs.world_distribution import VARIED_BLOCKED_OPEN, VARIED_BLOCKED_ROLLING, VARIED_JUNCTION_OPEN

    def wall_free(layout) -> bool:
        return not layout.side_walls and not layout.back_wall and layout.front_wall is None

    rolling = [VARIED_BLOCKED_ROLLING.sample(np.random.default_rng(seed)) for seed in range(1000)]
    mixed = [VARIED_BLOCKED_OPEN.sample(np.random.default_rng(seed)) for seed in range(1000)]
    assert sum(map(wall_free, rolling)) / 1000 < 0.05
    assert 0.17 < sum(map(wall_free, mixed)) / 1000 < 0.27
    junctions = [VARIED_JUNCTION_OPEN.sample(np.random.default_rng(seed)) for seed in range(1000)]
    assert 0.17 < sum(map(wall_free, junctions)) / 1000 < 0.27 and any(lay.opening for lay in junctions)
    env = make_env("open-ground")
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        assert len(env.wall_boxes()) == 0 and 1.0 <= env.layout.goal[1] <= 12.0
    env.close()
    assert primitives.get_spec("forward-to-goal").run_setup("tuned", "varied-blocked-open")[0] == "varied-blocked-open"


def test_walls_made_without_openings_refuse_a_layout_with_one():
    from dataclasses import replace

    env = make_env("varied-blocked-rolling")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="made without openings"):
        env.arena.movable_walls.place(replace(env.layout, side_walls=True, opening=(1, 1.0, 2.5)))
    env.close()
