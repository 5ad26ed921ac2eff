"""Allan variance of a uniformly sampled record (``stats.allan_variance``).

Both cluster estimators work on the integrated output Θ_k = τ0 Σ_{i<=k} y_i (Θ_0 = 0):

* overlapping: σ² = Σ_{k=0}^{N-2M} (Θ_{k+2M} - 2Θ_{k+M} + Θ_k)² / (2 τ² (N - 2M + 1)), O(N)
  per τ with one reused buffer;
* non-overlapping (the textbook's cluster formula, normalisation 2(n_c - 1) over the n_c - 1
  differences of successive cluster means): the same second difference taken every M samples,
  O(N / M) per τ.

τ grids: ``log10`` (10 per decade, the default), ``octave`` (M = 1, 2, 4, ...), ``decade``
(1, 2, 4, 10, 20, 40, ...) and ``all`` (every M). All-τ overlapping is not computed τ by τ
(that would be O(N²)): the sum of squared second differences is expanded into prefix sums of
Θ² and lagged products of Θ; the full-range products come from one FFT autocorrelation and the
partial ones (lags M over the first or last M samples) from a dyadic block decomposition, each
level one batched FFT, O(N log² N) in all. The expansion cancels large terms, so the record
is centred first; its relative accuracy (about 1e-9 at 1e6 samples) is checked in the tests
against the direct sums.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import fft as sfft

from inertest_dsl.errors import ProcedureError

GRIDS = ("log10", "octave", "decade", "all")
ESTIMATORS = ("overlapping", "nonoverlapping")
MIN_CLUSTERS = 9  # fewer: low_confidence, excluded from fits


@dataclass(frozen=True)
class AllanTable:
    """The ``stats.allan_variance`` table (one entry per τ) and how it was computed."""

    tau: np.ndarray          # s
    avar: np.ndarray         # unit^2
    m: np.ndarray            # cluster size M (samples)
    n_clusters: np.ndarray   # floor(N / M)
    n_terms: np.ndarray      # second differences summed
    estimator: str
    tau0: float
    n_samples: int

    @property
    def adev(self) -> np.ndarray:
        return np.sqrt(self.avar)

    @property
    def u_rel_adev(self) -> np.ndarray:
        """Relative standard uncertainty of σ_A: 1/sqrt(2 (n_c - 1)) (conservative for overlap)."""
        return 1.0 / np.sqrt(2.0 * np.maximum(self.n_clusters - 1, 1))

    @property
    def low_confidence(self) -> np.ndarray:
        return self.n_clusters < MIN_CLUSTERS

    def rows(self) -> list[dict[str, Any]]:
        return [{"tau_s": float(t), "avar": float(a), "adev": float(np.sqrt(a)), "m": int(m),
                 "n_clusters": int(c), "u_rel_adev": float(u), "low_confidence": bool(lc)}
                for t, a, m, c, u, lc in zip(self.tau, self.avar, self.m, self.n_clusters,
                                             self.u_rel_adev, self.low_confidence)]


def cluster_sizes(n: int, grid: str = "log10", m_max: int | None = None) -> np.ndarray:
    """Cluster sizes M of a τ grid for a record of ``n`` samples (M <= m_max, 2M <= n).

    ``m_max`` defaults to floor(n / 9) for ``log10`` (the default grid of the procedures) and
    to floor(n / 2), every computable τ, for the other grids.
    """
    if grid not in GRIDS:
        raise ProcedureError(f"stats.allan_variance: unknown grid {grid!r} (one of "
                             f"{', '.join(GRIDS)})")
    top = n // 2
    if m_max is None:
        m_max = max(n // MIN_CLUSTERS, 1) if grid == "log10" else top
    m_max = min(int(m_max), top)
    if m_max < 1:
        return np.zeros(0, dtype=np.int64)
    if grid == "octave":
        ms = 2 ** np.arange(int(np.floor(np.log2(m_max))) + 1)
    elif grid == "decade":
        k = int(np.floor(np.log10(m_max))) + 1
        ms = (np.array([1, 2, 4])[None, :] * 10 ** np.arange(k)[:, None]).ravel()
    elif grid == "all":
        ms = np.arange(1, m_max + 1)
    else:
        ms = np.unique(np.round(np.logspace(0, np.log10(m_max), max(int(10 * np.log10(m_max)) + 1,
                                                                       1))).astype(np.int64))
    ms = np.asarray(ms, dtype=np.int64)
    return ms[(ms >= 1) & (ms <= m_max)]


def integrated(y: Any, tau0: float) -> np.ndarray:
    """Θ_0 = 0, Θ_k = τ0 Σ_{i<=k} (y_i - mean y): the centred integrated output (N + 1 values)."""
    ya = np.asarray(y, dtype=float).ravel()
    if ya.size < 2:
        raise ProcedureError(f"stats.allan_variance needs at least 2 samples; got {ya.size}")
    if not np.all(np.isfinite(ya)):
        raise ProcedureError("stats.allan_variance: the record holds NaN or infinite samples; "
                             "split it into contiguous finite segments")
    if not (np.isfinite(tau0) and tau0 > 0):
        raise ProcedureError(f"stats.allan_variance: sample interval must be positive; got {tau0}")
    th = np.empty(ya.size + 1)
    th[0] = 0.0
    np.cumsum(ya - ya.mean(), out=th[1:])
    th[1:] *= tau0
    return th


def allan_variance(y: Any, tau0: float, *, estimator: str = "overlapping", grid: str = "log10",
                   m: Any = None, m_max: int | None = None) -> AllanTable:
    """Allan variance of ``y`` sampled every ``tau0`` s, on a τ grid or at cluster sizes ``m``.

    Raises
    ------
    ProcedureError
        Fewer than 2 samples, non-finite samples, an unknown estimator or grid.
    """
    if estimator not in ESTIMATORS:
        raise ProcedureError(f"stats.allan_variance: unknown estimator {estimator!r} (one of "
                             f"{', '.join(ESTIMATORS)})")
    th = integrated(y, tau0)
    n = th.size - 1
    if m is None:
        ms = cluster_sizes(n, grid, m_max)
    else:
        ms = np.unique(np.asarray(m, dtype=np.int64).ravel())
        ms = ms[(ms >= 1) & (2 * ms <= n)]
    if ms.size == 0:
        raise ProcedureError(f"stats.allan_variance: a record of {n} samples has no cluster size "
                             "M with N >= 2M")
    if estimator == "overlapping":
        if grid == "all" and m is None and ms.size > 64:
            sums = second_difference_sums_all(th, int(ms[-1]))[ms - 1]
        else:
            sums = _second_difference_sums(th, ms)
        terms = n - 2 * ms + 1
    else:
        sums, terms = _nonoverlapping_sums(th, ms)
    tau = ms * tau0
    avar = sums / (2.0 * tau**2 * terms)
    return AllanTable(tau=tau, avar=avar, m=ms, n_clusters=n // ms, n_terms=terms,
                      estimator=estimator, tau0=float(tau0), n_samples=n)


def _second_difference_sums(th: np.ndarray, ms: np.ndarray) -> np.ndarray:
    """Σ_k (Θ_{k+2M} - 2Θ_{k+M} + Θ_k)² for each M, one buffer reused for every τ."""
    n1 = th.size
    buf = np.empty(max(n1 - 2 * int(ms[0]), 1))
    out = np.empty(ms.size)
    for i, M in enumerate(ms):
        M = int(M)
        k = n1 - 2 * M
        b = buf[:k]
        np.subtract(th[2 * M:], th[M:n1 - M], out=b)
        b -= th[M:n1 - M]
        b += th[:k]
        out[i] = np.einsum("i,i->", b, b)  # not BLAS dot: its threads stall on a busy machine
    return out


def _nonoverlapping_sums(th: np.ndarray, ms: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Σ over the n_c - 1 successive cluster-mean differences, times τ² (Θ every M samples)."""
    n = th.size - 1
    sums, terms = np.empty(ms.size), np.empty(ms.size, dtype=np.int64)
    for i, M in enumerate(ms):
        M = int(M)
        nc = n // M
        g = th[: nc * M + 1: M]           # Θ at cluster boundaries, nc + 1 values
        d = g[2:] - 2 * g[1:-1] + g[:-2]  # nc - 1 differences of cluster sums
        sums[i] = np.einsum("i,i->", d, d)
        terms[i] = nc - 1
    return sums, terms


