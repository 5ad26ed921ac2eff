"""The acoustic line set of the accel_single_axis model, replayed in Python.

The model synthesises band noise as VIB_LINES sines (rigs/fmu/common/vib.h ``lines_init``) from
its vibration generator (splitmix64-seeded xoshiro256**, rigs/fmu/common/rng.h, seeded from
``rng_seed ^ 0x5eedc0de1234``): the first line set of a run is the generator's first draws. The
realised lines give the truth of an acoustic rms: k1 p sqrt(sum a_i^2 mu(f_i)^2 / 2).
"""

from __future__ import annotations

import math

import numpy as np

M64 = (1 << 64) - 1
VIB_LINES = 64
VIB_SEED_XOR = 0x5EEDC0DE1234


class Xoshiro:
    """rng.h: splitmix64 seeding, xoshiro256**, uniform in (0, 1)."""

    def __init__(self, seed: int) -> None:
        x = seed & M64
        self.s = []
        for _ in range(4):
            x = (x + 0x9E3779B97F4A7C15) & M64
            z = x
            z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
            self.s.append(z ^ (z >> 31))

    @staticmethod
    def _rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & M64

    def next(self) -> int:
        s = self.s
        result = (self._rotl((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result

    def uniform(self) -> float:
        return ((self.next() >> 11) + 0.5) * (1.0 / 9007199254740992.0)


def vib_rng(rng_seed: int) -> Xoshiro:
    """The model's vibration generator (accel_vibration.c ``vib_init``)."""
    return Xoshiro((rng_seed & 0xFFFFFFFF) ^ VIB_SEED_XOR)


def power_law_lines(r: Xoshiro, f_lo: float, f_hi: float, slope: float,
                    rms: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``lines_init`` with a power law f^slope (no breakpoints): (f, amplitude, phase)."""
    lr = math.log(f_hi / f_lo)
    f, amp, ph = np.zeros(VIB_LINES), np.zeros(VIB_LINES), np.zeros(VIB_LINES)
    for i in range(VIB_LINES):
        u = (i + r.uniform()) / VIB_LINES
        f[i] = f_lo * math.exp(u * lr)
        df = f[i] * lr / VIB_LINES
        amp[i] = math.sqrt(2.0 * (f[i] / f_lo) ** slope * df)
        ph[i] = 2.0 * math.pi * r.uniform()
    tot = float(np.sum(0.5 * amp * amp))
    return f, amp * (rms / math.sqrt(tot)), ph


def band_lines(r: Xoshiro, fc: np.ndarray, S: np.ndarray, ratio: float,
               rms: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``lines_init_bands`` (vib.h): VIB_LINES // n lines per band, linearly stratified across
    [fc/sqrt(ratio), fc sqrt(ratio)], each an equal share of the band's power S (hi - lo)."""
    n, q = len(fc), math.sqrt(ratio)
    m = VIB_LINES // n
    f, amp, ph = np.zeros(n * m), np.zeros(n * m), np.zeros(n * m)
    for b in range(n):
        lo, hi = fc[b] / q, fc[b] * q
        P = S[b] * (hi - lo)
        for j in range(m):
            i = b * m + j
            f[i] = lo + (j + r.uniform()) / m * (hi - lo)
            amp[i] = math.sqrt(2.0 * P / m)
            ph[i] = 2.0 * math.pi * r.uniform()
    tot = float(np.sum(0.5 * amp * amp))
    return f, amp * (rms / math.sqrt(tot)), ph


AC_FRAME_CYCLES = 8.0  # accel_vibration.c: phases re-drawn every 8 periods of f_lo,
AC_FADE = 0.5  # the frame's second half cross-fading into the next


def _splitmix(x: int) -> int:
    z = (x + 0x9E3779B97F4A7C15) & M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return z ^ (z >> 31)


def band_noise(r: Xoshiro, f: np.ndarray, amp: np.ndarray, ph: np.ndarray, f_lo: float,
               t: np.ndarray) -> np.ndarray:
    """The model's acoustic band noise per unit pressure at times ``t`` from the start (after
    the line set, ``r`` draws the frames' salt): frames of 4 / f_lo, each with its own phases
    (frame 0 those of the line set), the last quarter cross-fading into the next (cos, sin)."""
    salt = r.next()
    T = AC_FRAME_CYCLES / f_lo
    nl = len(f)

    def phases(k: int) -> np.ndarray:
        if k == 0:
            return ph
        return np.array([2 * math.pi * (((_splitmix((salt + k * VIB_LINES + i) & M64) >> 11)
                                          + 0.5) / 9007199254740992.0) for i in range(nl)])

    t = np.asarray(t, dtype=float)
    k = np.where(t > 0, np.floor(t / T), 0).astype(int)
    tau = np.where(t > 0, t / T - k, 0.0)
    x = 0.5 * math.pi * np.clip(tau - (1 - AC_FADE), 0.0, None) / AC_FADE
    out = np.zeros(len(t))
    for kk in map(int, np.unique(k)):
        sel = k == kk
        th = 2 * math.pi * np.outer(t[sel], f)
        fade = tau[sel] >= 1 - AC_FADE
        nxt = np.where(fade, np.sin(x[sel]) * (np.sin(th + phases(kk + 1)) @ amp), 0.0)
        out[sel] = np.where(fade, np.cos(x[sel]), 1.0) * (np.sin(th + phases(kk)) @ amp) + nxt
    return out


def line_mu_rms(f: np.ndarray, amp: np.ndarray, f0: float, xi: float) -> float:
    """sqrt(sum a_i^2 mu(f_i)^2 / sum a_i^2): the band rms of mu over the realised lines."""
    z = f / f0
    mu2 = 1.0 / ((1 - z * z) ** 2 + 4 * xi * xi * z * z)
    return float(math.sqrt(np.sum(amp * amp * mu2) / np.sum(amp * amp)))


__all__ = ["Xoshiro", "band_lines", "band_noise", "line_mu_rms", "power_law_lines", "vib_rng"]
