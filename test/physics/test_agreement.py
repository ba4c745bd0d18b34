import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from soilcomp_ros.physics.agreement import RunningAgreement

finite = st.floats(-1e6, 1e6, allow_nan=False)


@given(st.lists(st.tuples(finite, finite), min_size=3, max_size=60))
def test_running_statistics_equal_numpy_on_the_same_pairs(pairs):
    predicted, measured = np.array(pairs).T
    agreement = RunningAgreement()
    for p, m in pairs:
        agreement.add(p, m)
    assert agreement.n == len(pairs)
    assert agreement.bias == pytest.approx(np.mean(predicted - measured), abs=1e-6)
    assert agreement.rmse == pytest.approx(np.sqrt(np.mean((predicted - measured) ** 2)),
                                           rel=1e-9, abs=1e-6)
    if np.std(predicted) > 1e-3 and np.std(measured) > 1e-3:
        assert agreement.r == pytest.approx(np.corrcoef(predicted, measured)[0, 1], abs=1e-7)


def test_perfect_and_inverse_agreement():
    same, inverse = RunningAgreement(), RunningAgreement()
    for x in (1e3, 5e3, 2e4, 8e4):
        same.add(x + 100.0, x)
        inverse.add(-x, x)
    assert same.r == pytest.approx(1.0)
    assert same.bias == pytest.approx(100.0)
    assert inverse.r == pytest.approx(-1.0)


def test_undefined_until_two_pairs_and_rejects_nan():
    agreement = RunningAgreement()
    assert math.isnan(agreement.r) and math.isnan(agreement.bias)
    agreement.add(1.0, 2.0)
    assert math.isnan(agreement.r)
    with pytest.raises(ValueError, match="finite"):
        agreement.add(math.nan, 1.0)
    assert agreement.n == 1
