"""The SQLite store: made whole under a lock whatever starts at once or dies, broken ones repaired or named."""

from __future__ import annotations

import os
import shutil
import signal
import sqlite3
import time
from pathlib import Path

import forked
import numpy as np
import pytest
from mlflow.tracking import MlflowClient
from servers import empty_store
from test_pipeline import launch, pipeline, runs

from pipeline import store

RUN_JOB = ("env=walls", "controller=t1sfls", "sim=kinematic", "animation=false")


def open_store(uri: str) -> None:
    """What every job does first: open the store, and read it."""
    from pipeline import tracking

    tracking.client(uri).search_experiments()


def opener(uri: str, folder: Path, env: dict | None = None) -> forked.Child:
    """A process (forked) that opens the store as every job does, and reads it."""
    return forked.call(open_store, uri, folder=folder, env=env)


def assert_whole(db: Path) -> None:
    assert store.inspect(db).whole(store.head_revision()), store.inspect(db)
    names = {e.name for e in MlflowClient(f"sqlite:///{db}").search_experiments()}
    assert "Default" in names


def test_six_processes_opening_a_fresh_store_at_once_all_work(tmp_path):
    db = tmp_path / "mlflow.db"
    started = [opener(f"sqlite:///{db}", tmp_path / "streams") for _ in range(6)]
    done = [(p.wait(timeout=180), p.stderr.read()) for p in started]
    assert [code for code, _ in done] == [0] * 6, [err.strip().splitlines()[-1:] for _, err in done]
    outs = [p.stdout.read() for p in started]
    assert sum("making the tracking store" in out for out in outs) == 1  # one made it, the others waited
    assert_whole(db)
    assert not list(tmp_path.glob(".mlflow.db.part*"))


def test_a_process_killed_while_it_makes_the_store_leaves_nothing_the_next_one_trips_on(tmp_path):
    rng = np.random.default_rng(44)
    for k, after_s in enumerate(rng.uniform(0.0, 0.5, size=3)):  # making it takes about 0.55 s here
        db = tmp_path / f"kill{k}" / "mlflow.db"
        db.parent.mkdir()
        cache = {"FWDO_CACHE_DIR": str(db.parent / "cache")}  # no empty store to copy yet: MLflow makes one
        maker = opener(f"sqlite:///{db}", tmp_path / "streams", cache)
        deadline = time.time() + 60
        while not list((db.parent / "cache").glob("stores/.empty-*.part")):  # it has begun making the store
            assert maker.poll() is None and time.time() < deadline, "the store was made before it could be killed"
            time.sleep(0.005)
        time.sleep(after_s)
        os.kill(maker.pid, signal.SIGKILL)
        maker.wait()
        # killed while making it, or just after: no store in place, or a whole one; the same for the copy's source
        assert not db.exists() or store.inspect(db).whole(store.head_revision()), f"killed {after_s:.2f} s in"
        for made in (db.parent / "cache" / "stores").glob("empty-*.db"):
            assert store.inspect(made).whole(store.head_revision()), f"killed {after_s:.2f} s in"
        again = opener(f"sqlite:///{db}", tmp_path / "streams", cache)
        assert again.wait(timeout=120) == 0, again.stderr.read()
        assert_whole(db)


def test_a_new_store_is_a_copy_of_the_machines_empty_one_with_its_own_artifact_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("FWDO_CACHE_DIR", str(tmp_path / "cache"))
    first, second = tmp_path / "a" / "mlflow.db", tmp_path / "b" / "mlflow.db"
    store.ready(f"sqlite:///{first}", make_folder=True)  # makes the empty store once, by MLflow's migrations
    (made,) = (tmp_path / "cache" / "stores").glob("empty-*.db")
    started = time.perf_counter()
    store.ready(f"sqlite:///{second}", make_folder=True)
    assert time.perf_counter() - started < 0.5  # a copy: MLflow's migrations take seconds
    for db in (first, second):
        assert_whole(db)
        (default,) = [e for e in MlflowClient(f"sqlite:///{db}").search_experiments() if e.name == "Default"]
        assert default.artifact_location == (db.parent / "mlartifacts").as_uri()
    made.write_bytes(b"not a database")  # a broken copy's source is made again, never copied
    old, live = made.parent / ".empty-killed.part", made.parent / ".empty-live.part"
    for part in (old, live):
        part.write_bytes(b"half a store")
    os.utime(old, (time.time() - 2 * store.STALE_PART_S,) * 2)
    third = tmp_path / "c" / "mlflow.db"
    store.ready(f"sqlite:///{third}", make_folder=True)
    assert_whole(third)
    assert store.inspect(made).whole(store.head_revision())
    assert not old.exists() and live.exists()  # a killed maker's leftover goes; another maker's may be in use


def half_made(db: Path, revision: str) -> None:
    """A store as MLflow leaves it when its migrations stop at ``revision``: its first tables, part migrated."""
    import sqlalchemy
    from alembic import command
    from mlflow.store.db.utils import _get_alembic_config
    from mlflow.store.tracking.dbmodels.initial_models import Base as InitialBase

    engine = sqlalchemy.create_engine(f"sqlite:///{db}")
    InitialBase.metadata.create_all(engine)
    config = _get_alembic_config(str(engine.url))
    with engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, revision)
    engine.dispose()


