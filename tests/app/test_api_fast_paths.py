"""The polling path (GET /v1/jobs/{id}) stays cheap: what it costs in database
round trips is counted, not timed."""

from __future__ import annotations

from contextlib import contextmanager

from sqlalchemy import event

from app.db.session import get_engine


@contextmanager
def statements(url: str):
    seen: list[str] = []

    def record(conn, cursor, statement, parameters, context, executemany):
        if statement != "BEGIN IMMEDIATE":  # SQLite's write lock (app.db.session), no query
            seen.append(statement)

    engine = get_engine(url)
    event.listen(engine, "before_cursor_execute", record)
    try:
        yield seen
    finally:
        event.remove(engine, "before_cursor_execute", record)


def test_job_view_with_a_verified_key_is_one_statement(api):
    job = api.submit("test_sleep", {})
    assert api.get("/v1/jobs").status_code == 200  # the key is verified (and cached) now
    with statements(api.settings.database_url) as seen:
        r = api.get(f"/v1/jobs/{job['id']}")
    assert r.status_code == 200
    assert r.json()["id"] == job["id"] and r.json()["scenario"] is not None
    assert len(seen) == 1, seen
    assert "job_outputs" in seen[0]  # the outputs (quality) come with the job


def test_job_view_answers_the_same_as_before_caching(api):
    job = api.submit("test_sleep", {})
    first = api.get(f"/v1/jobs/{job['id']}")
    second = api.get(f"/v1/jobs/{job['id']}")
    assert first.status_code == second.status_code == 200
    assert first.json() == second.json()
    assert first.headers["etag"] == second.headers["etag"]
    assert api.get(f"/v1/jobs/{job['id']}",
                   headers={"If-None-Match": first.headers["etag"]}).status_code == 304
    other = api.new_key("someone-else")
    assert api.get(f"/v1/jobs/{job['id']}", key=other).status_code == 404
