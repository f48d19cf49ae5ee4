"""Feature-aligned interpolation of cross-section polylines and part splitting.

Two sampled cross-sections of a rail are interpolated *piecewise between
corresponding features* (edges, faces, part ends), not point by point in
``y``: each polyline is cut at its feature points (arc-length positions),
every piece is resampled uniformly in arc length with the same number of
points in both sections, and the points are blended linearly.  An edge at
``y_a`` in one section and ``y_b`` in the other then lies at
``(1 - t) y_a + t y_b``; pointwise interpolation of ``z(y)`` would instead
give two half-height steps (a smeared edge).  CONTACT's slice interpolation
works the same way between its ``S_F`` feature positions (Vollebregt,
CONTACT user guide, slices); this is an independent implementation.

Features used when a file gives none (:func:`auto_features`): the ends of
the part and the points where the polyline's direction crosses 45 degrees
(the top edges of gauge faces, flanks and noses).  When both sections have
the same number of them they correspond in order.  Otherwise
(:func:`match_features`) they are paired by lateral position: the rule is
that *where both sections have the part, the interpolated section lies
between them* (no invented hollow or bump).  So a section whose part
reaches beyond the other's end (laterally, or down a face the other stops
at) is cut at its point nearest that end (the cut pairs with the end, and
its overhang shrinks onto the other's end point as ``t`` goes to the other
section), and inner features pair only
with a feature of the same kind (turning steep or turning shallow) within
:data:`FEATURE_MATCH_TOL` laterally, in order; unpaired features are not
used.  Pairing the part's ends alone instead (the earlier fallback) maps
arc-length fractions of two parts of different extent onto each other: on
the measured UK crossing (Crossing_116 to _117, the nose's width 189 ->
74 mm where the V's second leg leaves the part) it put the top of one on the
gauge face of the other, a 0.4 mm hollow at mid-interval (C).
"""

from __future__ import annotations

import numpy as np

#: Default arc-length spacing of interpolated polylines [m].
RESAMPLE_STEP = 0.1e-3
#: A part split is made where the profile is deeper than this below its top [m].
GROOVE_DEPTH = 0.035
#: ... or where two consecutive points are farther apart than this [m].
MAX_POINT_GAP = 0.005
#: Largest lateral distance [m] of two inner features paired, and largest
#: distance of two part ends paired as they are, between sections whose
#: feature counts differ (U: a crossing leg moves about 2 mm laterally per
#: 17.65 mm slice spacing at 1:9.25; distinct features of one part are 2-3 mm
#: apart at least, and only features of the same kind pair).
FEATURE_MATCH_TOL = 0.003