def store_with_a_run(db: Path) -> str:
    empty_store(f"sqlite:///{db}")
    client = MlflowClient(f"sqlite:///{db}")
    return client.create_run(client.create_experiment("kept")).info.run_id


def set_revision(db: Path, revision: str, *statements: str) -> None:
    with sqlite3.connect(db) as connection:
        connection.execute("UPDATE alembic_version SET version_num = ?", (revision,))
        for statement in statements:
            connection.execute(statement)


def previous_revision(revision: str) -> str:
    from alembic.script import ScriptDirectory
    from mlflow.store.db.utils import _get_alembic_config

    return ScriptDirectory.from_config(_get_alembic_config("")).get_revision(revision).down_revision


def test_a_half_made_store_that_holds_no_run_is_made_anew(tmp_path, capsys):
    db = tmp_path / "mlflow.db"
    half_made(db, "451aebb31d03")  # an early migration of MLflow's
    assert not store.inspect(db).whole(store.head_revision())
    store.ready(f"sqlite:///{db}")
    assert "was half-made (schema 451aebb31d03" in capsys.readouterr().out
    assert_whole(db)


def test_a_store_of_an_older_schema_that_holds_runs_is_migrated_and_kept_as_it_was(tmp_path, capsys):
    db = tmp_path / "mlflow.db"
    run_id = store_with_a_run(db)
    older = previous_revision(store.head_revision())
    set_revision(db, older)
    store.ready(f"sqlite:///{db}")
    assert f"migrated; the file as it was is {db}.before-{older}" in capsys.readouterr().out
    assert_whole(db)
    assert MlflowClient(f"sqlite:///{db}").get_run(run_id).info.experiment_id
    assert store.inspect(db.with_name(f"mlflow.db.before-{older}")).revisions == (older,)


def test_a_broken_store_that_holds_runs_is_named_in_one_line_with_its_fix(tmp_path):
    db = tmp_path / "mlflow.db"
    store_with_a_run(db)
    # what four jobs at once left on an older version: a migration cut short in a store holding a run
    set_revision(db, "0584bdc529eb", "CREATE TABLE _alembic_tmp_latest_metrics (key VARCHAR(250))")
    before = db.read_bytes()
    done = pipeline(tmp_path, *RUN_JOB, store=False)
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith(f"error: the tracking store {db} is broken (schema 0584bdc529eb where MLflow here")
    assert "_alembic_tmp_latest_metrics" in line and "holds 1 runs" in line
    assert line.endswith(f"move it aside to start a new one: mv {db} {db}.broken")
    assert db.read_bytes() == before and not list(tmp_path.glob(".mlflow.db.part*"))
    shutil.move(db, f"{db}.broken")  # the fix it names
    fixed = pipeline(tmp_path, *RUN_JOB, store=False)
    assert fixed.returncode == 0, fixed.stderr


def test_a_file_that_is_not_a_database_is_named_in_one_line(tmp_path):
    db = tmp_path / "mlflow.db"
    db.write_text("not a database\n" * 100)
    done = pipeline(tmp_path, *RUN_JOB, store=False)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"error: the tracking store {db} is not an SQLite database (file is not a database); "
        f"move it aside to start a new one: mv {db} {db}.broken"
    ]


@pytest.mark.parametrize(
    "store_file, job_dir, message",
    [
        ("{tmp}/nowhere/mlflow.db", "{tmp}/r", "error: the tracking store's folder {tmp}/nowhere does not exist"),
        ("/proc/mlflow.db", "{tmp}/r", "error: the tracking store's folder /proc cannot be written"),
        (
            "{tmp}/mlflow.db",
            "{tmp}/outputs/hydra/run",
            "error: the job's folder {tmp}/outputs/hydra/run cannot be made: {tmp}/outputs is not a folder",
        ),
    ],
)
def test_a_place_that_cannot_be_written_fails_at_start_in_one_line(tmp_path, store_file, job_dir, message):
    (tmp_path / "outputs").write_text("a file where the outputs folder would be")
    uri = "sqlite:///" + store_file.format(tmp=tmp_path)
    began = time.perf_counter()
    done = pipeline(tmp_path, *RUN_JOB, f"hydra.run.dir={job_dir.format(tmp=tmp_path)}", uri=uri, store=False)
    assert done.returncode == 2 and time.perf_counter() - began < 20
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith(message.format(tmp=tmp_path)), line
    assert not (tmp_path / "nowhere").exists() and not (tmp_path / "r").exists()


@pytest.mark.slow
def test_four_jobs_started_at_once_on_a_fresh_store_all_finish(tmp_path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    jobs = [launch(*RUN_JOB, f"hydra.run.dir={tmp_path / f'run{i}'}", uri=uri) for i in range(4)]
    done = [job.communicate(timeout=300) for job in jobs]
    assert [job.returncode for job in jobs] == [0] * 4, [err.strip().splitlines()[-1:] for _, err in done]
    assert [run.info.status for run in runs(uri)] == ["FINISHED"] * 4
    assert {run.data.metrics["path_length_cm"] for run in runs(uri)} == {runs(uri)[0].data.metrics["path_length_cm"]}
