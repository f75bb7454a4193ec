import numpy as np
import pytest

from primitives.learners.noise import CorrelatedGaussianNoise
from primitives.outcome import REST_SPEED, ArrivalTracker


def _track(distances, speeds, collided=None, radius=0.5):
    tracker = ArrivalTracker(radius)
    for i, (d, v) in enumerate(zip(distances, speeds, strict=True)):
        tracker.update(d, v, bool(collided and i in collided))
    return tracker


def test_coming_to_rest_inside_the_radius_and_staying_is_arriving():
    t = _track([3.0, 1.0, 0.4, 0.1, 0.1, 0.1], [1.0, 1.0, 0.5, 0.2, 0.0, 0.0])
    assert t.arrived and t.outcome == "arrived" and t.arrived_at == 5 and t.final_distance == pytest.approx(0.1)


def test_driving_through_the_goal_is_a_pass_through_not_an_arrival():
    t = _track([1.0, 0.3, 0.0, 0.3, 1.0, 3.0], [1.0] * 6)
    assert not t.arrived and t.outcome == "passed-through" and t.arrived_at is None


def test_stopping_in_the_goal_then_leaving_it_is_a_pass_through():
    t = _track([0.2, 0.2, 0.6, 1.5], [0.0, 0.0, 0.5, 0.5])
    assert t.outcome == "passed-through"


def test_creeping_at_the_rest_speed_counts_as_rest_and_a_crash_after_arriving_does_not():
    assert _track([0.2], [REST_SPEED]).arrived
    crashed = _track([0.2, 0.2, 0.2], [0.0, 0.0, 0.0], collided={2})
    assert not crashed.arrived and crashed.collided


def test_never_reaching_the_radius_is_short_or_collided():
    assert _track([5.0, 4.0], [1.0, 0.0]).outcome == "short"
    assert _track([5.0, 4.0], [1.0, 0.0], collided={1}).outcome == "collided"


@pytest.mark.parametrize(("theta", "episodes"), [(1.0, 100), (0.5, 100), (0.15, 1000)])
def test_noise_std_is_the_configured_std(theta, episodes):
    # 100 episodes of 100 steps are 10k samples per action dimension; the strongly correlated
    # noise (theta 0.15, about 800 independent samples in 10k) gets ten times as many
    noise = CorrelatedGaussianNoise(0.3, theta, 2, np.random.default_rng(0))
    samples = []
    for _ in range(episodes):
        noise.reset()
        samples += [noise() for _ in range(100)]
    std = np.asarray(samples).std(axis=0)
    assert std == pytest.approx([0.3, 0.3], rel=0.05)


def test_correlated_noise_is_correlated_and_independent_noise_is_not():
    def lag1(theta):
        noise = CorrelatedGaussianNoise(1.0, theta, 1, np.random.default_rng(1))
        noise.reset()
        x = np.array([noise()[0] for _ in range(20_000)])
        return np.corrcoef(x[:-1], x[1:])[0, 1]

    assert lag1(0.1) == pytest.approx(0.9, abs=0.02)
    assert abs(lag1(1.0)) < 0.03


def test_noise_refuses_a_bad_std_or_theta():
    with pytest.raises(ValueError, match="std"):
        CorrelatedGaussianNoise(float("nan"), 0.5, 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="theta"):
        CorrelatedGaussianNoise(0.1, 0.0, 2, np.random.default_rng(0))
