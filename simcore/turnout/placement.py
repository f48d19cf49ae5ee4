"""Where the contact-table sections of a route are placed along ``s``.

The contact tables (:mod:`simcore.contact.track_tables`) hold the rigid
contact geometry at a set of section positions, and the time integration
interpolates linearly in ``s`` between the two sections around the wheel.
That is exact where the rails change linearly along ``s``; where they change
faster (a switch rail that begins at its tip, a stock rail whose offset from
the route's gauge line changes at the toe, a switch rail's planing, a nose
that rises behind its tip, a wing rail that bends away at the knuckle) the
interpolated rails are not the real ones, and a contact computed on them can
be deeper than any real one: a force spike that is a property of the table,
not of the track (issue 8: 15-83 x static load 0.4-0.5 m past the trailing
toe of the seed-004 crossover, where two sections were 0.76 m apart).

:func:`refine_positions` adds sections until, in every interval, the rails'
head geometry at the interval's interior points is the linear interpolation
of the two ends within :data:`INTERPOLATION_TOLERANCE`, or the interval is
:data:`MIN_SECTION_STEP` short.  The geometry compared, per side and per rail
(by name), is

* the gauge point ``Y`` [m] (side frame, outward from the route centreline;
  :func:`simcore.turnout.sections.part_gauge_point`): where a flange meets
  the rail, and
* the top ``Z`` [m] (the highest point of the placed profile, up from the
  top-of-rail plane): where a tread meets it.

A rail present at one end of an interval and not at the other (a rail that
begins or ends: a switch-rail tip, a nose tip, a wing or check rail that
enters the lateral window) is compared on the rails both ends hold; its own
contact is faded in or out over the interval
(``simcore.dynamics.kernels.lookup_faded``), whose length the neighbouring
rails' geometry then bounds (0.1-0.46 m at the catalogue switch toes, 0.02 m
at the nose tips from the design's grid).  Halving such intervals down to
:data:`MIN_SECTION_STEP` (:data:`RAIL_ENDS_REFINED`) was tried and measured
worse: see there.

So the spacing is derived from the geometry: near a rail whose head changes
at a rate ``g'' `` [1/m] (second derivative of ``Y`` or ``Z`` along ``s``)
the interval is about ``sqrt(8 tol / g'')`` (linear interpolation error
``h^2 g'' / 8``), and never below ``MIN_SECTION_STEP``.  The
rule adds to the positions the route suggests (a uniform largest spacing and
the design-based dense stretches of :mod:`simcore.turnout.sections`); it
never removes one.
"""

from __future__ import annotations

import numpy as np

#: Largest error [m] of the linear interpolation, between two neighbouring
#: sections, of a rail's gauge-point ``Y`` or top ``Z`` at the interval's
#: interior check points.  0.05 mm: the lateral grid of the contact tables
#: (481 points over +-12 mm) and below the Hertz penetration of a static wheel
#: load (hertz_exact with wheel radius 0.46 m on a 0.3 m rail crown, transverse
#: wheel curvature neglected: 0.062 mm at 45 kN, 0.075 mm at 60 kN, 0.115 mm at
#: 115 kN), so that the interpolated rail cannot add a penetration comparable
#: to the real one (a tolerance chosen, not tuned).
INTERPOLATION_TOLERANCE = 0.05e-3

#: Shortest section interval [m] the refinement makes (a kink of a rail's
#: head cannot make it halve forever; with RAIL_ENDS_REFINED it would be the
#: fade length at a rail that begins or ends).  0.02 m, the spacing the
#: catalogue turnouts already use from the knuckle to past the nose tip.
MIN_SECTION_STEP = 0.02

#: Halve an interval whose ends hold different rails (a rail that begins or
#: ends) down to MIN_SECTION_STEP.  Off: measured, a switch-rail tip that ends
#: within 0.02 m in a trailing move drops a loaded flange contact at once (the
#: 1:15 diverging trailing pass at 40 km/h then derails 0.41 m past the toe,
#: and runs through with the design's 0.9 m interval); such an interval is
#: refined only by the interpolation of the rails that both ends hold, and the
#: kernel's fade of the rail spans it.
RAIL_ENDS_REFINED = False

#: Interior points of an interval (fractions of its length) at which the
#: interpolation is checked: a quarter point on either side of the midpoint
#: as well, so that a feature off the midpoint is not missed.
CHECK_FRACTIONS = (0.25, 0.5, 0.75)

#: Lateral window [m] (side frame) of the rails that matter: from 0.2 m inside
#: the nominal running edge to 0.2 m outside it.  Rails beyond (the other
#: route's rails) never reach a wheel of this route.
WINDOW = 0.2


