"""Random-vibration profiles: PSD breakpoints of a rig-file device and their moments.

A shaker declares each named profile as a device parameter ``psd_<name>`` with breakpoints
``"f1 S1, f2 S2, ..."`` (Hz, g^2/Hz, 2 to 6 points, log-log interpolation between them). The
envelope check and the FMU rig read the same text through :func:`parse_psd`.
"""

from __future__ import annotations

import numpy as np

from .errors import ConfigError

G_N = 9.80665
PSD_PREFIX = "psd_"
MAX_POINTS = 6


def parse_psd(text: str, where: str) -> list[tuple[float, float]]:
    """``"20 0.01, 80 0.04, 2000 0.04"`` -> [(Hz, (m/s^2)^2/Hz)]; one-line ConfigError."""
    pts = []
    for item in str(text).split(","):
        parts = item.split()
        if len(parts) != 2:
            raise ConfigError(f"{where}: expected 'frequency_Hz psd_g2_per_Hz' pairs separated "
                              f"by commas, got {item.strip()!r}")
        try:
            f, s = float(parts[0]), float(parts[1])
        except ValueError:
            raise ConfigError(f"{where}: not a number in {item.strip()!r}") from None
        if not (f > 0 and s > 0):
            raise ConfigError(f"{where}: frequencies and PSD values must be positive")
        pts.append((f, s * G_N ** 2))
    if not 2 <= len(pts) <= MAX_POINTS or any(b[0] <= a[0] for a, b in zip(pts, pts[1:])):
        raise ConfigError(f"{where}: 2 to {MAX_POINTS} breakpoints with increasing frequency")
    return pts


def psd_moments(pts: list[tuple[float, float]], n: int = 4000) -> tuple[float, float, float]:
    """(a_rms, v_rms, x_rms) of the acceleration PSD ``pts`` (SI)."""
    f = np.geomspace(pts[0][0], pts[-1][0], n)
    lf, ls = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    S = np.exp(np.interp(np.log(f), lf, ls))
    w = 2 * np.pi * f
    return (float(np.sqrt(np.trapezoid(S, f))), float(np.sqrt(np.trapezoid(S / w ** 2, f))),
            float(np.sqrt(np.trapezoid(S / w ** 4, f))))


def random_rms(amplitude: float | None, qualifier: str | None,
               pts: list[tuple[float, float]]) -> float:
    """The commanded rms: the ``at`` level (a peak is the 3-sigma clip), or the profile's own."""
    if amplitude is None:
        return psd_moments(pts)[0]
    a = float(amplitude)
    return a / 3.0 if qualifier == "pk" else a / 6.0 if qualifier == "pkpk" else a


__all__ = ["G_N", "PSD_PREFIX", "parse_psd", "psd_moments", "random_rms"]
