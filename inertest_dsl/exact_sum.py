"""The correctly rounded sum of a float64 array, vectorised: :func:`math.fsum`'s value, faster.

``math.fsum`` walks an array one Python float at a time (about 100 ns per sample): the channel
means of a 10-h record at 100 Hz spent more time there than stepping the models. Here the
samples are split level by level into parts whose array sums are exact (error-free extraction,
Rump, Ogita and Oishi, "Accurate floating-point summation", SIAM J. Sci. Comput. 31, 2008):
with ``sigma`` a power of two at least ``2 n max|r|``, ``q = (sigma + r) - sigma`` is ``r``
rounded to a multiple of ``ulp(sigma) / 2``, ``r - q`` is exact, and every partial sum of the
``q`` is such a multiple below ``sigma``, hence exact in whatever order numpy adds them. Each
level peels about ``52 - log2 n`` bits; when nothing is left, the exact sum is the sum of the
few level sums, which ``math.fsum`` rounds correctly: the value ``math.fsum`` gives for the
whole array, bit for bit. NaN, infinities, huge values and a zero total go to ``math.fsum``.
"""

from __future__ import annotations

import math

import numpy as np

_SMALL = 256        # below this many samples math.fsum is as quick
_CHUNK = 16384      # samples per pass: the work buffers stay in cache (3-4x faster)
_LEVELS = 64        # more than any finite float64 array needs (each peels >= 2 bits)


def exact_sum(x: np.ndarray) -> float:
    """``math.fsum(x)`` of a float64 array (the same float, bit for bit)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    if x.size < _SMALL:
        return math.fsum(x.tolist())
    c = min(x.size, _CHUNK)
    q, r = np.empty(c), np.empty(c)
    levels: list[float] = []
    for i in range(0, x.size, c):
        if not _extract(x[i:i + c], q[:x.size - i], r[:x.size - i], levels):
            return math.fsum(x)
    total = math.fsum(levels)
    return total if total != 0.0 else math.fsum(x)  # the sign of a zero is fsum's business


def _extract(x: np.ndarray, q: np.ndarray, r: np.ndarray, levels: list[float]) -> bool:
    """Append the exact level sums of ``x`` (``q``, ``r``: work buffers of its size) to
    ``levels``; False when ``x`` is not finite or too large for the extraction."""
    k = (x.size - 1).bit_length()                   # n <= 2**k
    amax = float(np.abs(x, out=q).max())
    if not math.isfinite(amax):
        return False
    r[:] = x
    for _ in range(_LEVELS):
        if amax == 0.0:
            return True
        e = math.frexp(amax)[1]                     # amax < 2**e
        if e + k + 1 > 1023:
            return False                            # sigma would overflow
        sigma = math.ldexp(1.0, e + k + 1)          # n * amax < sigma / 2
        np.add(r, sigma, out=q)
        np.subtract(q, sigma, out=q)                # r rounded at ulp(sigma) / 2: exact
        levels.append(float(q.sum()))               # every partial sum is exact
        np.subtract(r, q, out=r)                    # the exact remainder
        amax = float(np.abs(r, out=q).max())
    return False
