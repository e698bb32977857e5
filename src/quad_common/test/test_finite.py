"""first_non_finite: the sum-first check finds every NaN and infinity, and only those."""
import math

import pytest

from quad_common.finite import first_non_finite


@pytest.mark.parametrize('values, expected', [
    ((1.0, 2.0, -3.0), None),
    ((), None),
    ((1e308, 1e308, -0.0), None),            # finite values whose sum overflows: they pass
    ((0.0, math.inf, 1.0), math.inf),
    ((-math.inf, 5.0), -math.inf),
    ((math.inf, -math.inf), math.inf),       # the sum is NaN; the first bad value is named
    ((2.0, math.nan, math.inf), math.nan),
])
def test_first_non_finite(values, expected):
    got = first_non_finite(values)
    if expected is None:
        assert got is None
    elif math.isnan(expected):
        assert got is not None and math.isnan(got)
    else:
        assert got == expected
