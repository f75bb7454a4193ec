import pytest
from _composer_support import Constant, Seek, make_skill

from composer import TransferConfig, evaluate
from composer.variations import KNOWN, apply_variations, load_variations, parse_assignments


def test_a_bad_key_is_refused_with_the_known_keys():
    with pytest.raises(ValueError) as error:
        parse_assignments(["goal_distanse=3"])
    assert "goal_distanse" in str(error.value)
    assert all(key in str(error.value) for key in KNOWN)
    with pytest.raises(ValueError, match="known keys"):
        TransferConfig(worlds=("boundary-free",), variations={"walls": 0})


def test_variations_from_the_command_line_and_toml(tmp_path):
    assert parse_assignments(["goal_distance=7", "front_wall=none", "wheel_friction=[0.6, 0.9]"]) == {
        "goal_distance": 7, "front_wall": "none", "wheel_friction": [0.6, 0.9]}
    path = tmp_path / "v.toml"
    path.write_text('half_width = 1.5\nlidar_noise_std = 0.02\n')
    assert load_variations(path) == {"half_width": 1.5, "lidar_noise_std": 0.02}
    path.write_text("half_width = \n")
    with pytest.raises(ValueError, match="cannot read"):
        load_variations(path)
    with pytest.raises(ValueError, match="finite"):
        parse_assignments(["goal_radius=NaN"])


def test_variations_change_the_world_and_env():
    world, env = apply_variations("training", {"front_wall": "none", "half_width": 1.6, "goal_distance": 7.5,
                                               "lidar_dropout": 0.1})
    assert world.goal_distance == (7.5, 7.5) and world.corridor.front is None and world.corridor.half_width == 1.6
    assert max(abs(w.center[0]) for w in world.walls) == pytest.approx(1.65)
    assert env == {"lidar_dropout": 0.1}
    walled, _ = apply_variations("boundary-free", {"side_walls": True})
    assert len(walled.walls) == 2


def test_a_fly_through_is_a_pass_through_and_a_stop_is_an_arrival():
    skills = [make_skill(Constant(1.0), version="full"), make_skill(Seek(), version="seek")]
    config = TransferConfig(worlds=("boundary-free",), episodes=2, episode_steps=250,
                            variations={"goal_distance": 3.0})
    full, seek = evaluate(skills, config).rows
    assert full.arrive_rate == 0.0 and full.pass_through_rate == 1.0 and full.median_final_distance > 2.0
    assert seek.arrive_rate == 1.0 and seek.pass_through_rate == 0.0 and seek.median_final_distance < 0.5
    assert seek.mean_steps_to_arrive is not None and full.mean_steps_to_arrive is None