def arc_length(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Cumulative arc length [m] along a polyline, starting at 0."""
    d = np.hypot(np.diff(y), np.diff(z))
    return np.concatenate([[0.0], np.cumsum(d)])


def auto_features(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Arc-length positions [m] of the features of a polyline: both ends and
    every point where the segment direction crosses 45 degrees."""
    s = arc_length(y, z)
    if s[-1] <= 0:
        return np.array([0.0, 0.0])
    dy = np.diff(y)
    dz = np.diff(z)
    steep = np.abs(dz) > np.abs(dy)
    cross = np.flatnonzero(steep[1:] != steep[:-1]) + 1  # point index where it changes
    inner = s[cross]
    return np.concatenate([[0.0], inner, [s[-1]]])


def _feature_kinds(y, z, s, f):
    """+1 where the polyline turns steep at arc position ``f``, -1 where it turns
    shallow (direction before/after the point, sampled 1e-5 m either side)."""
    eps = 1e-5
    out = []
    for q in f:
        q0, q1 = max(q - eps, 0.0), min(q + eps, s[-1])
        dy0 = np.interp(q, s, y) - np.interp(q0, s, y)
        dz0 = np.interp(q, s, z) - np.interp(q0, s, z)
        dy1 = np.interp(q1, s, y) - np.interp(q, s, y)
        dz1 = np.interp(q1, s, z) - np.interp(q, s, z)
        steep0, steep1 = abs(dz0) > abs(dy0), abs(dz1) > abs(dy1)
        out.append(0 if steep0 == steep1 else (1 if steep1 else -1))
    return np.array(out)


def _nearest_arc(y, z, s, p) -> tuple[float, float]:
    """Arc position [m] of the point of the polyline nearest to point ``p = (y, z)``,
    and its distance [m]."""
    dy, dz = np.diff(y), np.diff(z)
    l2 = dy * dy + dz * dz
    w = np.clip(((p[0] - y[:-1]) * dy + (p[1] - z[:-1]) * dz) / np.where(l2 > 0, l2, 1.0),
                0.0, 1.0)
    d = np.hypot(y[:-1] + w * dy - p[0], z[:-1] + w * dz - p[1])
    i = int(np.argmin(d))
    return float(s[i] + w[i] * (s[i + 1] - s[i])), float(d[i])


def match_features(ya, za, yb, zb, tol: float = FEATURE_MATCH_TOL):
    """Corresponding arc-length features [m] of two polylines with different
    automatic feature sets (see the module docstring for the rule).

    Both polylines run in the same direction with ``y`` [m] rising overall
    (gauge side first).  Returns ``(fa, fb)``, same length, non-decreasing,
    from 0 to each polyline's length; a zero-length piece in one is the other's
    overhang beyond its end.
    """
    ya, za, yb, zb = (np.asarray(v, dtype=float) for v in (ya, za, yb, zb))
    sa, sb = arc_length(ya, za), arc_length(yb, zb)
    # common extent: where the two ends are apart, the end that lies nearer the
    # other polyline is the shorter part's; the other is cut at its nearest point
    a0 = b0 = 0.0
    a1, b1 = float(sa[-1]), float(sb[-1])
    for ia, ib in ((0, 0), (-1, -1)):
        if np.hypot(ya[ia] - yb[ib], za[ia] - zb[ib]) <= tol:
            continue
        qa, da = _nearest_arc(ya, za, sa, (yb[ib], zb[ib]))
        qb, db = _nearest_arc(yb, zb, sb, (ya[ia], za[ia]))
        if da <= db:
            a0, a1 = (qa, a1) if ia == 0 else (a0, qa)
        else:
            b0, b1 = (qb, b1) if ib == 0 else (b0, qb)
    if a1 <= a0 or b1 <= b0:  # no lateral overlap: the ends alone
        return np.array([0.0, sa[-1]]), np.array([0.0, sb[-1]])
    fa, fb = auto_features(ya, za)[1:-1], auto_features(yb, zb)[1:-1]
    margin = 1e-6
    fa = fa[(fa > a0 + margin) & (fa < a1 - margin)]
    fb = fb[(fb > b0 + margin) & (fb < b1 - margin)]
    ka, kb = _feature_kinds(ya, za, sa, fa), _feature_kinds(yb, zb, sb, fb)
    yfa, yfb = np.interp(fa, sa, ya), np.interp(fb, sb, yb)
    pa, pb = [a0], [b0]
    i = j = 0
    while i < len(fa) and j < len(fb):
        if abs(yfa[i] - yfb[j]) <= tol and ka[i] == kb[j]:
            pa.append(float(fa[i]))
            pb.append(float(fb[j]))
            i += 1
            j += 1
        elif yfa[i] < yfb[j]:
            i += 1
        else:
            j += 1
    pa.append(a1)
    pb.append(b1)
    if a0 > 0 or b0 > 0:
        pa.insert(0, 0.0)
        pb.insert(0, 0.0)
    if a1 < sa[-1] or b1 < sb[-1]:
        pa.append(float(sa[-1]))
        pb.append(float(sb[-1]))
    return np.array(pa), np.array(pb)


def resample_pieces(y, z, features, counts):
    """Points of ``(y, z)`` at ``counts[k] + 1`` uniform arc-length positions on each
    piece ``[features[k], features[k+1]]`` (shared end points once)."""
    s = arc_length(y, z)
    f = np.clip(np.asarray(features, dtype=float), 0.0, s[-1])
    pos = [np.array([f[0]])]
    for k, n in enumerate(counts):
        pos.append(np.linspace(f[k], f[k + 1], int(n) + 1)[1:])
    q = np.concatenate(pos)
    return np.interp(q, s, y), np.interp(q, s, z)


def interpolate_polylines(ya, za, yb, zb, t: float, fa=None, fb=None,
                          step: float = RESAMPLE_STEP):
    """Blend two polylines: ``(1 - t) a + t b`` with corresponding features aligned.

    Parameters
    ----------
    ya, za, yb, zb : numpy.ndarray [m]
        The two polylines (same orientation, e.g. gauge side first).
    t : float
        0 gives ``a``, 1 gives ``b``.
    fa, fb : array_like, optional
        Arc-length positions [m] of corresponding features in ``a`` and ``b``
        (same count, increasing, first 0 and last the polyline length).
        Default: :func:`auto_features` when their counts agree, else
        :func:`match_features`.
    step : float [m]
        Arc-length spacing of the result (at least 2 points per piece).

    Returns
    -------
    y, z : numpy.ndarray [m]
    """
    ya, za, yb, zb = (np.asarray(v, dtype=float) for v in (ya, za, yb, zb))
    if fa is None or fb is None:
        fa = auto_features(ya, za)
        fb = auto_features(yb, zb)
        if len(fa) != len(fb):
            fa, fb = match_features(ya, za, yb, zb)
    fa = np.asarray(fa, dtype=float)
    fb = np.asarray(fb, dtype=float)
    if len(fa) != len(fb) or len(fa) < 2:
        raise ValueError("feature lists must have the same length (>= 2)")
    pieces = np.maximum(np.diff(fa), np.diff(fb))
    counts = np.maximum(2, np.ceil(pieces / step)).astype(int)
    pya, pza = resample_pieces(ya, za, fa, counts)
    pyb, pzb = resample_pieces(yb, zb, fb, counts)
    return (1.0 - t) * pya + t * pyb, (1.0 - t) * pza + t * pzb


def split_parts(y: np.ndarray, z: np.ndarray, *, groove_depth: float = GROOVE_DEPTH,
                max_gap: float = MAX_POINT_GAP, min_points: int = 5, min_width: float = 1e-3):
    """Split one cross-section polyline into separate rails ("parts").

    A part ends where the polyline goes deeper than ``groove_depth`` below the
    highest point of the whole section (the bottom of a flangeway between
    nose and wing rail, 40..55 mm deep in the UK crossing slices; a wheel
    flange reaches about 30 mm below the top) or where two consecutive points
    are more than ``max_gap`` apart (two rails in one file).

    Returns
    -------
    list of (int, int)
        ``(start, stop)`` index ranges of the parts, in the original order;
        parts with fewer than ``min_points`` points or narrower than
        ``min_width`` are dropped.
    """
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    keep = z >= z.max() - groove_depth
    gap = np.hypot(np.diff(y), np.diff(z)) > max_gap
    parts = []
    start = None
    n = len(y)
    for i in range(n):
        if keep[i] and start is None:
            start = i
        end_here = (not keep[i]) or (i < n - 1 and gap[i]) or i == n - 1
        if start is not None and end_here:
            stop = i + 1 if keep[i] else i
            if stop - start >= min_points and np.ptp(y[start:stop]) >= min_width:
                parts.append((start, stop))
            start = None
    return parts
