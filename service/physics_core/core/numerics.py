"""Small numeric pieces the whole core shares, with the reference's exact semantics.

The Java reference formats numbers with ``Locale.ROOT`` (HALF_UP on the shortest decimal
representation) and clamps with NaN-propagating ``Math.min``/``Math.max``; the strings on the wire
and the clamps here match it so a robot switching between the two sees the same text.
"""

from __future__ import annotations

import math
from decimal import ROUND_HALF_UP, Decimal, localcontext


def java_format(value: float, decimals: int) -> str:
    """Format like Java's ``String.format(Locale.ROOT, "%.Nf", value)``."""
    if type(value) is float and value - value == 0.0:  # a finite float: the hot path, same rule
        shortest = repr(value)
        if "e" not in shortest and (
            shortest[-1] != "5" or len(shortest) - shortest.index(".") != decimals + 2
        ):
            # Not a tie on the shortest representation (see below); "%.*f" is the f-string's format.
            return "%.*f" % (decimals, value)
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "Infinity" if value > 0 else "-Infinity"
    shortest = repr(float(value))
    if "e" not in shortest:
        digits = shortest.partition(".")[2]
        if len(digits) != decimals + 1 or digits[-1] != "5":
            # Not a tie on the shortest representation: rounding the exact binary value (what
            # Python does) gives the same digits as HALF_UP on the shortest one, and is ~10x
            # cheaper, which matters because the Reason text is formatted on every update.
            return f"{value:.{decimals}f}"
    quantum = Decimal(1).scaleb(-decimals)
    exact = Decimal(shortest)
    if abs(value) < 1e15:
        rounded = exact.quantize(quantum, rounding=ROUND_HALF_UP)
    else:
        # Beyond the default 28-digit context quantize would raise; widen it for this one value.
        with localcontext() as ctx:
            ctx.prec = 330 + decimals
            rounded = exact.quantize(quantum, rounding=ROUND_HALF_UP)
    text = f"{rounded:f}"
    if text.startswith("-") and rounded == 0:
        # Java keeps the sign of a negative number that rounds to zero ("-0"), as does Decimal.
        return text
    return text


def java_max(a: float, b: float) -> float:
    """``Math.max``: NaN when either argument is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


def java_min(a: float, b: float) -> float:
    """``Math.min``: NaN when either argument is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


def clamp01(x: float) -> float:
    """``min(1, max(0, x))`` with NaN passing through, as the reference's clamps do."""
    if x != x:
        return x
    if x < 0.0:
        return 0.0
    if x > 1.0:
        return 1.0
    return x


def clamp(x: float, low: float, high: float) -> float:
    if x != x:
        return x
    if x < low:
        return low
    if x > high:
        return high
    return x


def saturate(x: float) -> float:
    """The estimator's penalty saturation: NaN counts as fully saturated (1.0)."""
    if x != x:
        return 1.0
    return clamp01(x)


def is_finite(x: float) -> bool:
    return x == x and x not in (math.inf, -math.inf)


class Ema:
    """Exponential moving average; the first value after construction or reset passes through."""

    def __init__(self, alpha: float) -> None:
        self.alpha = min(1.0, max(0.001, alpha))
        self.value = 0.0
        self.initialized = False

    def update(self, x: float) -> float:
        if self.initialized:
            self.value = self.alpha * x + (1.0 - self.alpha) * self.value
        else:
            self.value = x
            self.initialized = True
        return self.value

    def reset(self) -> None:
        self.value = 0.0
        self.initialized = False
