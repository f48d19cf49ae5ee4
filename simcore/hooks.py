"""Progress and cancellation hooks of long computations (ground level of simcore).

Every layer that runs long (contact tables, time integration, job kinds,
studies) takes two optional callables:

``on_progress(fraction, stage)``
    called with ``0 <= fraction <= 1`` and a short stage name;
``should_stop()``
    polled between pieces of work; when it returns True the computation
    raises :class:`simcore.errors.Cancelled` (through :func:`checkpoint`).

simcore never knows whether it runs under Celery, a process pool or the CLI.
"""

from __future__ import annotations

from typing import Callable

from simcore.errors import Cancelled

__all__ = ["ProgressHook", "StopHook", "checkpoint"]

ProgressHook = Callable[[float, str], None]
StopHook = Callable[[], bool]


def checkpoint(should_stop: StopHook | None) -> None:
    """Raise :class:`simcore.errors.Cancelled` if ``should_stop()`` says so."""
    if should_stop is not None and should_stop():
        raise Cancelled("cancelled on request")
