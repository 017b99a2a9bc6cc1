"""java_format: Java's Locale.ROOT %.Nf (HALF_UP on the shortest repr), spec-core-pipeline 1.6."""

import math
from decimal import ROUND_HALF_UP, Decimal, localcontext

from hypothesis import given, settings
from hypothesis import strategies as st

from physics_core.core.numerics import java_format


def test_the_jdk_checked_vectors():
    assert java_format(0.5, 0) == "1"
    assert java_format(2.5, 0) == "3"
    assert java_format(86.5, 0) == "87"
    assert java_format(0.15, 1) == "0.2"
    assert java_format(0.125, 2) == "0.13"
    assert java_format(1.005, 2) == "1.01"
    assert java_format(math.inf, 1) == "Infinity"
    assert java_format(-math.inf, 1) == "-Infinity"
    assert java_format(math.nan, 1) == "NaN"
    assert java_format(-0.04, 1) == "-0.0"


def test_values_beyond_the_decimal_context_format_instead_of_raising():
    assert java_format(1e300, 0) == "1" + "0" * 300
    assert java_format(-2.5e20, 1) == "-250000000000000000000.0"


def _half_up_on_shortest(value: float, decimals: int) -> str:
    with localcontext() as ctx:
        ctx.prec = 400
        rounded = Decimal(repr(value)).quantize(Decimal(1).scaleb(-decimals), rounding=ROUND_HALF_UP)
    return f"{rounded:f}"


@settings(max_examples=500, deadline=None)
@given(
    value=st.one_of(
        st.floats(-1e6, 1e6, allow_nan=False),
        st.integers(-100_000, 100_000).map(lambda n: n / 1000.0),  # many exact ties
        st.integers(-10_000, 10_000).map(lambda n: n / 8.0),
    ),
    decimals=st.integers(0, 3),
)
def test_the_fast_path_agrees_with_half_up_on_the_shortest_repr(value, decimals):
    assert java_format(value, decimals) == _half_up_on_shortest(value, decimals)
