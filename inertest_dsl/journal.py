"""The run journal: every run document, as it happens, in an append-only fsynced file.

A :class:`Journal` is a subscriber (see :mod:`inertest_dsl.documents`). At ``RunStart`` it
creates the run folder, so a run has a folder from its first command on, and then appends every
document as one JSON line to ``journal.jsonl``, flushed and fsynced before the executor goes on
(a ``kill -9`` loses at most the document being written, which :func:`read_journal` drops).

Raw samples go to **one HDF5 file per record step**, ``raw/record_0007.h5`` for step 7, written
under a temporary name, fsynced and renamed before the step's ``Reading`` line is journaled.
Why not one SWMR file: SWMR forbids creating groups or datasets once the writer is in SWMR mode,
so every record step's datasets (their channels differ per step) would have to be declared up
front, and a crash still loses whatever the library had not flushed. A renamed file is complete
or absent, needs no special reader, and a resumed run just adds files. ``raw.h5`` at the end is
an index of external links to those files (``h5["record_0007"]`` opens step 7).

Every dataset carries a ``unit`` attribute; each file's root carries the run id, the method hash
and the DUT; only the devices the method binds to roles are kept in the per-sample context.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np
from pydantic import TypeAdapter, ValidationError

from . import __version__
from .documents import Document, Reading, RunStart, RunStop
from .errors import ConfigError

JOURNAL = "journal.jsonl"
PLAN_FILE = "plan.json"  # the plan being run, so a journal alone makes a record
SOURCES_FILE = "sources.json"  # hashes of the method, rig and procedure files at RunStart
RAW_DIR = "raw"
RAW_INDEX = "raw.h5"
_DOC = TypeAdapter(Document)

# units of the per-sample context a rig attaches to a SampleBlock (rig.SampleBlock, SI)
_CONTEXT_UNITS = {"angle": "rad", "rate": "rad/s", "f": "m/s^2", "omega": "rad/s", "T": "K"}
# native DUT output units by the method's ``output`` declaration
OUTPUT_UNITS = {"voltage": "V", "current": "A", "frequency": "Hz", "counts": "1",
                "digital": "1", "charge": "C"}


def raw_name(step: int) -> str:
    """Path of the raw file of record step ``step``, relative to the run folder."""
    return f"{RAW_DIR}/record_{step:04d}.h5"


def context_unit(name: str) -> str:
    """Unit of a context series: ``angle:odg5:0`` -> rad, ``T_dut`` -> K, ``f_x`` -> m/s^2."""
    head = name.split(":", 1)[0].split("_", 1)[0]
    return _CONTEXT_UNITS.get(head, "unknown")


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, bytes):
        return x.decode("utf-8", "backslashreplace")
    return str(x)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _drop_torn_tail(path: Path) -> None:
    """Cut a line torn by a kill off the end of a journal before it is appended to (else the
    next document would be glued to it and the journal damaged in the middle)."""
    with open(path, "rb+") as f:
        size = f.seek(0, os.SEEK_END)
        keep = size
        while keep > 0:
            f.seek(max(0, keep - 4096))
            chunk = f.read(keep - max(0, keep - 4096))
            i = chunk.rfind(b"\n")
            if i >= 0:
                keep = max(0, keep - 4096) + i + 1
                break
            keep = max(0, keep - 4096)
        if keep < size:
            f.truncate(keep)
            f.flush()
            os.fsync(f.fileno())


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary name: the file is whole or absent."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


class Journal:
    """Subscriber that keeps ``journal.jsonl`` and the raw files of a run folder.

    Parameters
    ----------
    folder : path
        The run folder (``OUT/RUN_ID``); created at ``RunStart``. It must not exist yet unless
        ``resume`` is true (then the journal is appended to).
    plan : Plan, optional
        Written to ``plan.json`` at ``RunStart``, so a journal alone can be turned into a record.
    devices : iterable of str, optional
        Devices the method binds to roles; per-sample context of other devices is not kept.
    channel_unit : str
        Unit of the DUT channels (from the method's ``output``), stored on every channel dataset.
    resume : bool
        Append to an existing journal (``inertest resume``) instead of starting a new folder.
    fsync_interval : float
        Seconds between fsyncs; 0 (the default) fsyncs every document and raw file. Every
        document is written through to the OS at once, which is all a killed process needs; the
        fsync guards against a power cut. It costs about 3.5 ms: nothing beside a real rig's
        steps, but half a dry run's time, so dry runs may fsync every 0.5 s instead.
    """

    def __init__(self, folder: str | Path, *, plan: Any = None,
                 devices: Iterable[str] | None = None, channel_unit: str = "V",
                 resume: bool = False, fsync_interval: float = 0.0) -> None:
        self.folder = Path(folder)
        self.plan = plan
        self.devices = None if devices is None else set(devices)
        self.channel_unit = channel_unit
        self.resume, self.fsync_interval = resume, fsync_interval
        self._synced = 0.0
        self.start: RunStart | None = None
        self._f = None
        self.raw_files: list[str] = []

    @classmethod
    def for_plan(cls, folder: str | Path, plan: Any, **kw: Any) -> "Journal":
        """A journal keeping the context of the plan's role devices, channels in its output unit."""
        out = plan.dut_fields.get("output", "voltage")
        out = out[0] if isinstance(out, list) and out else out
        return cls(folder, plan=plan, devices={r.device for r in plan.roles},
                   channel_unit=OUTPUT_UNITS.get(str(out), "unknown"), **kw)

    def __call__(self, doc: Any) -> None:
        if isinstance(doc, RunStart):
            self._open(doc)
        if self._f is None:
            return  # no RunStart seen: nothing to journal into
        if isinstance(doc, Reading) and doc.block is not None:
            self._write_raw(doc)
        line = doc.model_dump()  # python mode: NaN stays NaN (JSON mode would make it null)
        line["journal_utc"] = time.time()
        self._f.write(json.dumps(line, separators=(",", ":"), default=_jsonable) + "\n")
        self._f.flush()
        if self._due() or isinstance(doc, (RunStart, RunStop)):
            os.fsync(self._f.fileno())
            self._synced = time.monotonic()
        self._appeared()
        if isinstance(doc, RunStop):
            self._write_index()
            self.close()

    def _open(self, doc: RunStart) -> None:
        """Open the journal; a new run folder appears whole (plan + RunStart) or not at all."""
        self.start = doc
        if self.resume:
            if not (self.folder / JOURNAL).is_file():
                raise ConfigError(f"{self.folder}: no {JOURNAL} to resume")
            self.raw_files = sorted(f"{RAW_DIR}/{p.name}"
                                    for p in (self.folder / RAW_DIR).glob("record_*.h5"))
            _drop_torn_tail(self.folder / JOURNAL)
            self._f = open(self.folder / JOURNAL, "a", encoding="utf-8")
            return
        if self.folder.exists():
            raise ConfigError(f"{self.folder}: a run folder of that name exists already")
        self.folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.folder.with_name(f".{self.folder.name}.tmp")
        tmp.mkdir()
        if self.plan is not None:
            from .record_build import procedure_files

            write_atomic(tmp / PLAN_FILE, self.plan.model_dump_json().encode("utf-8"))
            sources = {"method": {"path": self.plan.method_file,
                                  "sha256": self.plan.method_sha256},
                       "rig": {"path": self.plan.rig_file, "sha256": self.plan.rig_sha256},
                       "procedure_files": procedure_files(self.plan)}
            write_atomic(tmp / SOURCES_FILE, json.dumps(sources, indent=2).encode("utf-8"))
        self._f = open(tmp / JOURNAL, "a", encoding="utf-8")
        self._pending_rename = tmp

    def _appeared(self) -> None:
        tmp = getattr(self, "_pending_rename", None)
        if tmp is not None:
            os.replace(tmp, self.folder)  # the journal's open handle follows the directory
            _fsync_dir(self.folder.parent)
            self._pending_rename = None

    def _due(self) -> bool:
        return self.fsync_interval <= 0 or time.monotonic() - self._synced >= self.fsync_interval

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    # ------------------------------------------------------------ raw samples
    def _keep(self, name: str) -> bool:
        if self.devices is None or ":" not in name:
            return True
        return name.split(":")[1] in self.devices

    def _write_raw(self, doc: Reading) -> None:
        import h5py

        rel = raw_name(doc.n)
        path = self.folder / rel
        path.parent.mkdir(exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp")
        block, start = doc.block, self.start
        with h5py.File(tmp, "w") as h5:
            h5.attrs.update({"run_id": doc.run_id, "step": doc.n,
                             "call": -1 if doc.call is None else doc.call,
                             "row": json.dumps(doc.row), "interpreter": f"inertest {__version__}"})
            if start is not None:
                h5.attrs.update({"method_file": start.method_file,
                                 "method_sha256": start.method_sha256,
                                 "rig_sha256": start.rig_sha256, "simulated": start.simulated,
                                 "dut": json.dumps(start.dut)})
            d = h5.create_dataset("t", data=np.asarray(block.t, float), compression="gzip")
            d.attrs["unit"] = "s"
            for name, x in block.channels.items():
                d = h5.create_dataset(f"channels/{name}", data=np.asarray(x), compression="gzip")
                d.attrs["unit"] = self.channel_unit
            for name, x in block.context.items():
                if self._keep(name):
                    d = h5.create_dataset(f"context/{name.replace(':', '.')}",
                                          data=np.asarray(x), compression="gzip")
                    d.attrs["unit"] = context_unit(name)
        if self._due():
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        os.replace(tmp, path)  # whole or absent, also for a killed process
        if self._due():
            _fsync_dir(path.parent)
        if rel not in self.raw_files:
            self.raw_files.append(rel)

    def open_raw_stream(self, run_id: str, step: int, call: int | None = None) -> "RawStream | None":
        """A raw file of record step ``step`` written block by block (a long record)."""
        if self._f is None:
            return None
        return RawStream(self, run_id, step, call)

    def _write_index(self) -> None:
        if not self.raw_files:
            return
        write_raw_index(self.folder, self.raw_files)


class RawStream:
    """``raw/record_NNNN.h5`` of one long record, appended block by block (chunked, resizable
    datasets), renamed into place when the record is complete: the same layout and attributes
    as a file written at once, and a crash leaves no partial file under the final name."""

    def __init__(self, journal: Journal, run_id: str, step: int, call: int | None) -> None:
        import h5py

        self.journal, self.step = journal, step
        self.rel = raw_name(step)
        self.path = journal.folder / self.rel
        self.path.parent.mkdir(exist_ok=True)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp")
        self.h5 = h5py.File(self.tmp, "w")
        start = journal.start
        self.h5.attrs.update({"run_id": run_id, "step": step, "call": -1 if call is None else call,
                              "interpreter": f"inertest {__version__}"})
        if start is not None:
            self.h5.attrs.update({"method_file": start.method_file,
                                  "method_sha256": start.method_sha256,
                                  "rig_sha256": start.rig_sha256, "simulated": start.simulated,
                                  "dut": json.dumps(start.dut)})
        self.sets: dict[str, Any] = {}

    def _put(self, name: str, x: np.ndarray, unit: str) -> None:
        d = self.sets.get(name)
        x = np.asarray(x)
        if d is None:
            d = self.h5.create_dataset(name, data=x, maxshape=(None,), chunks=(min(65536, max(len(x), 1)),),
                                       compression="gzip")
            d.attrs["unit"] = unit
            self.sets[name] = d
            return
        k = d.shape[0]
        d.resize((k + len(x),))
        d[k:] = x

    def append(self, block: Any) -> None:
        self._put("t", np.asarray(block.t, float), "s")
        for name, x in block.channels.items():
            self._put(f"channels/{name}", x, self.journal.channel_unit)
        for name, x in block.context.items():
            if self.journal._keep(name):
                self._put(f"context/{name.replace(':', '.')}", x, context_unit(name))

    def finish(self, row: dict) -> None:
        self.h5.attrs["row"] = json.dumps(row)
        self.h5.close()
        with open(self.tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(self.tmp, self.path)
        _fsync_dir(self.path.parent)
        if self.rel not in self.journal.raw_files:
            self.journal.raw_files.append(self.rel)

    def discard(self) -> None:
        try:
            self.h5.close()
        finally:
            self.tmp.unlink(missing_ok=True)


def write_raw_index(folder: Path, raw_files: list[str]) -> None:
    """``raw.h5``: one external link per record step file, written atomically."""
    import h5py

    tmp = folder / f".{RAW_INDEX}.tmp"
    with h5py.File(tmp, "w") as h5:
        h5.attrs["layout"] = "one external link per record step: record_NNNN -> raw/record_NNNN.h5"
        for rel in sorted(set(raw_files)):
            h5[Path(rel).stem] = h5py.ExternalLink(rel, "/")
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, folder / RAW_INDEX)
    _fsync_dir(folder)


# ---------------------------------------------------------------- reading back
@dataclass
class JournalContents:
    """A journal read back: its documents in order and what a crash did to it."""

    folder: Path
    docs: list[Any] = field(default_factory=list)
    utc: list[float] = field(default_factory=list)  # wall-clock time each document was written
    torn: bool = False  # the last line was cut (the process died while writing it)

    def of(self, kind: type) -> list[Any]:
        return [d for d in self.docs if isinstance(d, kind)]

    @property
    def start(self) -> RunStart | None:
        s = self.of(RunStart)
        return s[0] if s else None

    @property
    def stop(self) -> RunStop | None:
        s = self.of(RunStop)
        return s[-1] if s and isinstance(self.docs[-1], RunStop) else None


def read_journal(folder: str | Path) -> JournalContents:
    """Read ``journal.jsonl`` of a run folder; a torn last line (kill -9 mid-write) is dropped.

    Raises
    ------
    ConfigError
        No journal, or a damaged line before the last one (one line naming the line).
    """
    folder = Path(folder)
    path = folder / JOURNAL
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ConfigError(f"{folder}: not a run folder (no readable {JOURNAL}: "
                          f"{e.strerror})") from None
    out = JournalContents(folder)
    lines = data.split(b"\n")
    complete = lines[:-1]  # the part after the last newline is empty or torn
    if lines[-1].strip():
        out.torn = True
    for i, raw in enumerate(complete, start=1):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
            doc = _DOC.validate_python(obj)
        except (ValueError, ValidationError) as e:
            if i == len(complete) and not lines[-1].strip():
                out.torn = True  # a torn line that happened to end in a newline byte
                break
            msg = str(e).splitlines()[0]
            raise ConfigError(f"{path}:{i}: damaged journal line ({msg})") from None
        out.docs.append(doc)
        out.utc.append(float(obj.get("journal_utc", 0.0)))
    return out