# ------------------------------------------------------------------ all-τ, O(N log² N)

def _autocorr(x: np.ndarray) -> np.ndarray:
    """A(L) = Σ_k x_k x_{k+L}, L = 0..len(x)-1, by one zero-padded FFT."""
    n = x.size
    size = sfft.next_fast_len(2 * n, real=True)
    f = sfft.rfft(x, size)
    return sfft.irfft(f * np.conj(f), size)[:n]


def _head_products(x: np.ndarray, m_max: int) -> np.ndarray:
    """H(M) = Σ_{j<M} x_j x_{j+M} for M = 1..m_max (x padded with zeros past its end).

    [0, M) is split along the binary digits of M into dyadic blocks [p, p + B) with B = 2^l;
    at each level one batched FFT correlates every block with the stretch of x its lags read.
    """
    xp = np.zeros(4 * m_max + 8)
    xp[:min(x.size, xp.size)] = x[:xp.size]
    H = np.zeros(m_max + 1)
    M = np.arange(m_max + 1)
    level = 0
    while (1 << level) <= m_max:
        B = 1 << level
        users = M[(M >> level) & 1 == 1]                  # lags with bit `level` set
        if users.size:
            p = (users >> (level + 1)) << (level + 1)     # block start per lag
            starts = np.arange(0, int(p[-1]) + 1, 2 * B)
            # correlate x[p:p+B] with z = x[2p+B : 2p+3B-1]; lag M reads z[i + M - p - B]
            idx_x = starts[:, None] + np.arange(B)[None, :]
            idx_z = (2 * starts + B)[:, None] + np.arange(2 * B)[None, :]
            X, Z = xp[idx_x], xp[idx_z]
            if B <= 16:
                C = np.einsum("ri,rdi->rd", X, np.lib.stride_tricks.sliding_window_view(
                    Z, B, axis=1)[:, :B, :])
            else:
                size = 4 * B
                C = sfft.irfft(np.conj(sfft.rfft(X, size, axis=1)) *
                               sfft.rfft(Z, size, axis=1), size, axis=1)[:, :B]
            row = p // (2 * B)
            H[users] += C[row, users - p - B]
        level += 1
    return H[1:]


