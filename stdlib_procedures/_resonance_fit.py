"""Local second-order fit of a transmissibility peak (``vib.accel_resonance_search``).

The peak finder places a resonance from the dB curve; its f_r and Q then come from a weighted
least-squares fit of the complex windows around it, so that their uncertainty is the data's:

    H(f) = B(x) / (1 - z^2 + 2 j xi z),   z = f / f0,  x = (f - f_p) / f_p,
    B(x) = c0 + c1 x + ... + c_d x^d

with complex c_k: the gain, the delay's phase and the tail of a neighbouring (fixture)
resonance. The background is cubic by default: a quadratic one left f_r biased by -1e-4
relative (half its u) next to a fixture at twice f_r, growing as the fitted span (~xi) cubed.
The resonance is the amplitude peak f_r = f0 sqrt(1 - 2 xi^2); Q = f_r / (f2 - f1) from the
half-power points of the fitted model (the peak finder's definition, exact for the model).

Two sweep effects are modelled, so that one sweep direction alone is unbiased:

- a tracking-filter window on a log sweep averages H over the frequencies the sweep passes in
  it (log span kappa = ln(f_end / f_start)); near a sharp peak that average broadens it (Q low
  by about 2 % at Q = 10, 2 oct/min, 0.5 s windows). The model is averaged the same way over
  the window, from its mean frequency and kappa;
- the response to a chirp lags the stationary one: for a drive phase phi(t) with rate
  omega_dot, the demodulated response is H(omega) - (j/2) omega_dot H''(omega) to first order
  in omega_dot (Taylor expansion of phi(t - tau) in the convolution). On a log sweep
  omega_dot = k omega with k = d ln f / dt; the term shifts the peak by about
  +-k / (2 pi xi f0) f0 up and down (1e-4 relative at 2 oct/min, Q = 10).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

MIN_POINTS = 10
DEGREE = 3  # the background polynomial (cubic)
SPAN = 1.5  # half-power bandwidths fitted on each side of the peak
MAX_REL_SPAN = 0.5  # ... but never beyond +-50 % of its frequency (a peak of Q < 3)


@dataclass(frozen=True)
class PeakFit:
    """(f0, xi) of one sweep's local fit, their covariance and the fit's chi-square; the
    stationary model's peak |H| in dB (``gain_db``, of H's own units) and its u."""

    f0: float
    xi: float
    cov: np.ndarray
    chi2: float
    dof: int
    gain_db: float = float("nan")
    u_gain_db: float = 0.0
    cov_gain: tuple[float, float] = (0.0, 0.0)  # covariance of gain_db with (f0, xi)


def peak_freq(f0: float, xi: float) -> float:
    """Amplitude peak of the second-order model (0 when xi >= 1/sqrt(2): no peak)."""
    return f0 * math.sqrt(max(1.0 - 2.0 * xi * xi, 0.0))


def peak_freq_grad(f0: float, xi: float) -> np.ndarray:
    """d f_r / d(f0, xi) of :func:`peak_freq` (xi < 1/sqrt(2))."""
    r = math.sqrt(1.0 - 2.0 * xi * xi)
    return np.array([r, -2.0 * f0 * xi / r])


def half_power_q(f0: float, xi: float) -> float:
    """f_r / (f2 - f1) with f1, f2 where |H|^2 is half its peak."""
    a, b = 1.0 - 2.0 * xi * xi, 2.0 * xi * math.sqrt(max(1.0 - xi * xi, 0.0))
    z1, z2 = math.sqrt(max(a - b, 0.0)), math.sqrt(max(a + b, 0.0))
    return math.sqrt(max(a, 0.0)) / (z2 - z1) if z2 > z1 else float("nan")


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_GL_X, _GL_W = (_GL_X + 1) / 2, _GL_W / 2


def window_freqs(f_mean: np.ndarray, kappa: float) -> np.ndarray:
    """Gauss-Legendre nodes (in time) of windows of mean frequency ``f_mean`` on a log sweep of
    log span ``kappa`` per window: rows = windows, columns = nodes."""
    if abs(kappa) < 1e-12:
        return f_mean[:, None] * np.ones(len(_GL_X))
    fa = f_mean * kappa / math.expm1(kappa)
    return fa[:, None] * np.exp(kappa * _GL_X)[None, :]


def _model(p: np.ndarray, fw: np.ndarray, fp: float, krate: float) -> np.ndarray:
    f0, xi = p[0], p[1]
    c = p[2::2] + 1j * p[3::2]
    z, x = fw / f0, (fw - fp) / fp
    B = np.polynomial.polynomial.polyval(x, c)
    D = 1 - z * z + 2j * xi * z
    H = B / D
    if krate:
        # H'' in omega of B/D: dz/dw = 1/w0, dx/dw = 1/(2 pi fp)
        w0, a = 2 * math.pi * f0, 1 / (2 * math.pi * fp)
        dc = np.polynomial.polynomial.polyder(c)
        B1 = np.polynomial.polynomial.polyval(x, dc) * a
        B2 = np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(dc)) * a * a \
            if len(c) > 2 else 0.0
        D1 = (-2 * z + 2j * xi) / w0
        G1 = -D1 / (D * D)
        G2 = 2 * D1 * D1 / D ** 3 + 2 / (w0 * w0 * D * D)
        H2 = B2 / D + 2 * B1 * G1 + B * G2
        H = H - 0.5j * (krate * 2 * math.pi * fw) * H2
    return H @ _GL_W


def _res(p, f, H, s, fp, krate):
    r = (H - _model(p, f, fp, krate)) / s
    return np.concatenate([r.real, r.imag])


def fit_peak(f: np.ndarray, H: np.ndarray, s: np.ndarray, fp: float, q: float,
             kappa: float = 0.0, krate: float = 0.0, degree: int = DEGREE,
             span: float = SPAN) -> PeakFit | None:
    """Fit the windows within +-``span`` half-power bandwidths, at most +-MAX_REL_SPAN ``fp``
    (at least MIN_POINTS nearest), of the peak at ``fp`` with the peak finder's ``q``.

    ``kappa``: the log span of a window (0: a dwell); ``krate``: the sweep's d ln f / dt [1/s]
    (0: a dwell); ``degree``: of the background polynomial. None when the fit does not
    converge to a peak."""
    bw = fp / q if q > 0 and math.isfinite(q) else 0.1 * fp
    # across a broad peak the background polynomial and the resonance trade off (Q = 1.3:
    # f_r 4 u low, Q 3 u high over +-1.5 bandwidths, i.e. the whole band): the span is capped
    sel = np.abs(f - fp) <= min(span * bw, MAX_REL_SPAN * fp)
    npar = 4 + 2 * degree
    need = max(MIN_POINTS, npar // 2 + 2)
    if sel.sum() < need:
        sel = np.zeros(len(f), bool)
        sel[np.argsort(np.abs(f - fp))[:need]] = True
    f, H, s = f[sel], H[sel], s[sel]
    xi0 = min(0.5 / q if q > 0 and math.isfinite(q) else 0.1, 0.6)
    f00 = fp / math.sqrt(max(1 - 2 * xi0 * xi0, 0.1))
    z = f / f00
    c0 = np.median(H * (1 - z * z + 2j * xi0 * z))
    p0 = np.array([f00, xi0, c0.real, c0.imag] + [0.0] * (2 * degree))
    scale = np.array([f00, xi0] + [abs(c0)] * (2 + 2 * degree))
    sol = least_squares(_res, p0, args=(window_freqs(f, kappa), H, s, fp, krate), x_scale=scale,
                        method="lm",
                        xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=4000)
    f0, xi = float(sol.x[0]), float(sol.x[1])
    if not sol.success or not (f0 > 0 and 0 < xi < 1 / math.sqrt(2)):
        return None
    J = sol.jac
    try:
        cov_all = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        return None
    chi2, dof = float(np.sum(sol.fun ** 2)), 2 * len(f) - len(p0)
    # the scale comes from the residuals (Birge ratio, dof of the fit): the windows' sigma
    # are the sweep's noise floor or a window's own batch means, shapes rather than levels
    if dof >= 3 and chi2 > 0:
        cov_all = cov_all * chi2 / dof
    g, grad = _peak_gain(sol.x, fp)
    ug = float(math.sqrt(max(grad @ cov_all @ grad, 0.0))) if math.isfinite(g) else 0.0
    cg = cov_all[:2] @ grad if math.isfinite(g) else np.zeros(2)
    return PeakFit(f0, xi, cov_all[:2, :2], chi2, dof, g, ug, (float(cg[0]), float(cg[1])))


def _stationary_db(p: np.ndarray, f: float, fp: float) -> float:
    return float(20 * math.log10(abs(_model(p, np.full((1, len(_GL_W)), f), fp, 0.0)[0])))


def _peak_gain(p: np.ndarray, fp: float) -> tuple[float, np.ndarray]:
    """Peak of the fitted stationary |H| in dB (the background tilts it off f_r slightly) and
    its gradient in the fit parameters: at the maximum the derivative in the frequency
    vanishes, so the sensitivity is the partial one at the peak frequency (envelope theorem)."""
    fr = peak_freq(p[0], p[1])
    if not fr > 0:
        return float("nan"), np.zeros(len(p))
    bw = fr / max(half_power_q(p[0], p[1]), 1.0)
    opt = minimize_scalar(lambda x: -_stationary_db(p, x, fp), bounds=(fr - bw, fr + bw),
                          method="bounded", options={"xatol": 1e-9 * fr})
    fpk = float(opt.x)
    g = _stationary_db(p, fpk, fp)
    grad = np.empty(len(p))
    for i in range(len(p)):
        h = 1e-6 * max(abs(p[i]), 1e-6 * abs(p[2]) if i >= 2 else 1e-9)
        q1, q2 = p.copy(), p.copy()
        q1[i] += h
        q2[i] -= h
        grad[i] = (_stationary_db(q1, fpk, fp) - _stationary_db(q2, fpk, fp)) / (2 * h)
    return g, grad


__all__ = ["PeakFit", "fit_peak", "half_power_q", "peak_freq", "peak_freq_grad",
           "window_freqs"]
