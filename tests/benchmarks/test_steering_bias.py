"""The steering-bias diagnostic's per-episode counts (``benchmarks/steering_bias.py``)."""

import primitives

assert primitives  # registers every primitive


def test_the_controller_arrives_and_holds_so_it_moves_on_part_of_the_episode_only():
    import steering_bias

    (row,) = steering_bias.measure("forward-to-goal@scripted", "boundary-free", 1)
    assert 50 < row["moving_steps"] < 300  # it drives about 4.5 m, then stands still for the rest of the 400 steps
    assert 0 < row["eq4_charged_steps"] <= row["moving_steps"] + 5  # equation 4 charges while it moves
    assert abs(row["first_steering"]) <= 0.2 and row["thesis_reward"] > 200.0


def test_the_charged_steps_split_into_launch_cruise_and_approach_and_the_controller_steers_smoothly():
    import steering_bias

    (row,) = steering_bias.measure("forward-to-goal@scripted", "boundary-free", 1)
    phases = row["eq4_charged_launch"] + row["eq4_charged_cruise"] + row["eq4_charged_approach"]
    assert 0 < phases <= row["eq4_charged_steps"]
    assert row["eq4_charged_launch"] > 0  # the chassis pitches as it speeds up from rest
    assert 0.0 <= row["moving_steering_change"] < 0.05


def test_the_approach_profile_slows_toward_the_goal_and_the_approach_ends_at_the_first_rest():
    import numpy as np
    import steering_bias

    (row,) = steering_bias.measure("forward-to-goal@scripted", "boundary-free", 1)
    profile = np.array(row["approach_profile"])
    assert len(profile) == round(steering_bias.PROFILE_SPAN / steering_bias.PROFILE_BIN)
    near, far = np.nanmean(profile[:4]), np.nanmean(profile[-4:])  # the last 0.2 m, and 1.3-1.5 m out
    assert near < 0.5 * far  # the controller slows proportionally over its last metre
    assert 0 < row["approach_steps"] < row["moving_steps"]
