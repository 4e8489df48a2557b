"""The case store: one SQLite file per study folder (``DIR/cases.sqlite``).

Each case is keyed by :func:`case_key`, the hash of its full scenario, the content (SHA-256) of
every input file it reads, the evaluator's identity and railwear's version
(:func:`railwear.provenance.scenario_hash`), so a changed input file, option or railwear version
is a new case, and a finished case is never computed twice. Each result is
written in its own transaction as soon as the case finishes (WAL journal): killing the process at
any moment loses at most the cases still running, never a finished one, and never leaves a
half-written row. Only the coordinating process writes; workers return their results to it.

The planned cases of a study are kept beside it in ``DIR/plan.json`` so that
``railwear study status DIR`` can count done / failed / pending without the study file.
"""

from __future__ import annotations

import json
import os
import socket
import sqlite3
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any
from urllib.parse import quote

from railwear import __version__
from railwear.errors import InputError
from railwear.provenance import canonical_json, scenario_hash
from railwear.study.records import FinishedCase

STORE_NAME = "cases.sqlite"
LOCK_NAME = ".railwear.lock"
PLAN_NAME = "plan.json"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS cases (
    key TEXT PRIMARY KEY,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    case_json TEXT NOT NULL,
    responses_json TEXT,
    error TEXT,
    wall_s REAL,
    run_id TEXT,
    finished_utc TEXT,
    railwear_version TEXT,
    history_file TEXT
);
CREATE TABLE IF NOT EXISTS runs (
    run_id TEXT PRIMARY KEY,
    started_utc TEXT,
    command TEXT,
    n_computed INTEGER DEFAULT 0
);
"""


def case_key(case: dict[str, Any], evaluator_identity: dict[str, Any],
             inputs: dict[str, Any] | None = None) -> str:
    """Hash of the full scenario + the content hashes of the input files it reads
    (``inputs``, :meth:`railwear.scenario.Scenario.input_hashes`) + evaluator identity +
    railwear version (16 hex digits): a changed input file is a new case."""
    obj: dict[str, Any] = {"case": case, "evaluator": evaluator_identity}
    if inputs:
        obj["inputs"] = {k: v["sha256"] if isinstance(v, dict) else v
                         for k, v in sorted(inputs.items())}
    return scenario_hash(obj, with_version=True)


def utc_now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace`` (atomic)."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, p)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, p)


class CaseStore:
    """SQLite store of finished (done or failed) cases of one study folder.

    ``readonly=True`` (``study status``, ``study report``) opens an existing store without
    writing anything (not even SQLite's journal files where the folder is read-only).
    ``lock=True`` (every run) takes an exclusive lock on ``DIR/.railwear.lock``, so a second run
    on the same folder stops at once, naming the process that holds it, instead of computing
    everything again. A damaged store, a read-only folder or a file in place of the folder is an
    :class:`~railwear.errors.InputError` raised before anything in the folder is written.
    """

    def __init__(self, folder: str | Path, *, readonly: bool = False, lock: bool = False
                 ) -> None:
        self.folder = Path(folder)
        self.path = self.folder / STORE_NAME
        self._lock_fh = None
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(f"{self.folder}: exists and is not a folder")
        try:
            if readonly:
                if not self.path.is_file():
                    raise InputError(f"study folder {str(self.folder)!r}: no {STORE_NAME}")
                self.conn = self._connect_readonly()
            else:
                try:
                    self.folder.mkdir(parents=True, exist_ok=True)
                except OSError as exc:
                    raise InputError(f"{self.folder}: cannot create the folder "
                                     f"({exc.strerror or exc})") from None
                if not os.access(self.folder, os.W_OK):
                    raise InputError(f"study folder {str(self.folder)!r} is read-only: a run "
                                     "needs to write its store; 'study status' and 'study "
                                     "report' only read")
                if lock:
                    self._take_lock()
                self.conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
                self.conn.execute("PRAGMA journal_mode=WAL")
                # WAL + NORMAL: each commit is atomic and survives a killed process (not a
                # power loss of the last commit, which then rolls back cleanly).
                self.conn.execute("PRAGMA synchronous=NORMAL")
                self.conn.executescript(_SCHEMA)
            self._check()
        except sqlite3.DatabaseError as exc:
            self._release_lock()
            raise InputError(f"study folder {str(self.folder)!r}: the case store {STORE_NAME} "
                             f"is damaged or not a case store ({exc}); move it away to start "
                             "afresh or restore a copy") from None
        except BaseException:
            self._release_lock()
            raise

    def _connect_readonly(self) -> sqlite3.Connection:
        uri = f"file:{quote(str(self.path.resolve()))}?mode=ro"
        wal = self.path.with_name(self.path.name + "-wal")
        if not wal.exists():
            # nothing waits in a write-ahead log: read the file as it is, creating nothing
            conn = sqlite3.connect(uri + "&immutable=1", uri=True, isolation_level=None)
            conn.execute("SELECT count(*) FROM sqlite_master").fetchone()
            return conn
        try:
            conn = sqlite3.connect(uri, uri=True, timeout=30.0, isolation_level=None)
            conn.execute("SELECT count(*) FROM sqlite_master").fetchone()
            return conn
        except sqlite3.OperationalError:
            # a read-only folder: SQLite cannot create the WAL index; read the file as it is
            # (a store whose last run was killed may then miss its uncheckpointed cases)
            conn = sqlite3.connect(uri + "&immutable=1", uri=True, isolation_level=None)
            conn.execute("SELECT count(*) FROM sqlite_master").fetchone()
            return conn

    def _check(self) -> None:
        ok = self.conn.execute("PRAGMA quick_check").fetchone()
        if not ok or ok[0] != "ok":
            raise sqlite3.DatabaseError(f"integrity check: {ok[0] if ok else 'no answer'}")
        tables = {r[0] for r in self.conn.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not {"cases", "runs"} <= tables:
            raise sqlite3.DatabaseError("no 'cases' / 'runs' tables")

    def _take_lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return
        path = self.folder / LOCK_NAME
        fh = open(path, "a+")  # noqa: SIM115 - held open for the lifetime of the store
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            fh.close()
            raise InputError(f"study folder {str(self.folder)!r} is in use by {holder}; wait "
                             "for that run to finish or stop it (its finished cases are kept)"
                             ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()} since {utc_now()} "
                 f"({' '.join(sys.argv)[:200]})\n")
        fh.flush()
        self._lock_fh = fh

    def _release_lock(self) -> None:
        if self._lock_fh is not None:
            try:
                self._lock_fh.close()
            finally:
                self._lock_fh = None

    def close(self) -> None:
        self.conn.close()
        self._release_lock()

    def __enter__(self) -> CaseStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ runs
    def start_run(self, command: str) -> str:
        run_id = f"{utc_now()}-{os.getpid()}"
        self.conn.execute("INSERT OR REPLACE INTO runs(run_id, started_utc, command) "
                          "VALUES (?, ?, ?)", (run_id, utc_now(), command))
        return run_id

    # ------------------------------------------------------------------ cases
    def record(self, key: str, status: str, case: dict[str, Any],
               responses: dict[str, Any] | None = None, error: str | None = None,
               wall_s: float | None = None, run_id: str | None = None,
               history_file: str | None = None) -> None:
        """Write one finished case in one transaction."""
        with self.conn:
            self.conn.execute("BEGIN IMMEDIATE")
            self.conn.execute(
                "INSERT OR REPLACE INTO cases(key, status, case_json, responses_json, error, "
                "wall_s, run_id, finished_utc, railwear_version, history_file) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (key, status, canonical_json(case),
                 None if responses is None else canonical_json(responses), error, wall_s,
                 run_id, utc_now(), __version__, history_file))
            if run_id is not None:
                self.conn.execute("UPDATE runs SET n_computed = n_computed + 1 "
                                  "WHERE run_id = ?", (run_id,))

    def get(self, key: str) -> dict[str, Any] | None:
        row = self.conn.execute(
            "SELECT key, status, case_json, responses_json, error, wall_s, run_id, "
            "finished_utc, railwear_version, history_file FROM cases WHERE key = ?",
            (key,)).fetchone()
        return None if row is None else _row(row)

    def rows(self, keys: Iterable[str] | None = None) -> dict[str, dict[str, Any]]:
        """All stored cases (or those of ``keys``) by key."""
        cur = self.conn.execute(
            "SELECT key, status, case_json, responses_json, error, wall_s, run_id, "
            "finished_utc, railwear_version, history_file FROM cases")
        out = {r[0]: _row(r) for r in cur.fetchall()}
        if keys is not None:
            ks = set(keys)
            out = {k: v for k, v in out.items() if k in ks}
        return out

    def finished(self, keys: Iterable[str] | None = None) -> dict[str, FinishedCase]:
        """:meth:`rows` as typed records (:class:`railwear.study.records.FinishedCase`)."""
        return {k: FinishedCase.from_dict(r) for k, r in self.rows(keys).items()}

    def status_of(self, keys: Iterable[str]) -> dict[str, int]:
        """``{"done", "failed", "pending"}`` counts for the planned ``keys``."""
        keys = list(dict.fromkeys(keys))
        st = dict(self.conn.execute("SELECT key, status FROM cases").fetchall())
        done = sum(1 for k in keys if st.get(k) == "done")
        failed = sum(1 for k in keys if st.get(k) == "failed")
        return {"done": done, "failed": failed, "pending": len(keys) - done - failed}

    def runs(self) -> list[dict[str, Any]]:
        cur = self.conn.execute("SELECT run_id, started_utc, command, n_computed FROM runs "
                                "ORDER BY started_utc")
        return [dict(zip(("run_id", "started_utc", "command", "n_computed"), r, strict=True))
                for r in cur.fetchall()]


def _json_field(r: tuple, i: int, name: str, kind: type) -> Any:
    """Column ``i`` of a cases row parsed as JSON of ``kind`` (a damaged row is an
    :class:`InputError` naming the case, issue 21 item 4)."""
    try:
        v = json.loads(r[i])
    except (TypeError, ValueError, RecursionError):
        raise InputError(f"cases.sqlite: case {r[0]!r} has a damaged {name} (not JSON); "
                         "delete the row or the store and rerun") from None
    if not isinstance(v, kind):
        raise InputError(f"cases.sqlite: case {r[0]!r}: {name} is a {type(v).__name__}, "
                         f"expected a {kind.__name__}")
    return v


def _row(r: tuple) -> dict[str, Any]:
    if r[1] not in ("done", "failed"):
        raise InputError(f"cases.sqlite: case {r[0]!r} has status {r[1]!r}")
    hist = r[9]
    if hist is not None and not isinstance(hist, str):
        raise InputError(f"cases.sqlite: case {r[0]!r}: history_file is not a file name")
    return {
        "key": r[0], "status": r[1], "case": _json_field(r, 2, "case_json", dict),
        "responses": None if r[3] is None else _json_field(r, 3, "responses_json", dict),
        "error": r[4], "wall_s": r[5], "run_id": r[6], "finished_utc": r[7],
        "railwear_version": r[8], "history_file": hist,
    }


def write_plan(folder: str | Path, plan: list[dict[str, Any]]) -> None:
    """Write the planned cases (plain JSON: inf as the string "inf")."""
    atomic_write_text(Path(folder) / PLAN_NAME,
                      json.dumps(json.loads(canonical_json(plan)), indent=1))


def read_plan(folder: str | Path) -> list[dict[str, Any]]:
    p = Path(folder) / PLAN_NAME
    if not p.is_file():
        raise InputError(f"study folder {str(folder)!r}: no {PLAN_NAME} (not a study folder; "
                         "run 'railwear study run STUDY.toml --out DIR' first)")
    try:
        plan = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"study folder {str(folder)!r}: {PLAN_NAME} is unreadable ({exc}); "
                         "rerun the study to rewrite it") from None
    if not isinstance(plan, list):
        raise InputError(f"study folder {str(folder)!r}: {PLAN_NAME} is not a plan")
    return plan
