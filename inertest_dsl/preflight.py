"""Checks made before the first command goes to the rig: the output folder and its free disk.

A bad ``--out`` found after hours of running loses the results, so the folder is checked (or
created) and the raw data the plan will record is predicted from its record steps before the
rig is opened.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from . import plan as P
from .errors import ConfigError
from .rigfile import RigFile

BYTES_PER_VALUE = 8  # float64 samples, uncompressed (an upper bound for raw.h5)
RECORD_OVERHEAD = 64 * 1024  # HDF5 groups, attributes, JSON documents per record step
MARGIN = 1.25


def predict_raw_bytes(plan: P.Plan, rigfile: RigFile | None = None) -> int:
    """Bytes of raw data the plan's record steps will write (samples x arrays x 8 bytes).

    Per record step: ``seconds / interval`` samples (the interval of the step, else the sample
    rate of the bound device, else 1 kHz) times the arrays kept per sample: the time, every
    channel of the bound device (or the one selected), the DUT temperature and an angle and a
    rate per positioner axis.
    """
    axes = sum(len(r.chain) for r in plan.roles)
    total = 0
    for s in plan.commands():
        if not isinstance(s, P.Record):
            continue
        binding = plan.role(s.role)
        dev = rigfile.devices.get(binding.device) if rigfile and binding else None
        interval = s.interval
        if interval is None:
            fs = dev.envelope.get("sample_rate") if dev is not None else None
            interval = 1.0 / fs if isinstance(fs, (int, float)) and fs > 0 else 1e-3
        n_samples = s.seconds / max(interval, 1e-9)
        if s.channel or (binding is not None and binding.channel):
            n_chan = 1
        else:
            n_chan = max(len(dev.channels), 1) if dev is not None else 6
        arrays = 1 + n_chan + 1 + 2 * axes
        total += int(n_samples * arrays * BYTES_PER_VALUE) + RECORD_OVERHEAD
    return total


def _human(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n:.1f} TB"


def check_out_dir(out: str | Path, plan: P.Plan, rigfile: RigFile | None = None, *,
                  keep_raw: bool = True) -> Path:
    """Make sure ``out`` can take this run's record: a writable folder with enough free disk.

    Creates the folder (and its parents) if it does not exist.

    Returns
    -------
    Path
        The folder.

    Raises
    ------
    ConfigError
        One line: not a folder, cannot be created, not writable, or too little free disk.
    """
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise ConfigError(f"--out {out}: not a directory")
    if not p.exists():
        try:
            p.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError(f"--out {out}: cannot create the directory "
                              f"({e.strerror or e})") from None
    try:
        with tempfile.NamedTemporaryFile(dir=p, prefix=".inertest-write-test-"):
            pass
    except OSError as e:
        raise ConfigError(f"--out {out}: not writable ({e.strerror or e})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise ConfigError(f"--out {out}: not writable (permission denied)")
    need = int(MARGIN * (predict_raw_bytes(plan, rigfile) if keep_raw else 0)) + 1_000_000
    free = shutil.disk_usage(p).free
    if free < need:
        raise ConfigError(f"--out {out}: {_human(free)} free, the run needs about "
                          f"{_human(need)} (raw data of {sum(isinstance(s, P.Record) for s in plan.commands())} "
                          "record steps)")
    return p
