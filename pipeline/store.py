"""The SQLite tracking store: whole or absent, never half-made.

MLflow makes a new SQLite store by creating its tables and running its migrations in place, which
SQLite does not do in one transaction: jobs that start together on a new file run them at once and
break each other, and a kill half-way leaves a file that every later reader fails on.  So a new store
is made here, under an inter-process lock, in a temporary file that is moved into place once whole.
A broken store (left by a crash outside this module, or by an older version of the lab) is made anew
when it holds no run, migrated on a copy by MLflow when it does, and named in one line when neither
works.
"""

from __future__ import annotations

import fcntl
import functools
import logging
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from contextlib import closing, contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from . import phases
from .errors import ConfigError

SQLITE = "sqlite:///"
DATA_TABLES = ("runs", "registered_models", "logged_models", "trace_info")  # a store holding rows here holds work
STALE_PART_S = 600.0  # a partial empty-store template this old is a killed maker's leftover


def sqlite_file(uri: str) -> Path | None:
    """The file of a ``sqlite:///`` URI, None for any other store."""
    return Path(uri[len(SQLITE) :]) if uri.startswith(SQLITE) else None


@dataclass(frozen=True)
class StoreState:
    """What an SQLite file holds, as far as MLflow's schema goes."""

    exists: bool
    revisions: tuple = ()  # alembic_version's rows: one, the newest migration's, in a whole store
    missing: frozenset = field(default_factory=frozenset)  # MLflow's tables it lacks
    leftover: tuple = ()  # alembic's scratch tables of a migration that was cut short
    work: int = 0  # rows in the tables that hold runs, models and traces

    def whole(self, head: str) -> bool:
        return self.exists and self.revisions == (head,) and not self.missing and not self.leftover

    def fault(self, head: str) -> str:
        """What is wrong with it, in a few words."""
        if not self.revisions:
            return "no schema version (its creation was cut short)"
        parts = [f"schema {', '.join(self.revisions)} where MLflow here writes {head}"]
        if self.missing:
            parts.append(f"{len(self.missing)} tables missing")
        if self.leftover:
            parts.append(f"a migration's leftover {', '.join(self.leftover)}")
        return "; ".join(parts)


def ready(uri: str, *, make_folder: bool = False) -> None:
    """Make sure the SQLite store of ``uri`` is whole before MLflow opens it (other stores: nothing to do).

    Raises ConfigError, in one line naming the file, when its folder is missing or cannot be written, or
    when the file is broken beyond what can be repaired safely."""
    path = sqlite_file(uri)
    if path is None:
        return
    check_folder(path.parent, make=make_folder, what="the tracking store's folder")
    head = head_revision()
    if inspect(path).whole(head):  # a whole store stays whole: no lock needed to use it
        return
    with locked(path):
        phases.enter("store")
        state = inspect(path)  # another job may have made it while this one waited
        if state.whole(head):
            return
        if state.exists and state.work:
            migrate(path, state, head)
            return
        if state.exists:
            print(f"the tracking store {path} was half-made ({state.fault(head)}) and held no run: made anew")
        else:
            print(f"making the tracking store {path} (once)")
        create(path)


def check_folder(folder: Path, *, make: bool, what: str) -> None:
    """Raise ConfigError unless ``folder`` is a directory this process can write to (made first if ``make``)."""
    if make:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise ConfigError(f"{what} {folder} cannot be made ({error.strerror})") from None
    if not folder.exists():
        raise ConfigError(f"{what} {folder} does not exist")
    if not folder.is_dir():
        raise ConfigError(f"{what} {folder} is not a folder")
    try:  # the one sure test (os.access says yes to root on a read-only file system)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as error:
        raise ConfigError(f"{what} {folder} cannot be written ({error.strerror})") from None


@functools.cache  # every tracking client asks; alembic reads its scripts each time (about 20 ms)
def head_revision() -> str:
    """The newest schema migration of the installed MLflow."""
    from mlflow.store.db.utils import _get_latest_schema_revision

    return _get_latest_schema_revision()


