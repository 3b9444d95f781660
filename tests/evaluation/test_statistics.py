"""Bootstrap intervals over episodes (rn_gym.evaluation.statistics)."""

from __future__ import annotations

import numpy as np
import pytest

from rn_gym.evaluation.statistics import bootstrap_ci, paired_difference


def test_the_interval_of_a_normal_sample_matches_the_normal_theory_interval() -> None:
    values = np.random.default_rng(3).normal(10.0, 2.0, 400)
    low, high = bootstrap_ci(values)
    half_width = 1.96 * values.std(ddof=1) / np.sqrt(len(values))  # 0.196 for sigma 2, n 400
    assert low < values.mean() < high
    assert (high - low) / 2 == pytest.approx(half_width, rel=0.1)


def test_a_constant_has_a_point_interval_and_the_interval_is_seeded() -> None:
    assert bootstrap_ci([0.25] * 7) == (0.25, 0.25)
    values = np.arange(20.0)
    assert bootstrap_ci(values) == bootstrap_ci(values)
    assert bootstrap_ci(values, seed=1) != bootstrap_ci(values)


def test_pairing_cancels_what_the_episodes_share() -> None:
    rng = np.random.default_rng(0)
    shared = rng.uniform(0.0, 10.0, 50)  # episodes differ far more than the two policies do
    a, b = shared + 0.1 + rng.normal(0.0, 0.01, 50), shared
    paired = paired_difference(a, b)
    assert paired["mean"] == pytest.approx(np.mean(a - b))
    low, high = paired["ci95"]
    assert 0.0 < low < 0.1 < high < 0.11
    unpaired_low, unpaired_high = bootstrap_ci(a)
    assert unpaired_high - unpaired_low > 10 * (high - low)


@pytest.mark.parametrize("values", [[], [1.0, float("nan")], [[1.0, 2.0]]])
def test_bad_values_are_refused(values: list) -> None:
    with pytest.raises(ValueError, match="values must be"):
        bootstrap_ci(values)


def test_unpaired_episodes_are_refused() -> None:
    with pytest.raises(ValueError, match="the same episodes"):
        paired_difference([1.0, 2.0], [1.0])
