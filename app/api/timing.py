"""Where a request's time goes: optional per-request phase timing.

Off unless ``TW_REQUEST_TIMING_FILE`` names a file (load tests, diagnosis).
Then every HTTP request appends one JSON line with, in milliseconds:

* ``total``: from the outermost middleware's entry to the end of the answer;
* ``slot_wait``: waiting for a slot of the request guard (and reading the body);
* ``hops``, ``pool_wait``, ``pool_wait_max``: thread-pool hops (sync handlers and
  dependencies, session clean-up) and the time their functions waited for a
  worker thread to start them;
* ``resume_lag``: time from a pool function's end to the event loop resuming
  the request (a busy or descheduled event loop shows here);
* ``thread_wall``, ``thread_cpu``: time inside pool functions, wall and this
  thread's CPU (their difference is time spent waiting: database, or runnable
  but not scheduled);
* ``db_n``, ``db``: statements and their wall time; ``ping_n``, ``ping``:
  connection-check round trips at pool checkout (``pool_pre_ping``, or
  app.db.session's idle-connection ping; not seen by the statement events);
* ``gc``: garbage-collector pauses of the process overlapping the request
  (``gc.callbacks``; a pause stops every thread holding the GIL);
* ``loop_lag``: the largest lateness of a 5 ms event-loop ticker while the
  request ran.

Lines ``{"t": ..., "type": "gc", ...}`` and ``{"type": "lag"...}`` are not
written one by one; their effect is folded into the requests they overlap.
The cost of the instrumentation itself is a few microseconds a hop; it is not
meant to stay on in production.
"""

from __future__ import annotations

import asyncio
import collections
import contextvars
import gc
import json
import threading
import time

_current: contextvars.ContextVar[dict | None] = contextvars.ContextVar("tw_timing",
                                                                       default=None)
_installed = False
_gc_events: collections.deque = collections.deque(maxlen=10_000)  # (start, end) perf_counter
_lag_events: collections.deque = collections.deque(maxlen=10_000)  # (time, lag)
_gc_start = [0.0]


def _on_gc(phase: str, info: dict) -> None:
    if phase == "start":
        _gc_start[0] = time.perf_counter()
    else:
        _gc_events.append((_gc_start[0], time.perf_counter()))


def _overlap(events, t0: float, t1: float) -> float:
    total = 0.0
    for start, end in reversed(events):
        if end < t0:
            break
        total += max(0.0, min(end, t1) - max(start, t0))
    return total


def _install_hooks() -> None:
    """Wrap anyio's thread-pool entry and SQLAlchemy's statement and ping
    paths, once per process."""
    global _installed
    if _installed:
        return
    _installed = True
    import anyio.to_thread
    from sqlalchemy import event
    from sqlalchemy.engine import Engine

    original_run_sync = anyio.to_thread.run_sync

    async def run_sync(func, *args, **kwargs):
        rec = _current.get()
        if rec is None:
            return await original_run_sync(func, *args, **kwargs)
        submitted = time.perf_counter()
        marks = {}

        def timed(*a):
            start = time.perf_counter()
            cpu = time.thread_time()
            marks["wait"] = start - submitted
            try:
                return func(*a)
            finally:
                marks["cpu"] = time.thread_time() - cpu
                marks["end"] = time.perf_counter()
                marks["wall"] = marks["end"] - start

        try:
            return await original_run_sync(timed, *args, **kwargs)
        finally:
            if "end" in marks:
                rec["hops"] += 1
                rec["pool_wait"] += marks["wait"]
                rec["pool_wait_max"] = max(rec["pool_wait_max"], marks["wait"])
                rec["thread_wall"] += marks["wall"]
                rec["thread_cpu"] += marks["cpu"]
                rec["resume_lag"] += time.perf_counter() - marks["end"]

    anyio.to_thread.run_sync = run_sync

    def before(conn, cursor, statement, parameters, context, executemany):
        conn.info["tw_t0"] = time.perf_counter()

    def after(conn, cursor, statement, parameters, context, executemany):
        rec = _current.get()
        t0 = conn.info.pop("tw_t0", None)
        if rec is not None and t0 is not None:
            rec["db_n"] += 1
            rec["db"] += time.perf_counter() - t0

    event.listen(Engine, "before_cursor_execute", before)
    event.listen(Engine, "after_cursor_execute", after)

    def pinged(seconds: float) -> None:  # app.db.session's idle-connection ping
        rec = _current.get()
        if rec is not None:
            rec["ping_n"] += 1
            rec["ping"] += seconds

    from app.db import session as db_session

    if hasattr(db_session, "ping_observer"):
        db_session.ping_observer = pinged
    try:
        from sqlalchemy.dialects.postgresql.psycopg import PGDialect_psycopg
    except ImportError:  # pragma: no cover - psycopg not installed
        return
    original_ping = PGDialect_psycopg.do_ping

    def do_ping(self, dbapi_connection):
        t0 = time.perf_counter()
        try:
            return original_ping(self, dbapi_connection)
        finally:
            rec = _current.get()
            if rec is not None:
                rec["ping_n"] += 1
                rec["ping"] += time.perf_counter() - t0

    PGDialect_psycopg.do_ping = do_ping


