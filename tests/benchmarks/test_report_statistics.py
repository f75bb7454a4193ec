"""The statistics behind ``benchmarks/report.py``'s table 4 and verdict."""

import numpy as np
import pytest


def test_max_average_reward_counts_only_full_windows_of_episodes(report):
    lucky_first_episode = np.r_[300.0, np.full(150, 10.0)]
    assert report.max_average_reward(lucky_first_episode, window=100) == pytest.approx(12.9)


def test_max_average_reward_of_a_short_run_is_the_mean_of_all_its_episodes(report):
    assert report.max_average_reward(np.array([1.0, 2.0, 6.0]), window=100) == pytest.approx(3.0)


def test_a_difference_within_the_spread_over_seeds_decides_nothing(report):
    assert report.greater([8.5, 6.0, 11.0, 9.0, 8.0], [8.0, 7.5, 9.0, 8.5, 7.0]) is None


def test_a_difference_beyond_the_spread_decides_either_way(report):
    low, high = [60.0, 62.0, 64.0], [120.0, 118.0, 125.0]
    assert report.greater(high, low) is True
    assert report.greater(low, high) is False


def test_a_single_seed_is_compared_by_its_mean(report):
    assert report.greater([100.0], [90.0, 95.0]) is True
