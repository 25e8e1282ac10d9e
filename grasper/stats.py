"""Small statistics for paired evaluations: Wilson intervals, paired differences, rolling rates."""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["wilson_interval", "mean_interval", "trials_to_rolling", "Z95"]

Z95 = 1.959963984540054  # two-sided 95 % normal quantile

# two-sided 95 % Student-t quantiles by degrees of freedom (1..30); beyond, the normal one
_T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default).

    >>> [round(x, 3) for x in wilson_interval(57, 60)]
    [0.863, 0.983]
    >>> wilson_interval(0, 0)
    (nan, nan)
    """
    if n < 0 or not 0 <= successes <= max(n, 0):
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def mean_interval(xs: Sequence[float]) -> tuple[float, float, float]:
    """Mean and its 95 % Student-t interval, ``(mean, low, high)`` (nan bounds for n < 2).

    >>> [round(v, 3) for v in mean_interval([0.5, 0.6, 0.7])]
    [0.6, 0.352, 0.848]
    """
    n = len(xs)
    if n == 0:
        return math.nan, math.nan, math.nan
    m = sum(xs) / n
    if n < 2:
        return m, math.nan, math.nan
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    t = _T95[n - 2] if n - 1 <= len(_T95) else Z95
    half = t * sd / math.sqrt(n)
    return m, m - half, m + half


def trials_to_rolling(successes: Sequence[bool], rate: float = 0.9, window: int = 10) -> int | None:
    """Trials until the success rate over the last `window` trials first reaches `rate`.

    >>> trials_to_rolling([False] * 3 + [True] * 10)
    12
    >>> trials_to_rolling([True, False] * 10) is None
    True
    """
    for i in range(window, len(successes) + 1):
        if sum(successes[i - window : i]) / window >= rate:
            return i
    return None
