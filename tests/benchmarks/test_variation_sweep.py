"""The variation sweep: its draws are valid variations, reproducible, and its tables name what failed."""

import numpy as np
from variation_sweep import REFERENCE, blocked, draw_variation, failure_rows, measure_one, summary_rows

from composer.variations import check_variations


def test_the_draws_are_known_variations_from_their_seed_and_cover_open_walled_and_blocked_worlds():
    draws = [draw_variation(np.random.default_rng(7)) for _ in range(2)]
    assert draws[0] == draws[1]
    rng = np.random.default_rng(0)
    drawn = [draw_variation(rng) for _ in range(300)]
    for _, variations in drawn:
        check_variations(variations)
        assert 1.0 <= variations["goal_distance"] <= 12.0 and variations["yaw_jitter"] <= 0.8
        if blocked(variations):
            assert 1.0 <= variations["front_wall"] < variations["goal_distance"]
    fronts = [v["front_wall"] for _, v in drawn]
    assert "none" in fronts and any(blocked(v) for _, v in drawn)
    assert any(isinstance(f, float) and f > v["goal_distance"] for f, (_, v) in zip(fronts, drawn, strict=True))
    assert {w for w, _ in drawn} == {"training", "continuous-path", "boundary-free"}
    assert {v["side_walls"] for _, v in drawn} == {True, False}


def test_the_scripted_controller_arrives_in_a_drawn_variation_and_only_failures_are_listed():
    variations = {"goal_distance": 3.0, "front_wall": "none", "wheel_friction": 1.0}
    row = measure_one((REFERENCE, 0, "continuous-path", variations, 1))
    assert row["arrive_rate"] == 1.0 and row["collision_rate"] == 0.0 and not row["blocked"]
    crashed = {**row, "skill": "other", "arrive_rate": 0.0, "collision_rate": 1.0}
    fine_elsewhere = {**row, "variation": 1}
    results = [row, crashed, fine_elsewhere, {**fine_elsewhere, "skill": "other"}]
    failures = failure_rows(results, [REFERENCE, "other"])
    assert [f[0] for f in failures] == ["0"]
    assert failures[0][-2:] == ["100% / 0%", "0% / 100%"]
    summary = summary_rows(results, [REFERENCE, "other"])
    assert summary[1][2] == "50.0% (0%)" and summary[1][3] == "50.0% (100%)"


def test_the_beyond_ranges_draw_past_the_user_ranges_from_the_same_stream():
    from variation_sweep import RANGES

    assert draw_variation(np.random.default_rng(3)) == draw_variation(np.random.default_rng(3), RANGES["user"])
    rng_user, rng_beyond = np.random.default_rng(0), np.random.default_rng(0)
    pairs = [(draw_variation(rng_user), draw_variation(rng_beyond, RANGES["beyond"])) for _ in range(200)]
    for (world_u, _), (world_b, beyond) in pairs:
        check_variations(beyond)
        assert world_u == world_b
    beyond = [b for _, (_, b) in pairs]
    assert max(b["goal_distance"] for b in beyond) > 12.0 and max(b["lidar_dropout"] for b in beyond) > 0.1
    assert min(b["wheel_friction"] for b in beyond) < 0.45 and max(b["lidar_noise_std"] for b in beyond) > 0.05


def test_a_ref_with_a_shield_runs_the_skill_through_it_and_an_unknown_shield_is_refused():
    import pytest
    from variation_sweep import skill_for

    from envs import NUM_RAYS, OBS_LAYOUT, OBS_SIZE
    from envs.lidar import MAX_RANGE, MIN_RANGE

    obs = np.zeros(OBS_SIZE, np.float32)
    obs[OBS_LAYOUT["goal_distance"]] = 5.0
    obs[OBS_LAYOUT["orientation"]] = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]  # nose along +y
    angles = np.linspace(-0.75 * np.pi, 0.75 * np.pi, NUM_RAYS)
    ranges = np.where(np.cos(angles) > 0.05, 0.6 / np.maximum(np.cos(angles), 0.05), MAX_RANGE)  # a wall 0.6 m ahead
    obs[OBS_LAYOUT["lidar_hit_fraction"]] = np.clip((ranges - MIN_RANGE) / (MAX_RANGE - MIN_RANGE), 0.0, 1.0)
    plain, shielded = skill_for(REFERENCE), skill_for(REFERENCE + "+front-clearance")
    assert shielded.ref == REFERENCE + "+front-clearance"
    assert plain.act(obs)[0] == pytest.approx(1.0)  # the controller brakes from 0.5 m, so it still cruises here
    assert shielded.act(obs) == pytest.approx([0.3, plain.act(obs)[1]], abs=1e-4)  # (0.6 - 0.45) / 0.5
    with pytest.raises(ValueError, match="unknown action shield 'brakes'"):
        skill_for(REFERENCE + "+brakes")
