"""app/db/session.py and app/db/types.py."""

from __future__ import annotations

import threading
from datetime import datetime, timedelta, timezone

import pytest
import sqlalchemy as sa

from app.db.session import get_engine, make_engine, session_scope
from app.db.types import UTCDateTime


def test_sqlite_connections_get_pragmas(sqlite_url):
    with get_engine(sqlite_url).connect() as conn:
        assert conn.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
        assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert conn.exec_driver_sql("PRAGMA busy_timeout").scalar() == 30_000


def test_in_memory_sqlite_is_refused():
    with pytest.raises(ValueError):
        make_engine("sqlite://")


def test_concurrent_sqlite_writers_wait_instead_of_failing(sqlite_url):
    """BEGIN IMMEDIATE: read-then-write transactions in several threads do not
    hit 'database is locked'."""
    engine = get_engine(sqlite_url)
    with engine.begin() as conn:
        conn.exec_driver_sql("CREATE TABLE counter (n INTEGER)")
        conn.exec_driver_sql("INSERT INTO counter VALUES (0)")
    errors = []

    def bump():
        try:
            for _ in range(20):
                with engine.begin() as conn:
                    n = conn.exec_driver_sql("SELECT n FROM counter").scalar()
                    conn.exec_driver_sql(f"UPDATE counter SET n = {n + 1}")
        except Exception as exc:  # pragma: no cover - the failure being tested
            errors.append(exc)

    threads = [threading.Thread(target=bump) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    with engine.connect() as conn:
        assert conn.exec_driver_sql("SELECT n FROM counter").scalar() == 80  # no lost update


def test_utc_datetime_round_trip(db_url):
    table = sa.Table("ts_probe", sa.MetaData(), sa.Column("t", UTCDateTime))
    engine = get_engine(db_url)
    table.create(engine)
    try:
        cet = timezone(timedelta(hours=1))
        stamp = datetime(2025, 3, 1, 13, 0, 0, 123456, tzinfo=cet)
        with engine.begin() as conn:
            conn.execute(table.insert().values(t=stamp))
            back = conn.execute(sa.select(table.c.t)).scalar()
        assert back == stamp and back.utcoffset() == timedelta(0)
        with pytest.raises(sa.exc.StatementError):
            with engine.begin() as conn:
                conn.execute(table.insert().values(t=datetime(2025, 1, 1)))  # naive
    finally:
        table.drop(engine)


def test_session_scope_rolls_back_on_error(sqlite_url):
    from app.db.models import ApiKey

    with pytest.raises(RuntimeError):
        with session_scope(sqlite_url) as session:
            session.add(ApiKey(id="k1", name="n", salt="00", secret_hash="h"))
            session.flush()
            raise RuntimeError("boom")
    with session_scope(sqlite_url) as session:
        assert session.get(ApiKey, "k1") is None


def test_postgres_checks_only_idle_connections_and_replaces_dead_ones(pg_url, monkeypatch):
    """db_ping_idle_seconds: a connection idle longer than that is pinged at
    checkout, and one the server ended meanwhile is replaced without an error;
    one used moments ago is handed out without a round trip."""
    from app.db import session as db_session
    from app.db.session import EngineOptions

    pings: list[float] = []
    now = [1000.0]
    monkeypatch.setattr(db_session, "ping_observer", pings.append)
    monkeypatch.setattr(db_session, "_clock", lambda: now[0])
    engine = make_engine(pg_url, EngineOptions(pool_size=1, max_overflow=0,
                                               ping_idle_seconds=5.0))
    try:
        with engine.connect() as conn:
            pid = conn.exec_driver_sql("SELECT pg_backend_pid()").scalar()
        now[0] += 1.0  # used a second ago: no ping
        with engine.connect() as conn:
            assert conn.exec_driver_sql("SELECT pg_backend_pid()").scalar() == pid
        assert pings == []
        now[0] += 10.0  # idle past the threshold: pinged (alive, kept)
        with engine.connect() as conn:
            assert conn.exec_driver_sql("SELECT pg_backend_pid()").scalar() == pid
        assert len(pings) == 1
        other = sa.create_engine(pg_url, poolclass=sa.pool.NullPool)
        with other.connect() as admin:
            assert admin.exec_driver_sql(f"SELECT pg_terminate_backend({pid})").scalar()
        other.dispose()
        now[0] += 10.0  # idle again, and dead: the ping fails, the pool reconnects
        with engine.connect() as conn:
            new_pid = conn.exec_driver_sql("SELECT pg_backend_pid()").scalar()
        assert new_pid != pid
        assert len(pings) == 1  # a failed ping is not counted; the new one is fresh
    finally:
        engine.dispose()
