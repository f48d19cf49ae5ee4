"""Exception types raised by simcore.

Every error a user can cause derives from :class:`SimcoreError`, so callers
(CLI, API, worker) can turn it into a clear message without a traceback.
"""

from __future__ import annotations

__all__ = ["Cancelled", "CatalogueDataError", "ContactError", "DerailmentError",
           "DivergenceError", "LocatedError", "OffTableError", "ProfileError", "ScenarioError",
           "SimcoreError", "StudyError", "TurnoutDataError", "TurnoutError", "VehicleDataError",
           "VehicleError", "WearInputError"]


class SimcoreError(Exception):
    """Base class of all errors caused by inputs to simcore.

    Attributes
    ----------
    partial : AnalysisResult or None
        What a computation produced before it failed or was cancelled (its
        summary has ``partial = True``), when it has anything to show; the
        job service stores it, marked partial.
    """

    partial = None


class LocatedError(SimcoreError):
    """An input error that can name its file and line: ``"<source>, line <n>: <problem>"``.

    Parameters
    ----------
    problem : str
        What is wrong, in words a user understands.
    source : str, optional
        File name (or other origin) of the input.
    line : int, optional
        1-based line number in that file, where the problem is tied to a line.
    """

    def __init__(self, problem: str, source: str | None = None, line: int | None = None):
        self.problem = problem
        self.source = source
        self.line = line
        where = ""
        if source:
            where = f"{source}"
            if line is not None:
                where += f", line {line}"
            where += ": "
        super().__init__(f"{where}{problem}")


class ProfileError(LocatedError):
    """A wheel or rail profile cannot be read or used (``problem``, ``source``
    and ``line`` as in :class:`LocatedError`)."""


class ContactError(SimcoreError):
    """A contact geometry problem has no valid solution (e.g. the wheel is
    beyond the flange clearance and climbs off the rail)."""


class ScenarioError(SimcoreError):
    """A scenario is well-formed but cannot be run (inconsistent inputs)."""


class Cancelled(SimcoreError):
    """Raised inside a computation when ``should_stop()`` returned True."""


class DivergenceError(SimcoreError):
    """The time integration failed: NaN, runaway displacement.

    Attributes
    ----------
    position : float
        Distance along the route [m] where it happened.
    state : dict
        A snapshot of the state at that moment.
    """

    def __init__(self, message: str, position: float | None = None, state: dict | None = None):
        self.position = position
        self.state = state or {}
        super().__init__(message)


class DerailmentError(DivergenceError):
    """A wheel lifted beyond the flange height: derailment indicated."""


# --------------------------------------------------------------------------
# Errors of one layer each (defined here so that every simcore error lives in
# one module; the layers re-export them where they were defined before).
# --------------------------------------------------------------------------

class WearInputError(SimcoreError):
    """An input to a wear or damage law is invalid (wrong shape, NaN, negative
    dissipated energy, energy without contact area, unknown option...).

    Raised by every function of :mod:`simcore.wear`.
    """


class TurnoutError(LocatedError):
    """A turnout design, layout or slice geometry cannot be built or used
    (``problem``, ``source`` such as the ``.slcs`` file, and ``line`` as in
    :class:`~simcore.errors.LocatedError`)."""




class VehicleError(SimcoreError, ValueError):
    """A catalogue vehicle or load state does not exist, or a vehicle cannot
    be held in static equilibrium by its connections."""


class CatalogueDataError(SimcoreError):
    """A catalogue data file fails validation: ``"<file>: <field>: <reason>"``.

    The shared shape of :class:`TurnoutDataError` and :class:`VehicleDataError`
    (each also derives from its layer's error, which decides how the message
    is passed on: :meth:`_message_args`).

    Attributes
    ----------
    file : str
        File name of the data file.
    field : str
        Dotted path of the field inside the file (``design.lead_radius``,
        ``load_states[0].model.bodies[2].mass``).
    reason : str
    """

    def __init__(self, file: str, field: str, reason: str):
        self.file, self.field, self.reason = file, field, reason
        super().__init__(*self._message_args())

    def _message_args(self) -> tuple:
        return (f"{self.file}: {self.field}: {self.reason}",)


