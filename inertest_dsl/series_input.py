"""The time series a ``series`` estimator reads in ``inertest estimate``: a CSV column or one
record of a run's ``raw.h5``.

* CSV: one row per sample; the columns are the channels (``name [unit]``, converted to SI; a
  column without a unit stays in the channel's unit) and an optional ``t [s]``; without ``t``
  the estimator needs ``--set sample_rate=...``.
* ``raw.h5`` (or one ``raw/record_NNNN.h5``): ``--record N`` picks the record step (optional
  when the run has one), ``--channel NAME`` the channel (optional when the record has one).

Every problem is a one-line :class:`ConfigError` naming the file, record or channel.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .errors import ConfigError
from .estimates import Series

HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


def read_series(path: str, *, record: int | None = None, channel: str | None = None) -> Series:
    """The Series of ``path`` (CSV or HDF5), restricted to ``channel`` when given."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{path}: not a regular file" if p.exists() else f"{path}: no such file")
    try:
        with open(p, "rb") as f:
            head = f.read(8)
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    if head == HDF5_MAGIC:
        return _from_h5(path, record, channel)
    if record is not None:
        raise ConfigError(f"{path}: --record selects a record of a run's raw.h5; this is not an "
                          "HDF5 file")
    return _from_csv(path, channel)


def _from_csv(path: str, channel: str | None) -> Series:
    from .tables import parse_header, read_raw, table_rows

    raw = read_raw(path)
    cols = parse_header(raw)
    names = [n for n, _ in cols]
    dims: dict[str, Any] = {n: "any" for n in names}
    rows, _ = table_rows(raw, dims)
    if not rows:
        raise ConfigError(f"{path}: no samples below the header")
    chans = [n for n in names if n != "t"]
    if channel is not None:
        if channel not in chans:
            raise ConfigError(f"{path}: no column '{channel}' (columns: {', '.join(names)})")
        chans = [channel]
    if not chans:
        raise ConfigError(f"{path}: no sample column besides t")
    data: dict[str, np.ndarray] = {}
    for n in chans + (["t"] if "t" in names else []):
        vals = []
        for (line, _), r in zip(raw.records, rows):
            v = r.get(n)
            if not isinstance(v, (int, float)):
                raise ConfigError(f"{path}:{line}: column '{n}' has no number")
            vals.append(float(v))
        data[n] = np.asarray(vals)
    t = data.pop("t", None)
    unit = dict(cols)[chans[0]] if len(chans) == 1 else ""
    if t is None:
        t = np.full(len(rows), np.nan)  # no time stamps: the estimator needs sample_rate
    return Series(t=t, channels=data, unit=unit or "V", source=path)


def _from_h5(path: str, record: int | None, channel: str | None) -> Series:
    import h5py

    try:
        h5 = h5py.File(path, "r")
    except OSError as e:
        raise ConfigError(f"{path}: not a readable HDF5 file ({e})") from None
    with h5:
        if "t" in h5 and "channels" in h5:  # one record file
            grp, where = h5, path
        else:
            recs = sorted(k for k in h5.keys() if k.startswith("record_"))
            if not recs:
                raise ConfigError(f"{path}: no records (not a run's raw.h5)")
            if record is None:
                if len(recs) > 1:
                    raise ConfigError(f"{path}: {len(recs)} records; choose one with --record N "
                                      f"(records: {_numbers(recs)})")
                key = recs[0]
            else:
                key = f"record_{record:04d}"
                if key not in h5:
                    raise ConfigError(f"{path}: no record {record} (records: {_numbers(recs)})")
            try:
                grp = h5[key]
            except KeyError:
                raise ConfigError(f"{path}: record {key} links to a missing file "
                                  f"(raw/{key}.h5)") from None
            where = f"{path} record {int(key.split('_')[1])}"
        if "channels" not in grp or "t" not in grp:
            raise ConfigError(f"{where}: no samples (t and channels/ missing)")
        names = list(grp["channels"].keys())
        if channel is not None:
            if channel not in names:
                raise ConfigError(f"{where}: no channel '{channel}' (channels: "
                                  f"{', '.join(names)})")
            names = [channel]
        chans = {n: np.asarray(grp["channels"][n][()], dtype=float) for n in names}
        t = np.asarray(grp["t"][()], dtype=float)
        unit = str(grp["channels"][names[0]].attrs.get("unit", "V")) if names else "V"
        ctx = {}
        if "context" in grp and "T_dut" in grp["context"]:
            ctx["T_dut"] = np.asarray(grp["context"]["T_dut"][()], dtype=float)
    return Series(t=t, channels=chans, unit=unit, source=where, context=ctx)


def _numbers(keys: list[str]) -> str:
    nums = [str(int(k.split("_")[1])) for k in keys]
    return ", ".join(nums[:12]) + (" ..." if len(nums) > 12 else "")