class RequestTiming:
    """Outermost middleware: one JSON line per request (see the module doc)."""

    def __init__(self, app, path: str):
        self.app = app
        self.path = path
        self._lock = threading.Lock()
        self._file = open(path, "a", buffering=1 << 16)
        self._ticker = None
        _install_hooks()
        gc.callbacks.append(_on_gc)

    async def _tick(self) -> None:
        period = 0.005
        while True:
            t0 = time.perf_counter()
            await asyncio.sleep(period)
            now = time.perf_counter()
            _lag_events.append((now, now - t0 - period))

    def _write(self, line: dict) -> None:
        with self._lock:
            self._file.write(json.dumps(line) + "\n")
            if line.get("flush"):
                self._file.flush()

    async def __call__(self, scope, receive, send):
        if scope["type"] == "lifespan":
            async def lifespan_send(message):
                if message["type"] == "lifespan.shutdown.complete":
                    with self._lock:
                        self._file.flush()
                await send(message)
            return await self.app(scope, receive, lifespan_send)
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        if self._ticker is None:
            self._ticker = asyncio.ensure_future(self._tick())
        rec = {"t": time.time(), "path": scope.get("path", ""), "status": 0, "hops": 0,
               "pool_wait": 0.0, "pool_wait_max": 0.0, "resume_lag": 0.0, "thread_wall": 0.0,
               "thread_cpu": 0.0, "db_n": 0, "db": 0.0, "ping_n": 0, "ping": 0.0,
               "entered": None}
        token = _current.set(rec)
        t0 = time.perf_counter()

        async def capture(message):
            if message["type"] == "http.response.start":
                rec["status"] = message["status"]
            await send(message)

        try:
            await self.app(scope, receive, capture)
        finally:
            _current.reset(token)
            t1 = time.perf_counter()
            entered = rec.pop("entered") or t1
            lags = [lag for t, lag in _lag_events if t0 <= t <= t1 + 0.005]
            line = {key: (round(1000 * value, 3) if isinstance(value, float) and key != "t"
                          else value) for key, value in rec.items()}
            line.update(total=round(1000 * (t1 - t0), 3),
                        slot_wait=round(1000 * (entered - t0), 3),
                        gc=round(1000 * _overlap(_gc_events, t0, t1), 3),
                        loop_lag=round(1000 * max(lags, default=0.0), 3))
            self._write(line)


class Entered:
    """Inside the request guard: marks when the request got its slot."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        rec = _current.get()
        if rec is not None and rec.get("entered") is None:
            rec["entered"] = time.perf_counter()
        return await self.app(scope, receive, send)


def summarise(path, since: float = 0.0, until: float = float("inf"),
              route_prefix: str = "/v1/") -> dict:
    """Median and the mean of the slowest 1 % of each column, for the requests
    of ``route_prefix`` recorded between ``since`` and ``until`` (Unix time)."""
    rows = []
    with open(path) as fh:
        for text in fh:
            try:
                row = json.loads(text)
            except ValueError:
                continue
            if since <= row.get("t", 0) <= until and row.get("path", "").startswith(route_prefix):
                rows.append(row)
    if not rows:
        return {"requests": 0}
    rows.sort(key=lambda r: r["total"])
    tail = rows[-max(1, len(rows) // 100):]
    columns = ["total", "slot_wait", "hops", "pool_wait", "pool_wait_max", "resume_lag",
               "thread_wall", "thread_cpu", "db_n", "db", "ping_n", "ping", "gc", "loop_lag"]
    median = rows[len(rows) // 2]
    return {"requests": len(rows), "tail_requests": len(tail),
            "median_request": {c: median[c] for c in columns},
            "slowest_1pct_mean": {c: round(sum(r[c] for r in tail) / len(tail), 2)
                                  for c in columns},
            "all_mean": {c: round(sum(r[c] for r in rows) / len(rows), 2) for c in columns}}
