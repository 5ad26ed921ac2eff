"""Rows of the single-axis rate-gyro procedures: input rate on the IA, table rate, mounting sense.

The gyro's input axis is body x. Each row is one dwell (``u``, ``u_u``) tagged ``rate`` (the
commanded table rate, signed, rad/s) and optionally ``mounting`` (``up``/``down``: IA along or
against the vertical table axis). The input rate is the measured mean ``omega_x`` (Earth rate
included) when every row has it; otherwise ``±(rate + Omega_E sin(latitude))`` (whole
revolutions on a vertical table).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import ProcedureError

from ._rows import OMEGA_E, check_rows, col, has, readings


@dataclass
class RateRows:
    rows: list
    w_in: np.ndarray        # rad/s, input rate about the IA (Earth rate included)
    w_table: np.ndarray     # rad/s, table rate relative to Earth, about the IA
    sense: np.ndarray       # +1 IA up, -1 IA down
    y: np.ndarray           # channel means
    u: np.ndarray | None    # their standard uncertainties
    T: float | None         # mean DUT temperature, K

    @property
    def earth(self) -> np.ndarray:
        """Earth-rate component on the IA per row (rad/s)."""
        return self.w_in - self.w_table


def _sense(rows: Sequence[Mapping[str, Any]], proc: str) -> np.ndarray:
    out = []
    for i, r in enumerate(rows):
        m = str(r.get("mounting", "up")).strip().lower()
        if m not in ("up", "down"):
            raise ProcedureError(f"{proc}: reading {i + 1} has mounting {r.get('mounting')!r}; "
                                 "expected 'up' or 'down' (IA along / against the table axis)")
        out.append(1.0 if m == "up" else -1.0)
    return np.array(out)


def rate_rows(rows: Sequence[Mapping[str, Any]], proc: str, latitude: float | None,
              min_rows: int = 2, channel: str = "u") -> RateRows:
    rows = check_rows(rows, proc, min_rows)
    sense = _sense(rows, proc)
    if not has(rows, "rate") and not has(rows, "omega_x"):
        raise ProcedureError(f"{proc} needs the tag 'rate' (table rate, rad/s) or the column "
                             "'omega_x' in every reading")
    if has(rows, "omega_x"):
        w_in = col(rows, "omega_x", proc)
    else:
        if latitude is None:
            raise ProcedureError(f"{proc} needs the parameter 'latitude' (rad) for the Earth rate "
                                 "when the readings have no 'omega_x' column")
        w_in = sense * (col(rows, "rate", proc) + OMEGA_E * np.sin(latitude))
    if has(rows, "rate"):
        w_table = sense * col(rows, "rate", proc)
    elif latitude is not None:
        w_table = w_in - sense * OMEGA_E * np.sin(latitude)
    else:
        w_table = w_in.copy()
    y, u = readings(rows, channel, proc)
    T = float(np.mean(col(rows, "T_dut", proc))) if has(rows, "T_dut") else None
    return RateRows(rows, w_in, w_table, sense, y, u, T)


def nominal_rates(rows: Sequence[Mapping[str, Any]], proc: str,
                  latitude: float | None) -> np.ndarray:
    """Input rates of the nominal plan rows (tags and nominal kinematics; design matrices)."""
    rows = check_rows(rows, proc, 1)
    if has(rows, "omega_x"):
        return col(rows, "omega_x", proc)
    lat = 0.0 if latitude is None else latitude
    return _sense(rows, proc) * (col(rows, "rate", proc) + OMEGA_E * np.sin(lat))