class TurnoutDataError(CatalogueDataError, TurnoutError):
    """A turnout catalogue data file (``simcore/turnout/data/*.json``) fails
    validation; the message names the file, the field and the reason
    (attributes of :class:`CatalogueDataError`)."""

    def _message_args(self) -> tuple:
        # a LocatedError: the file is its source, "field: reason" its problem
        return (f"{self.field}: {self.reason}", self.file)


class VehicleDataError(CatalogueDataError, VehicleError):
    """A vehicle catalogue data file (``simcore/vehicle/data/*.json``) fails
    validation; the message names the file, the field and the reason
    (attributes of :class:`CatalogueDataError`)."""


class StudyError(SimcoreError):
    """A study definition that cannot be expanded or run.

    Attributes
    ----------
    errors : list of (loc, reason)
        ``loc`` is a tuple path into the study definition (e.g.
        ``("axes", 1, "path")``), ``reason`` a sentence.
    """

    def __init__(self, errors: list[tuple[tuple, str]]):
        self.errors = list(errors)
        text = "; ".join(f"{_dotted(loc)}: {reason}" for loc, reason in self.errors[:5])
        more = len(self.errors) - 5
        super().__init__(text + (f" (and {more} more)" if more > 0 else ""))


def _dotted(loc: tuple) -> str:
    """``("axes", 1, "path")`` -> ``"axes[1].path"`` (``"study"`` when empty)."""
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out or "study"


class OffTableError(DivergenceError):
    """A wheelset left the lateral range of the contact tables: the model's
    range, not a derailment.

    Raised where a table lookup falls outside the tabulated lateral shifts
    (``-table_half_width .. +table_half_width``).  It is distinct from
    :class:`DerailmentError` (judged by the EN 14363 criteria): the wheel may
    still be on the rail, but the contact geometry there was not tabulated.

    Attributes
    ----------
    lateral_shift : float
        The wheelset's lateral shift relative to the route [m].
    table_half_width : float
        The tables' half-width [m].
    position : float
        Distance along the route (the model's ``s``) [m].
    x_from_turnout_start : float or None
        The same position measured from the turnout start [m], when known.
    wheelset : int or None
        1-based wheelset number, when known.
    """

    def __init__(self, lateral_shift: float, table_half_width: float, position: float,
                 x_from_turnout_start: float | None = None, wheelset: int | None = None,
                 state: dict | None = None):
        self.lateral_shift = float(lateral_shift)
        self.table_half_width = float(table_half_width)
        self.x_from_turnout_start = (None if x_from_turnout_start is None
                                     else float(x_from_turnout_start))
        self.wheelset = wheelset
        super().__init__(self._message(position), position, state)

    def _message(self, position: float) -> str:
        who = f"wheelset {self.wheelset}" if self.wheelset is not None else "a wheelset"
        where = f"s = {position:.2f} m"
        if self.x_from_turnout_start is not None:
            where += f" (x = {self.x_from_turnout_start:.2f} m from the turnout start)"
        return (f"outside the contact table at {where}: {who} moved "
                f"{self.lateral_shift * 1e3:+.1f} mm laterally, beyond the table's "
                f"+-{self.table_half_width * 1e3:.1f} mm; this is the model's range, not a "
                "derailment: widen numerics.table_half_width (or leave it unset so that it "
                "follows the flangeways), or check the wheel and rail profiles")

    def locate(self, x_from_turnout_start: float) -> "OffTableError":
        """Add the position from the turnout start [m] to the message."""
        self.x_from_turnout_start = float(x_from_turnout_start)
        self.args = (self._message(self.position),)
        return self
