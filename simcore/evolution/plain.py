"""Plain track for the wear evolution: wheels worn by the product on the rails they run on.

The evolution's scenario names a turnout; for the worn-wheel physics check of
issue 13 the wheels must instead wear on plain line, 60E1 rails at 1:40
inclination, straight or in a constant-radius curve.  :class:`PlainGeometry`
gives a turnout-route-like geometry (``length``, ``curvature``, ``section``,
``suggested_positions``, ``key_points``, ``direction``, ``route``) that
:class:`~simcore.analyses.turnout_pass.RouteAdapter` and
:class:`~simcore.evolution.passes.WornRoute` take, and :func:`plain_evolution`
builds an :class:`~simcore.evolution.loop.Evolution` whose traffic items run on
such routes (one route per item; the rails of each item are their own rails, so
a left and a right curve wear different rails).  Everything else (passes,
Archard/KTH wear [Jendel2002], step control, smoothing, normal removal, table
tolerance) is the evolution's own.

Units SI [m]; curvature > 0 for a curve to the left (:mod:`simcore.dynamics.route`).
"""

from __future__ import annotations

import numpy as np

#: 60E1 at 1:40, the standard plain-line rail inclination [EN13674] (as in
#: simcore.analyses.contact_analysis's plain track).
INCLINATION_1_40 = float(np.arctan(1.0 / 40.0))


class PlainGeometry:
    """Plain track of one rail profile, ``length`` [m]: straight (``radius`` None), one
    constant radius [m] (> 0 a curve to the left), or, with ``knots`` ((s [m], curvature
    [1/m]), ...), the curvature interpolated linearly between the knots (linear
    curvature ramps: clothoid transitions; no cant, as in every route of the
    dynamics).  Sections every ``spacing`` [m] of :meth:`suggested_positions` are all
    the same section, so the tables build one row until the rails wear."""

    direction = "facing"

    def __init__(self, length: float, radius: float | None = None, *, rail: str = "60E1",
                 inclination: float = INCLINATION_1_40, gauge: float = 1.435,
                 name: str = "plain", knots=None):
        from simcore.contact.wheelset import plain_track
        from simcore.profiles.catalogue import get_profile

        self.length = float(length)
        self.kappa = 0.0 if radius is None else 1.0 / float(radius)
        self.knots = None if knots is None else np.asarray(knots, float).reshape(-1, 2)
        self.route = name
        self.key_points: dict = {}
        self._track = plain_track(get_profile(rail), gauge=gauge, inclination=inclination)

    def curvature(self, s):
        s = np.asarray(s, float)
        if self.knots is not None:
            return np.interp(s, self.knots[:, 0], self.knots[:, 1])
        return np.full_like(s, self.kappa)

    def section(self, s: float):
        return self._track

    def suggested_positions(self, spacing: float) -> np.ndarray:
        n = max(2, int(np.ceil(self.length / spacing)) + 1)
        return np.linspace(0.0, self.length, n)


def plain_evolution(case, routes, *, spacing: float | None = None):
    """An :class:`~simcore.evolution.loop.Evolution` of ``case`` (a
    :class:`~simcore.evolution.scenario.WearEvolutionCase`; its turnout only names the
    default vehicle wheels) whose item ``i`` runs on ``routes[i]`` (a
    :class:`PlainGeometry`) from ``case.run_from`` to ``case.run_to``.

    The items share one rail wear map (as a turnout's routes do): a line whose
    wheels run over left and right curves wears both rails' gauge faces, and
    what the tables see of it follows ``step.table_tolerance_mm``.  The scenario still
    checks ``run_from``/``run_to`` against its turnout's length (111.4 m for
    UIC60-760-1:15), which bounds the plain run: a limit of this test-side helper."""
    from simcore.analyses.turnout_pass import RouteAdapter
    from simcore.evolution.loop import Evolution
    from simcore.evolution.passes import RailWear, WornRoute
    from simcore.wear.pass_wear import PassWearOptions

    if len(routes) != len(case.traffic):
        raise ValueError("one plain route per traffic item")
    spacing = case.numerics.section_spacing if spacing is None else float(spacing)
    y = PassWearOptions().rail_grid()
    length = max(g.length for g in routes)
    rail = RailWear.empty(length, case.numerics.rail_ds_bin, y)
    shared: dict = {"applied": None}
    worns = []
    for i, geo in enumerate(routes):
        pc = case.pass_case(i)
        a = 0.0 if pc.run_from is None else pc.run_from
        b = geo.length if pc.run_to is None else pc.run_to
        # the vehicle's wheelbase is short against the margin of 25 m kept here
        worns.append(WornRoute(RouteAdapter(geo, spacing), rail, window=(a - 25.0, b + 1.0),
                               shared=shared))
    return Evolution(case, worns=worns)