def second_difference_sums_all(th: np.ndarray, m_max: int) -> np.ndarray:
    """Σ_k (Θ_{k+2M} - 2Θ_{k+M} + Θ_k)² for every M = 1..m_max (2 m_max <= N) in O(N log² N).

    With n = N + 1 - 2M terms: P_a = Σ_{k=aM}^{aM+n-1} Θ_k² (prefix sums), C3 = A(2M),
    C1 = A(M) - H(M) and C2 = A(M) - T(M), where A is the autocorrelation of Θ, H the head
    products and T the tail products (head products of the reversed Θ); then
    S = P_2 + 4 P_1 + P_0 - 4 C1 - 4 C2 + 2 C3.
    """
    N = th.size - 1
    M = np.arange(1, m_max + 1)
    n = N + 1 - 2 * M
    sq = np.concatenate([[0.0], np.cumsum(th * th)])
    P0 = sq[n]
    P1 = sq[M + n] - sq[M]
    P2 = sq[2 * M + n] - sq[2 * M]
    A = _autocorr(th)
    H = _head_products(th, m_max)
    T = _head_products(th[::-1], m_max)
    S = P2 + 4 * P1 + P0 - 4 * (A[M] - H) - 4 * (A[M] - T) + 2 * A[2 * M]
    return np.maximum(S, 0.0)