def inspect(path: Path) -> StoreState:
    """Read what the SQLite file at ``path`` holds (a hot journal of a killed writer is rolled back)."""
    if not path.exists():
        return StoreState(exists=False)
    import mlflow.store.db.utils  # noqa: F401 - registers every table's model with Base
    from mlflow.store.db.base_sql_model import Base

    try:
        with closing(sqlite3.connect(f"file:{path}?mode=rw", uri=True, timeout=30)) as db:
            tables = {name for (name,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            revisions = ()
            if "alembic_version" in tables:
                revisions = tuple(r for (r,) in db.execute("SELECT version_num FROM alembic_version"))
            work = sum(db.execute(f"SELECT count(*) FROM {t}").fetchone()[0] for t in DATA_TABLES if t in tables)
    except sqlite3.DatabaseError as error:
        raise ConfigError(
            f"the tracking store {path} is not an SQLite database ({error}); "
            f"move it aside to start a new one: mv {path} {path}.broken"
        ) from None
    return StoreState(
        exists=True,
        revisions=revisions,
        missing=frozenset(Base.metadata.tables) - tables,
        leftover=tuple(sorted(t for t in tables if t.startswith("_alembic_tmp_"))),
        work=work,
    )


@contextmanager
def locked(path: Path):
    """Hold the store's inter-process lock (``<file>.lock`` beside it; the system frees it when a holder dies)."""
    with open(path.with_name(path.name + ".lock"), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def _part(path: Path) -> Path:
    """The temporary file a store is made in, beside it (one at a time: the lock is held)."""
    part = path.with_name(f".{path.name}.part")
    for stale in (part, part.with_name(part.name + "-journal")):  # a maker that was killed
        stale.unlink(missing_ok=True)
    return part


def create(path: Path) -> None:
    """Make a new store of MLflow's schema at ``path``, in a temporary file moved into place when whole: a copy
    of this machine's empty store of that schema (:func:`template`), else made by MLflow's migrations."""
    part = _part(path)
    made = template()
    if made is None:
        _make(part, path.parent)
    else:
        shutil.copyfile(made, part)
    with closing(sqlite3.connect(part)) as db, db:  # the default experiment's artifacts beside this store
        location = (path.parent / "mlartifacts").as_uri()
        db.execute("UPDATE experiments SET artifact_location = ? WHERE experiment_id = 0", (location,))
    _move_into_place(part, path)


def template() -> Path | None:
    """An empty store of the installed MLflow's schema, made once per machine under the lab's cache
    (``sim.held_out.cache_root``): MLflow's migrations take seconds, a copy milliseconds.  None when the
    cache cannot be written."""
    from sim.held_out import cache_root

    folder = cache_root() / "stores"
    made = folder / f"empty-{head_revision()}.db"
    try:
        if inspect(made).whole(head_revision()):
            return made
    except ConfigError:  # not a database (whatever wrote it): made again below
        pass
    try:
        folder.mkdir(parents=True, exist_ok=True)
        part = Path(tempfile.mkstemp(dir=folder, prefix=".empty-", suffix=".part")[1])
    except OSError:
        return None
    _remove_stale_parts(folder, keep=part)
    try:
        _make(part, folder)
        os.replace(part, made)  # whole or absent, for every job at once
    finally:
        part.unlink(missing_ok=True)
    return made


def _remove_stale_parts(folder: Path, keep: Path) -> None:
    """Delete the partial templates that makers killed mid-way left in ``folder``: those older than
    :data:`STALE_PART_S` (a live maker's is seconds old)."""
    for stale in folder.glob(".empty-*.part"):
        try:
            if stale != keep and time.time() - stale.stat().st_mtime > STALE_PART_S:
                stale.unlink()
        except OSError:  # another maker removed it first
            pass


def _make(part: Path, folder: Path) -> None:
    """An empty store at ``part`` by MLflow's own creation: its tables, then its migrations."""
    from mlflow.store.tracking.sqlalchemy_store import SqlAlchemyStore

    mlflow_log = logging.getLogger("mlflow.store.db.utils")
    level = mlflow_log.level
    mlflow_log.setLevel(logging.WARNING)  # its "Creating initial MLflow database tables..." lines: said above
    try:
        made = SqlAlchemyStore(f"{SQLITE}{part}", (folder / "mlartifacts").as_uri())
    finally:
        mlflow_log.setLevel(level)
    made.engine.dispose()


def migrate(path: Path, state: StoreState, head: str) -> None:
    """Finish the schema of a store that holds work, with MLflow's migrations on a copy; the file as it was
    is kept beside it.  Raises ConfigError, naming the fix, when they cannot."""
    part = _part(path)
    with closing(sqlite3.connect(path)) as source, closing(sqlite3.connect(part)) as copy:
        source.backup(copy)
    upgrade = subprocess.run(
        [sys.executable, "-m", "mlflow", "db", "upgrade", f"{SQLITE}{part}"], capture_output=True, text=True
    )
    if upgrade.returncode != 0 or not inspect(part).whole(head):
        part.unlink(missing_ok=True)
        reason = [line for line in upgrade.stderr.splitlines() if line.strip()][-1:] or ["schema still not whole"]
        raise ConfigError(
            f"the tracking store {path} is broken ({state.fault(head)}) and holds {state.work} runs, models or "
            f"traces that MLflow's migrations cannot save ({reason[0][:200]}); move it aside to start a new one: "
            f"mv {path} {path}.broken"
        )
    kept = path.with_name(f"{path.name}.before-{state.revisions[0] if state.revisions else 'unversioned'}")
    shutil.copy2(path, kept)
    _move_into_place(part, path)
    print(f"the tracking store {path} was broken ({state.fault(head)}): migrated; the file as it was is {kept}")


def _move_into_place(part: Path, path: Path) -> None:
    with open(part, "rb+") as made:
        os.fsync(made.fileno())
    os.replace(part, path)
    folder = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(folder)
    finally:
        os.close(folder)
