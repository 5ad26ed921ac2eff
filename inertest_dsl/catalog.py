"""The catalog of runs and results: SQLite by default, any SQLAlchemy URL (PostgreSQL) alike.

One row per run (identity, DUT, method, status, outcome, dates), one per estimated parameter
(SI value, u, U, unit) and one per criterion. The schema is created by the tool on first use;
adding a run folder again replaces its rows, so indexing is idempotent. The catalog is an index:
the run folders stay the record.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, Iterable

from .errors import ConfigError

CATALOG_FILE = "catalog.sqlite"
SCHEMA_VERSION = 1


def catalog_url(spec: str | Path | None, out: str | Path = "runs") -> str:
    """A database URL: ``spec`` when it is one, a SQLite file for a path, else ``out/catalog.sqlite``."""
    if spec is None:
        spec = Path(out) / CATALOG_FILE
    text = str(spec)
    if "://" in text:
        return text
    return f"sqlite:///{Path(text).resolve()}"


def _tables():
    from sqlalchemy import (Boolean, Column, Float, ForeignKey, Integer, MetaData, String, Table,
                            Text)

    md = MetaData()
    runs = Table(
        "runs", md,
        Column("run_id", String(64), primary_key=True),
        Column("folder", Text, nullable=False),
        Column("serial", String(200), index=True),
        Column("dut_model", String(200)),
        Column("dut_kind", String(100)),
        Column("method_id", String(200)),
        Column("method_title", Text),
        Column("method_version", String(100)),
        Column("method_sha256", String(64)),
        Column("rig_sha256", String(64)),
        Column("simulated", Boolean),
        Column("status", String(32)),
        Column("outcome", String(32)),
        Column("start_utc", Float, index=True),  # POSIX seconds
        Column("end_utc", Float),
        Column("operator", String(200)),
        Column("added_utc", Float),
    )
    results = Table(
        "results", md,
        Column("id", Integer, primary_key=True, autoincrement=True),
        Column("run_id", String(64), ForeignKey("runs.run_id", ondelete="CASCADE"), index=True),
        Column("target", String(200)),
        Column("index_label", String(200)),
        Column("procedure", String(200)),
        Column("parameter", String(200), index=True),
        Column("value", Float),
        Column("u", Float),
        Column("unit", String(100)),
        Column("flags", Text),
    )
    criteria = Table(
        "criteria", md,
        Column("id", Integer, primary_key=True, autoincrement=True),
        Column("run_id", String(64), ForeignKey("runs.run_id", ondelete="CASCADE"), index=True),
        Column("text", Text),
        Column("parameter", String(200)),
        Column("value", Float),
        Column("u", Float),
        Column("outcome", String(32)),
    )
    meta = Table("catalog_meta", md, Column("key", String(64), primary_key=True),
                 Column("value", Text))
    return md, runs, results, criteria, meta


@dataclass(frozen=True)
class ResultRow:
    """One estimated parameter of one run, as the catalog holds it (SI)."""

    run_id: str
    start_utc: float
    status: str
    outcome: str
    target: str
    index_label: str
    procedure: str
    parameter: str
    value: float | None
    u: float | None
    unit: str

    @property
    def key(self) -> str:
        """``target.parameter`` (with the index: ``cal[25 degC].bias_x``)."""
        t = f"{self.target}[{self.index_label}]" if self.index_label else self.target
        return f"{t}.{self.parameter}"

    @property
    def date(self) -> str:
        return datetime.fromtimestamp(self.start_utc).astimezone().strftime("%Y-%m-%d %H:%M:%S")


def _posix(iso: str | None) -> float | None:
    if not iso:
        return None
    try:
        return datetime.fromisoformat(iso).timestamp()
    except ValueError:
        return None


class Catalog:
    """A catalog database (created on first use).

    Parameters
    ----------
    url : str
        SQLAlchemy URL (``sqlite:///runs/catalog.sqlite``, ``postgresql+psycopg://...``).
    """

    def __init__(self, url: str) -> None:
        from sqlalchemy import create_engine
        from sqlalchemy.exc import ArgumentError, NoSuchModuleError, OperationalError

        self.url = url
        if url.startswith("postgresql://"):
            url = "postgresql+psycopg://" + url[len("postgresql://"):]
        try:
            if url.startswith("sqlite:///"):
                Path(url[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)
            self.engine = create_engine(url, future=True)
            self.md, self.runs, self.results, self.criteria, self.meta = _tables()
            self.md.create_all(self.engine)
        except (ArgumentError, NoSuchModuleError) as e:
            raise ConfigError(f"catalog {self.url}: not a database URL I can open "
                              f"({str(e).splitlines()[0]})") from None
        except (OperationalError, OSError) as e:
            raise ConfigError(f"catalog {self._safe()}: cannot open it "
                              f"({str(e).splitlines()[0]})") from None
        self._stamp()

    def _safe(self) -> str:
        """The URL without a password."""
        from sqlalchemy.engine import make_url

        try:
            return make_url(self.url).render_as_string(hide_password=True)
        except Exception:  # noqa: BLE001 - only for messages
            return "(url)"

    def _stamp(self) -> None:
        from sqlalchemy import select

        with self.engine.begin() as c:
            if c.execute(select(self.meta.c.value).where(self.meta.c.key == "schema")).first() \
                    is None:
                c.execute(self.meta.insert().values(key="schema", value=str(SCHEMA_VERSION)))

    def close(self) -> None:
        self.engine.dispose()

    # ------------------------------------------------------------ adding
    def add_folder(self, folder: str | Path) -> str:
        """Index one run folder (finished, aborted or killed); returns its run id.

        Raises
        ------
        ConfigError
            Not a run folder, or damaged files (one line).
        """
        from .records import read_run

        run = read_run(folder)
        rec, res = run.record, run.results
        start = _posix(rec.date_utc.get("start")) or 0.0
        row = {"run_id": rec.run_id, "folder": str(Path(folder).resolve()),
               "serial": str(rec.dut.get("serial", "")), "dut_model": str(rec.dut.get("model", "")),
               "dut_kind": str(rec.dut.get("kind", "")), "method_id": rec.method.get("id"),
               "method_title": rec.method.get("title"), "method_version": rec.method.get("version"),
               "method_sha256": rec.method.get("sha256"), "rig_sha256": rec.rig.get("sha256"),
               "simulated": rec.simulated, "status": rec.status, "outcome": res.outcome,
               "start_utc": start, "end_utc": _posix(rec.date_utc.get("end")),
               "operator": ", ".join(p.get("name", "") for p in rec.personnel),
               "added_utc": time.time()}
        params = []
        for e in res.estimates:
            idx = e.index_in_method_unit or ("" if e.index is None else f"{e.index}")
            for p in e.parameters:
                params.append({"run_id": rec.run_id, "target": e.target, "index_label": idx,
                               "procedure": e.procedure, "parameter": p.name, "value": p.value,
                               "u": p.u, "unit": p.unit, "flags": json.dumps(p.flags)})
        crits = [{"run_id": rec.run_id, "text": c.text, "parameter": c.parameter,
                  "value": c.value, "u": c.u, "outcome": c.outcome} for c in res.criteria]
        with self.engine.begin() as c:
            for t in (self.results, self.criteria, self.runs):
                c.execute(t.delete().where(t.c.run_id == rec.run_id))
            c.execute(self.runs.insert().values(**row))
            if params:
                c.execute(self.results.insert(), params)
            if crits:
                c.execute(self.criteria.insert(), crits)
        return rec.run_id

    def add_tree(self, path: str | Path) -> tuple[list[str], list[str]]:
        """Index ``path`` if it is a run folder, else every run folder directly under it.

        Returns (run ids added, one line per folder that could not be read).
        """
        path = Path(path)
        if not path.is_dir():
            raise ConfigError(f"{path}: no such folder")
        candidates = [path] if _is_run(path) else sorted(p for p in path.iterdir()
                                                         if p.is_dir() and _is_run(p))
        added, problems = [], []
        for p in candidates:
            try:
                added.append(self.add_folder(p))
            except ConfigError as e:
                problems.append(str(e))
        return added, problems

    # ------------------------------------------------------------ reading
    def runs_of(self, serial: str) -> list[dict[str, Any]]:
        from sqlalchemy import select

        with self.engine.connect() as c:
            rows = c.execute(select(self.runs).where(self.runs.c.serial == serial)
                             .order_by(self.runs.c.start_utc)).mappings().all()
        return [dict(r) for r in rows]

    def results_of(self, serial: str, parameter: str | None = None) -> list[ResultRow]:
        """Every result of the DUT ``serial`` (optionally one parameter name), oldest first."""
        from sqlalchemy import select

        r, p = self.runs, self.results
        q = (select(r.c.run_id, r.c.start_utc, r.c.status, r.c.outcome, p.c.target,
                    p.c.index_label, p.c.procedure, p.c.parameter, p.c.value, p.c.u, p.c.unit)
             .join(p, p.c.run_id == r.c.run_id).where(r.c.serial == serial))
        if parameter:
            q = q.where(p.c.parameter == parameter)
        with self.engine.connect() as c:
            rows = c.execute(q.order_by(r.c.start_utc, p.c.id)).all()
        return [ResultRow(*row) for row in rows]

    def serials(self) -> list[str]:
        from sqlalchemy import select

        with self.engine.connect() as c:
            return sorted(s for (s,) in c.execute(select(self.runs.c.serial).distinct()) if s)


def _is_run(p: Path) -> bool:
    return (p / "record.json").is_file() or (p / "journal.jsonl").is_file()


def add_run(folder: str | Path, url: str) -> str | None:
    """Add a finished run to the catalog at its end; a catalog problem is a warning, not a
    failed run (the folder is the record; ``inertest catalog add`` can index it later)."""
    import sys

    try:
        cat = Catalog(url)
        try:
            return cat.add_folder(folder)
        finally:
            cat.close()
    except Exception as e:  # noqa: BLE001 - never fail a run over its index
        print(f"warning: the run was not added to the catalog ({e}); add it with "
              f"'inertest catalog add {folder}'", file=sys.stderr)
        return None


def iter_keys(rows: Iterable[ResultRow]) -> list[str]:
    """Distinct ``target.parameter`` keys in first-seen order."""
    seen: dict[str, None] = {}
    for r in rows:
        seen.setdefault(r.key, None)
    return list(seen)
