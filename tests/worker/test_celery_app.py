"""worker/celery_app.py: delivery settings and the task."""

from __future__ import annotations

import uuid

from app.settings import Settings
from worker.celery_app import TASK_NAME, make_celery


def test_delivery_guarantees_and_time_limit_order():
    s = Settings(broker_url="redis://127.0.0.1:6379/15", soft_time_limit=100,
                 hard_time_limit=200, visibility_timeout=1000)
    conf = make_celery(s).conf
    assert conf.task_acks_late and conf.task_reject_on_worker_lost
    assert conf.worker_prefetch_multiplier == 1
    assert conf.broker_connection_retry_on_startup
    assert conf.task_ignore_result
    vt = conf.broker_transport_options["visibility_timeout"]
    assert vt > conf.task_time_limit > conf.task_soft_time_limit
    # ours fire first (clean messages), Celery's are the backstop
    assert conf.task_soft_time_limit > s.soft_time_limit
    assert conf.task_time_limit > s.hard_time_limit
    assert conf.task_default_queue == s.celery_queue


def test_task_is_registered_and_eager_run_uses_the_shared_runner(settings, monkeypatch):
    import worker.celery_app as celery_app

    calls = []

    def fake_run(job_id, settings, worker_id=None, exit_on_hard_limit=False):
        calls.append((job_id, exit_on_hard_limit))
        from worker.job_runner import RunOutcome

        return RunOutcome(job_id, "succeeded")

    monkeypatch.setattr("worker.job_runner.run_job", fake_run)
    assert TASK_NAME in celery_app.app.tasks
    job_id = str(uuid.uuid4())
    assert celery_app.run_job.run(job_id) == "succeeded"
    assert calls == [(job_id, False)]


def test_transient_errors_are_retried_simcore_errors_are_not(monkeypatch):
    import pytest
    from celery.exceptions import Retry
    from sqlalchemy.exc import OperationalError

    import worker.celery_app as celery_app

    def db_down(*a, **k):
        raise OperationalError("SELECT 1", {}, Exception("connection refused"))

    monkeypatch.setattr("worker.job_runner.run_job", db_down)
    monkeypatch.setattr(celery_app.run_job, "retry",
                        lambda exc=None, countdown=None: Retry("retry", exc=exc))
    with pytest.raises(Retry):
        celery_app.run_job.run(str(uuid.uuid4()))

    def bug(*a, **k):
        raise KeyError("not transient")

    monkeypatch.setattr("worker.job_runner.run_job", bug)
    with pytest.raises(KeyError):
        celery_app.run_job.run(str(uuid.uuid4()))


def _autogroup_file(tmp_path, nice: int):
    path = tmp_path / "autogroup"
    path.write_text(f"/autogroup-42 nice {nice}\n")
    return path


def test_autogroup_niceness_is_set_only_in_the_workers_own_session(tmp_path, monkeypatch):
    import os

    from worker import celery_app

    path = _autogroup_file(tmp_path, 0)
    monkeypatch.setattr(os, "getsid", lambda pid: 4242)
    monkeypatch.setattr(os, "getppid", lambda: 4242)  # the session leader: the Celery main
    assert celery_app.lower_autogroup_priority(10, str(path)) is True
    assert path.read_text().strip() == "10"
    # a worker started from a shell shares the shell's session: left alone
    path = _autogroup_file(tmp_path, 0)
    monkeypatch.setattr(os, "getppid", lambda: 1)
    assert celery_app.lower_autogroup_priority(10, str(path)) is False
    assert path.read_text().strip().endswith("nice 0")


def test_autogroup_niceness_is_never_lowered(tmp_path, monkeypatch):
    import os

    from worker import celery_app

    path = _autogroup_file(tmp_path, 15)
    monkeypatch.setattr(os, "getsid", lambda pid: os.getpid())
    assert celery_app.lower_autogroup_priority(10, str(path)) is True
    assert path.read_text().strip().endswith("nice 15")
    assert celery_app.lower_autogroup_priority(0, str(path)) is False
    assert celery_app.lower_autogroup_priority(10, str(tmp_path / "missing")) is False