def head_features(track, gauge_half: float) -> dict:
    """``{(side, rail name, occurrence): (gauge point Y, top Z)}`` [m] of a section's
    vertical-contact rails within :data:`WINDOW` of the running edge."""
    from simcore.turnout.sections import part_gauge_point, placed_points

    out = {}
    for side_name, side in (("left", track.left), ("right", track.right)):
        seen: dict = {}
        for part in side.parts:
            if part.search != "vertical":
                continue
            y_gp = part_gauge_point(part)
            if abs(y_gp - gauge_half) > WINDOW:
                continue
            _, z = placed_points(part)
            n = seen.get(part.name, 0)
            seen[part.name] = n + 1
            out[(side_name, part.name, n)] = (float(y_gp), float(np.max(z)))
    return out


def interpolation_error(fa: dict, fb: dict, fm: dict, frac: float) -> float:
    """Largest difference [m] between the features ``fm`` of a section at fraction
    ``frac`` of an interval and the linear interpolation of its ends ``fa``,
    ``fb``, over the rails all three hold (``inf`` when they differ and
    :data:`RAIL_ENDS_REFINED` is set)."""
    if RAIL_ENDS_REFINED and (fa.keys() != fb.keys() or fa.keys() != fm.keys()):
        return float("inf")
    err = 0.0
    for k in fa.keys() & fb.keys() & fm.keys():
        (ya, za), (yb, zb), (ym, zm) = fa[k], fb[k], fm[k]
        err = max(err, abs(ym - (ya + frac * (yb - ya))), abs(zm - (za + frac * (zb - za))))
    return err


def refine_positions(section, positions, gauge_half: float, *,
                     tolerance: float = INTERPOLATION_TOLERANCE,
                     min_step: float = MIN_SECTION_STEP, lo: float | None = None,
                     hi: float | None = None) -> np.ndarray:
    """Positions [m] with sections added where the rails change faster than linearly.

    Parameters
    ----------
    section : callable
        ``section(s) -> simcore.contact.wheelset.Track`` (base coordinates).
    positions : array_like
        Increasing positions [m] to start from; all are kept.
    gauge_half : float
        Half the nominal gauge [m] (the side frame's running edge).
    tolerance : float
        :data:`INTERPOLATION_TOLERANCE` [m].
    min_step : float
        :data:`MIN_SECTION_STEP` [m]: an interval this short is not halved.
    lo, hi : float, optional
        Only intervals overlapping ``lo .. hi`` [m] are checked (the stretch
        where the rails can change; plain track elsewhere).

    Returns
    -------
    ndarray
        Increasing, unique positions (rounded to 1 nm).

    Every returned interval of length above ``min_step`` inside ``lo .. hi`` has
    the rails' gauge points and tops at its :data:`CHECK_FRACTIONS` points
    within ``tolerance`` of the linear interpolation of its ends (tested in
    ``tests/turnout/test_section_placement.py``).
    """
    s = np.unique(np.round(np.asarray(positions, float), 9))
    lo = float(s[0]) if lo is None else float(lo)
    hi = float(s[-1]) if hi is None else float(hi)
    memo: dict = {}

    def feat(x: float) -> dict:
        key = round(x, 9)
        if key not in memo:
            memo[key] = head_features(section(key), gauge_half)
        return memo[key]

    out = [float(s[0])]
    stack = [(float(a), float(b)) for a, b in zip(s[:-1], s[1:])][::-1]
    while stack:
        a, b = stack.pop()
        if b - a > min_step and b >= lo and a <= hi:
            fa, fb = feat(a), feat(b)
            bad = any(interpolation_error(fa, fb, feat(a + f * (b - a)), f) > tolerance
                      for f in CHECK_FRACTIONS)
            if bad:
                m = round(0.5 * (a + b), 9)
                stack.append((m, b))
                stack.append((a, m))
                continue
        out.append(b)
    return np.unique(np.round(np.asarray(out), 9))


def max_interpolation_error(section, positions, gauge_half: float, lo: float, hi: float,
                            min_step: float = MIN_SECTION_STEP,
                            fractions=CHECK_FRACTIONS) -> tuple[float, float]:
    """Largest interpolation error [m] over the intervals of ``positions`` longer
    than ``min_step`` in ``lo .. hi`` at ``fractions``, and where [m] (for tests and
    diagnosis; ``inf`` where the rails differ)."""
    worst, where = 0.0, float("nan")
    s = np.asarray(positions, float)
    for a, b in zip(s[:-1], s[1:]):
        if b - a <= min_step + 1e-12 or b < lo or a > hi:
            continue
        fa, fb = (head_features(section(x), gauge_half) for x in (a, b))
        for f in fractions:
            e = interpolation_error(fa, fb, head_features(section(a + f * (b - a)), gauge_half), f)
            if e > worst:
                worst, where = e, a + f * (b - a)
    return worst, where
