"""Multi-point contact geometry between a wheelset and the rails.

Method: contact locus (Wang 1984; Vollebregt 2020, VSD 60(4) "Detailed
wheel/rail geometry processing using the planar contact approach", §3).
The wheel is a family of circles, one per lateral profile sample ``S_j``
(radius ``r_j = r0 - z_w(S_j)``).  For a yawed and rolled wheelset each
circle's candidate contact point is where the circle is tangent to a plane
containing the rail direction ``x`` and the local rail slope; with
``tan(theta) = Z_r' sin(psi) / (cos(phi) + Z_r' cos(psi) sin(phi))`` it lies
ahead of (``theta > 0``) or behind the axle.  The vertical gap of circle ``j``
is ``g_j = Z_P - Z_rail(Y_P)``; every local minimum of ``g_j`` over ``j`` is a
candidate contact, on each rail part separately, so tread and flange contact
on one rail, or contact on a stock and a switch rail, come out as separate
candidates.  Check rails are searched laterally (gap along ``Y`` against the
flange back face, roll included, yaw neglected).

All computations are vectorised over many wheelset positions (leading axis
``P``) and over the wheel circles (axis ``J``), in the side frame of
:mod:`simcore.contact.wheelset`.

Two candidates on the same rail part are distinct patches when the gap
between them rises by more than the smaller of the approach (penetration)
and :data:`MERGE_RIDGE` above the shallower one; otherwise they merge
(the deeper survives).  The ridge height is kept with each candidate so that
the elastic solver can apply the rule with the actual approach
(:func:`simcore.contact.elastic.merge_connected`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from simcore.errors import ContactError
from simcore.profiles.profile import Profile
from simcore.profiles.surface import make_surface
from simcore.contact.wheelset import WHEEL_SEARCH_STEP, RailPart, Track, Wheel, Wheelset

#: Candidates per rail part and wheel kept by the search.
CANDIDATES_PER_PART = 3
#: Only minima within this gap of the deepest one on the side are kept [m].
GAP_WINDOW = 5e-3
#: Two minima whose separating ridge is lower than this merge into one [m].
MERGE_RIDGE = 1e-6
#: Convergence tolerance of the rigid (both wheels touching) solution [m].
RIGID_TOL = 1e-10
#: A contact past the steepest flange point where the flange slope is below
#: this angle means the wheel rides on its flange tip [deg].
FLANGE_CLIMB_ANGLE = 30.0
#: Bracket of wheelset roll searched by the rigid solution [rad].
ROLL_BRACKET = 0.08

SIDES = ("left", "right")


@dataclass
class WheelCircles:
    """Wheel profile samples prepared for the search (all arrays (J,))."""

    S: np.ndarray      # lateral coordinate on the wheel [m]
    z: np.ndarray      # profile height, own frame [m]
    dz: np.ndarray     # profile slope [-]
    d2z: np.ndarray    # profile second derivative [1/m]
    r: np.ndarray      # circle radius [m]
    A: np.ndarray      # axle coordinate of the circle from the wheelset centre [m]
    S_limit: float     # contact beyond this S (toward the flange tip) means the wheel climbed [m]
    back: tuple | None  # (z grid, S_min(z)) of the flange back, for lateral search

    @classmethod
    def from_wheel(cls, wheel: Wheel, a0: float, step: float = WHEEL_SEARCH_STEP):
        S, z, dz, d2z = wheel.samples(step)
        r = wheel.radius - z
        # Climbing limit: a prescribed shift may push the wheel up its flange
        # (the contact then slides from the flange face toward the tip, as in
        # the Manchester benchmark beyond 6.5 mm).  Once the contact has passed
        # the steepest flange point and reached the part of the tip arc whose
        # slope is down to FLANGE_CLIMB_ANGLE, the wheel rides on its flange
        # tip: the geometry is no longer that of a guided wheel.
        flange = np.flatnonzero(S < 0)
        S_limit = float(S[0])
        if flange.size:
            tip = flange[np.argmin(z[flange])]
            steep = flange[np.argmax(dz[flange])]
            if steep > tip:
                arc = np.arange(tip, steep + 1)
                over = arc[np.degrees(np.arctan(dz[arc])) >= FLANGE_CLIMB_ANGLE]
                S_limit = float(S[over[0]]) if over.size else float(S[tip])
        back = _flange_back(wheel)
        return cls(S, z, dz, d2z, r, a0 + S, S_limit, back)


def _flange_back(wheel: Wheel):
    """The flange's back side as ``S_min(z)``: (z grid [m], S [m]) or None."""
    s = wheel.surface
    ok = np.isfinite(s.z)
    if not ok.any():
        return None
    y = s.y[ok]
    z = s.z[ok]
    jt = int(np.argmin(z))  # flange tip
    if jt < 3:
        return None
    # The back side runs from the tip toward smaller S; as a graph S(z) it is
    # the profile read from the tip backward.
    zb, Sb = z[: jt + 1][::-1], y[: jt + 1][::-1]
    keep = np.concatenate([[True], np.diff(zb) > 0])
    zb, Sb = zb[keep], Sb[keep]
    if zb.size < 3:
        return None
    return zb, Sb


def parabolic_minimum(gm, g0, gp):
    """Sub-grid minimum of a sampled function through three samples.

    Returns ``(t, g)``: the offset of the vertex from the middle sample in
    sample spacings (clipped to +-0.5) and the value there (never above
    ``g0``).  Used identically by the roll solution and the candidate
    extraction, so both agree on the touching gap.
    """
    c = gm - 2.0 * g0 + gp
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(np.isfinite(c) & (c > 0), 0.5 * (gm - gp) / c, 0.0)
    t = np.clip(np.nan_to_num(t), -0.5, 0.5)
    g = g0 - 0.25 * np.nan_to_num(gm - gp) * t
    g = np.where(np.isfinite(g) & (g <= g0), g, g0)
    return t, g


@dataclass
class GapField:
    """Gaps of every wheel circle against one rail part, shape (P, J).

    ``X``, ``Z``, ``slope`` and ``d2`` may be None when the field is
    ``lazy``: then :meth:`at` computes them only where asked (the extraction
    needs them at a few circles per row, not at all of them).  ``Y`` may be None
    too when ``y_lazy`` holds the positions and the roll's cosine and sine the
    field was computed with (:meth:`Y_at`; the table build, issue 12).
    ``minima``: ``(K, window, idx)``, the :func:`_local_minima` of ``gap``,
    found while the field was computed (None: not computed).
    """

    gap: np.ndarray
    X: np.ndarray | None
    Y: np.ndarray | None
    Z: np.ndarray | None
    slope: np.ndarray | None   # rail slope dZ/dY at the contact point [-]
    d2: np.ndarray | None      # rail d2Z/dY2 [1/m]
    lazy: tuple | None = None  # (circles, part, zc, phi) of a zero-yaw field
    y_lazy: tuple | None = None  # (y, cos(phi), sin(phi)), (P,) each, when Y is None
    minima: tuple | None = None

    def Y_at(self, rows, j):
        """``Y`` at circle indices ``j`` of ``rows`` (broadcast): stored, or
        ``y + A_j cos(phi) + r_j sin(phi)`` from :attr:`y_lazy`, the same
        operations in the same order as the field's kernel (so the same bits)."""
        if self.Y is not None:
            return self.Y[rows, j]
        y, cf, sf = self.y_lazy
        circles = self.lazy[0]
        return y[rows] + circles.A[j] * cf[rows] + circles.r[j] * sf[rows]

    def at(self, name: str, rows, j):
        """Field ``name`` at circle indices ``j`` of ``rows`` (broadcast)."""
        if name == "Y":
            return self.Y_at(rows, j)
        arr = getattr(self, name)
        if arr is not None:
            return arr[rows, j]
        circles, part, zc, phi = self.lazy
        if name == "X":
            return np.zeros(np.broadcast(rows, j).shape)
        if name == "Z":
            return zc[rows] + circles.A[j] * np.sin(phi[rows]) - circles.r[j] * np.cos(phi[rows])
        _, dz, d2z = part.surface.sample(self.Y_at(rows, j))
        return dz if name == "slope" else d2z


def vertical_gaps(circles: WheelCircles, part: RailPart, y, zc, phi, psi, n_iter: int = 2,
                  full: bool = True, keep_Y: bool = True):
    """Vertical gaps of all wheel circles against a rail part (contact locus).

    Parameters
    ----------
    circles : WheelCircles
    part : RailPart
    y, zc, phi, psi : numpy.ndarray, shape (P,)
        Wheelset lateral position [m] (side frame, outward), height of its
        centre above the top-of-rail plane [m], roll [rad] and yaw [rad],
        all in the side frame.
    n_iter : int
        Fixed-point iterations for the contact-locus angle (only with yaw).
    full : bool
        False returns only ``gap`` and ``Y`` (the other fields None): the
        cheap path used while solving for roll.
    keep_Y : bool
        False (zero yaw only): ``Y`` is not stored but computed where asked
        (:meth:`GapField.Y_at`), and the field carries its local minima
        (:attr:`GapField.minima`): the table build's path (issue 12).

    Returns
    -------
    GapField
    """
    if full and not bool(np.any(np.asarray(psi) != 0)):
        return _vertical_gaps_no_yaw(circles, part, y, zc, phi, keep_Y=keep_Y)
    y = np.asarray(y, float)[:, None]
    zc = np.asarray(zc, float)[:, None]
    phi = np.asarray(phi, float)[:, None]
    psi = np.asarray(psi, float)[:, None]
    A = circles.A[None, :]
    r = circles.r[None, :]
    cf, sf = np.cos(phi), np.sin(phi)
    cp, sp = np.cos(psi), np.sin(psi)
    Cy = y + A * (cp * cf)
    Cz = zc + A * sf
    surf = part.surface
    if bool(np.any(psi != 0)):
        st = np.zeros(1)
        ct = np.ones(1)
        for _ in range(n_iter):
            Y = Cy + r * (st * sp + ct * (cp * sf))
            dZr = np.nan_to_num(surf.sample(Y)[1])
            theta = np.arctan(dZr * sp / (cf + dZr * cp * sf))
            st, ct = np.sin(theta), np.cos(theta)
        Y = Cy + r * (st * sp + ct * (cp * sf))
    else:
        st, ct = 0.0, 1.0
        Y = Cy + r * (cp * sf)
    Z = Cz - r * (ct * cf)
    if full:
        Zr, dZr, d2Zr = surf.sample(Y)
    else:
        Zr = surf.height(Y)
    gap = Z - Zr
    gap[~np.isfinite(gap)] = np.inf
    if not full:
        return GapField(gap, None, Y, None, None, None)
    X = -A * (sp * cf) + r * (st * cp - ct * (sp * sf))
    return GapField(gap, np.broadcast_to(X, gap.shape), Y, Z, dZr, d2Zr)


def _writable(a) -> np.ndarray:
    """``a`` as a C-contiguous, writable float64 array (copied only if needed)."""
    a = np.ascontiguousarray(a, float)
    return a if a.flags.writeable else a.copy()


def _vertical_gaps_no_yaw(circles: WheelCircles, part: RailPart, y, zc, phi,
                          keep_Y: bool = True) -> GapField:
    """:func:`vertical_gaps` without yaw, compiled (the contact tables' case)."""
    # writable C arrays whatever the caller passed (a broadcast view is read-only):
    # numba compiles one specialisation per read-only flag, and the kernel
    # warm-up (simcore.analyses.warmup) compiles only this one
    y = _writable(y)
    P, J = y.size, circles.A.size
    gap = np.empty((P, J))
    Y = np.empty((P if keep_Y else 0, J))
    cf = np.empty(P)
    sf = np.empty(P)
    K = CANDIDATES_PER_PART
    minima = np.full((P if not keep_Y else 0, K), -1, np.int64)
    srf = part.surface
    zc = _writable(np.broadcast_to(zc, (P,)))
    phi = _writable(np.broadcast_to(phi, (P,)))
    _gaps_no_yaw_kernel(y, zc, phi, circles.A, circles.r, srf.y0, srf.dy, srf.z, gap, Y, cf,
                        sf, minima, GAP_WINDOW, *_circle_steps(circles))
    if keep_Y:
        return GapField(gap, None, Y, None, None, None, lazy=(circles, part, zc, phi))
    return GapField(gap, None, None, None, None, None, lazy=(circles, part, zc, phi),
                    y_lazy=(y, cf, sf), minima=(K, GAP_WINDOW, minima))


@njit(cache=True)
def _gaps_no_yaw_kernel(y, zc, phi, A, r, y0, dy, z, gap, Y, cfo, sfo, minima, window,
                        dA_min, dr_max):
    """Gap field of :func:`_vertical_gaps_no_yaw`.  Each circle's ``Y`` is stored
    when ``Y`` has a row per position (else only the roll's cosine and sine,
    ``cfo``, ``sfo``); where the circles' positions increase
    (:func:`_circles_increase`) the gap is interpolated only on the run of circles
    over the rail grid and is +inf elsewhere, the value the grid test gives there.
    When ``minima`` has a row per position it receives each row's
    :func:`_local_minima` (K = its columns, ``window`` [m]) while the row is at hand.
    Issue 12: the same bits as computing each in full."""
    n = z.size
    J = A.size
    keep = Y.shape[0] == y.size
    find = minima.shape[0] == y.size
    K = minima.shape[1]
    Yr = np.empty(J)
    mj = np.empty(J, np.int64)
    mv = np.empty(J)
    vals = np.empty(K)
    idx = np.empty(K, np.int64)
    for p in range(y.size):
        cf = np.cos(phi[p])
        sf = np.sin(phi[p])
        cfo[p] = cf
        sfo[p] = sf
        for j in range(J):
            Yr[j] = y[p] + A[j] * cf + r[j] * sf
        if keep:
            for j in range(J):
                Y[p, j] = Yr[j]
        j0 = 0
        j1 = J
        if _circles_increase(cf, sf, dA_min, dr_max):
            j0 = _first_at_or_beyond(Yr, y0, dy, 1.0)
            j1 = _first_at_or_beyond(Yr, y0, dy, n - 2.0)
            if j1 < j0:
                j1 = j0
            for j in range(j0):
                gap[p, j] = np.inf
            for j in range(j1, J):
                gap[p, j] = np.inf
        for j in range(j0, j1):
            Yp = Yr[j]
            t = (Yp - y0) / dy
            if t >= 1.0 and t < n - 2:
                i = int(t)
                f = t - i
                g = zc[p] + A[j] * sf - r[j] * cf - (z[i] + f * (z[i + 1] - z[i]))
                gap[p, j] = g if np.isfinite(g) else np.inf
            else:
                gap[p, j] = np.inf
        if find:
            # every circle outside j0..j1 has an infinite gap: no minimum there
            _row_minima(gap, p, j0, j1, K, window, minima, mj, mv, vals, idx)


def lateral_gaps(circles: WheelCircles, part: RailPart, y, zc, phi, n_z: int = 200):
    """Lateral gaps between the flange back face and a check rail.

    The gap is measured along ``Y``: ``g = Y_wheel(Z) - Y_rail_face(Z)``,
    positive when the flange back is outward of (clear of) the check rail
    face.  Roll is included, yaw neglected.

    Returns
    -------
    GapField
        ``slope`` holds ``dY/dZ`` of the check-rail face and ``d2`` its
        ``d2Y/dZ2``.
    """
    P = np.asarray(y).size
    if circles.back is None:
        inf = np.full((P, 1), np.inf)
        return GapField(inf, inf * 0, inf, inf, inf * 0, inf * 0)
    zb, Sb = circles.back
    zq = np.linspace(zb[0], zb[-1], n_z)
    Sq = np.interp(zq, zb, Sb)
    y = np.ascontiguousarray(np.broadcast_to(np.asarray(y, float), (P,)))
    zc = np.ascontiguousarray(np.broadcast_to(np.asarray(zc, float), (P,)))
    phi = np.asarray(phi, float)[:, None]
    r0 = circles.r[np.argmin(np.abs(circles.S))] + circles.z[np.argmin(np.abs(circles.S))]
    A = (circles.A[0] - circles.S[0]) + Sq
    h = zq - r0  # height of the point relative to the axle, wheelset frame
    cf, sf = np.cos(phi), np.sin(phi)
    # Y = y + A cf - h sf, Z = zc + A sf + h cf, and the face and its two
    # derivatives at Z, compiled (issue 12: the same operations in the same order
    # as the former array form, so the same bits)
    face = _check_face_surface(part)
    gap, Y, Z, dYr, d2Yr = (np.empty((P, n_z)) for _ in range(5))
    _lateral_gaps_kernel(y, zc, np.ascontiguousarray(cf[:, 0]), np.ascontiguousarray(sf[:, 0]),
                         A, h, face.y0, face.dy, face.z, face.dz, face.d2z, gap, Y, Z, dYr,
                         d2Yr)
    X = np.zeros_like(gap)
    return GapField(gap, X, Y, Z, dYr, d2Yr)


@njit(cache=True)
def _lateral_gaps_kernel(y, zc, cf, sf, A, h, y0, dy, fz, fdz, fd2z, gap, Y, Z, dYr, d2Yr):
    """Compiled body of :func:`lateral_gaps`: the flange-back points' ``Y``, ``Z``,
    the check-rail face ``Y_r(Z)`` with its derivatives (linear interpolation on
    the face grid ``y0 + dy i`` as :meth:`ProfileSurface.sample`, NaN off it) and
    the gap ``Y - Y_r`` (+inf where not finite)."""
    n = fz.size
    for p in range(y.size):
        for q in range(A.size):
            Yv = y[p] + A[q] * cf[p] - h[q] * sf[p]
            Zv = zc[p] + A[q] * sf[p] + h[q] * cf[p]
            Y[p, q] = Yv
            Z[p, q] = Zv
            t = (Zv - y0) / dy
            if not (t >= 0.0 and t < n - 1):
                dYr[p, q] = np.nan
                d2Yr[p, q] = np.nan
                gap[p, q] = np.inf
                continue
            i = int(t)
            f = t - i
            Yr = fz[i] + f * (fz[i + 1] - fz[i])
            dYr[p, q] = fdz[i] + f * (fdz[i + 1] - fdz[i])
            d2Yr[p, q] = fd2z[i] + f * (fd2z[i + 1] - fd2z[i])
            g = Yv - Yr
            gap[p, q] = g if np.isfinite(g) else np.inf


def _check_face_surface(part: RailPart):
    """Outward face ``Y_max(Z)`` of a check rail as a surface over ``Z`` (its ``z``
    holds ``Y``), cached on the part."""
    surf = part.__dict__.get("_face_surface")
    if surf is None:
        prof = part.profile
        if prof is None:
            raise ContactError(f"rail part {part.name!r} has no profile for lateral search")
        c, s = np.cos(part.rotation), np.sin(part.rotation)
        Y = c * prof.y - s * prof.z + part.offset_y
        Z = s * prof.y + c * prof.z + part.offset_z
        swapped = Profile("rail", Z, Y, name=part.name)
        surf = make_surface(swapped, step=0.05e-3)
        object.__setattr__(part, "_face_surface", surf)
    return surf


def _check_face(part: RailPart):
    """Outward face ``Y_max(Z)`` of a check rail and its derivatives: a function
    of ``Z`` [m] returning ``(Y, dY/dZ, d2Y/dZ2)``."""
    return _check_face_surface(part).sample


@dataclass
class Candidates:
    """Contact candidates of one wheel, arrays of shape (P, K).

    Positions are in the side frame unless named ``*_wheel`` / ``*_rail``
    (the profile's own frame).  Invalid slots have ``valid == False`` and
    NaN values.
    """

    valid: np.ndarray
    part: np.ndarray          # index into the side's rail parts
    gap: np.ndarray           # rigid gap, vertical (or lateral for check rails) [m]
    X: np.ndarray             # contact point, longitudinal, from the axle [m]
    Y: np.ndarray             # lateral, side frame [m]
    Z: np.ndarray             # vertical, side frame [m]
    y_wheel: np.ndarray       # S on the wheel profile [m]
    z_wheel: np.ndarray       # height on the wheel profile [m]
    y_rail: np.ndarray        # on the rail profile, own frame [m]
    z_rail: np.ndarray
    contact_angle: np.ndarray  # [rad], positive when the normal leans to the track centre
    rolling_radius: np.ndarray  # [m]
    wheel_angle: np.ndarray   # slope angle of the wheel profile at contact, own frame [rad]
    k_wheel_lat: np.ndarray   # transverse curvature of the wheel, convex + [1/m]
    k_wheel_long: np.ndarray  # rolling-direction curvature of the wheel [1/m]
    k_rail_lat: np.ndarray    # transverse curvature of the rail, convex + [1/m]
    ridge: np.ndarray         # gap of the ridge to the next candidate on the same part [m]
    lateral: np.ndarray       # bool: found by the lateral (check-rail) search
    circle: np.ndarray | None = None  # int: index of the wheel circle (or back-face point)

    FIELDS = ("gap", "X", "Y", "Z", "y_wheel", "z_wheel", "y_rail", "z_rail", "contact_angle",
              "rolling_radius", "wheel_angle", "k_wheel_lat", "k_wheel_long", "k_rail_lat",
              "ridge")

    @property
    def shape(self):
        return self.valid.shape

    INDEX_FIELDS = ("valid", "part", "lateral", "circle")

    def take(self, index) -> "Candidates":
        """Candidates at positions ``index`` (leading axis)."""
        kw = {f: getattr(self, f)[index] for f in self.INDEX_FIELDS + self.FIELDS
              if getattr(self, f) is not None}
        return Candidates(**kw)


def _local_minima(g: np.ndarray, K: int, window: float):
    """Indices (P, K) of the K deepest local minima of each row of ``g``.

    A minimum at the end of the covered range counts (rows are read as
    padded with +inf).  Only minima within ``window`` of the row's deepest
    are kept; slots without a minimum get index -1; indices are in
    increasing order (lateral position on the wheel).
    """
    return _local_minima_kernel(np.ascontiguousarray(g), int(K), float(window))


@njit(inline="always")
def _row_minima(g, p, j0, j1, K, window, out, mj, mv, vals, idx):
    """:func:`_local_minima` of row ``p`` of ``g`` into ``out[p]`` (left at -1
    where there is none), looking at circles ``j0 <= j < j1`` only (every other
    circle's gap must be infinite).  One pass collects the row's local minima
    (circle and gap) and the deepest; the K deepest within the window are then
    chosen among the collected minima, in the same order and with the same
    comparisons as a second pass over the row would (issue 12: the same
    indices, without the second pass and without per-row temporaries).
    ``mj``, ``mv`` (J,), ``vals``, ``idx`` (K,) are scratch."""
    J = g.shape[1]
    gmin = np.inf
    nm = 0
    for j in range(j0, j1):
        c = g[p, j]
        if not np.isfinite(c):
            continue
        left = g[p, j - 1] if j > 0 else np.inf
        right = g[p, j + 1] if j < J - 1 else np.inf
        if c <= left and c < right:
            mj[nm] = j
            mv[nm] = c
            nm += 1
            if c < gmin:
                gmin = c
    if nm == 0:
        return
    # the K deepest minima within the window
    for m in range(K):
        vals[m] = np.inf
        idx[m] = -1
    for q in range(nm):
        c = mv[q]
        if not (c <= gmin + window):
            continue
        worst = 0
        for m in range(1, K):
            if vals[m] > vals[worst]:
                worst = m
        if c < vals[worst]:
            vals[worst] = c
            idx[worst] = mj[q]
    # increasing column order, empty last
    n = 0
    for m in range(K):
        if idx[m] >= 0:
            # insertion into the sorted head out[p, :n]
            v = idx[m]
            i = n
            while i > 0 and out[p, i - 1] > v:
                out[p, i] = out[p, i - 1]
                i -= 1
            out[p, i] = v
            n += 1


@njit(cache=True)
def _local_minima_kernel(g, K, window):
    """Compiled :func:`_local_minima` (:func:`_row_minima` per row)."""
    P, J = g.shape
    out = np.full((P, K), -1, np.int64)
    mj = np.empty(J, np.int64)
    mv = np.empty(J)
    vals = np.empty(K)
    idx = np.empty(K, np.int64)
    for p in range(P):
        _row_minima(g, p, 0, J, K, window, out, mj, mv, vals, idx)
    return out


@np.errstate(invalid="ignore")
def extract_candidates(field: GapField, circles: WheelCircles, part: RailPart,
                       part_index: int, K: int = CANDIDATES_PER_PART,
                       window: float = GAP_WINDOW, lateral: bool = False) -> Candidates:
    """Turn a gap field into contact candidates with refined geometry.

    The minima, their merging and parabolic refinement run compiled
    (:func:`_refined_minima`, issue 12: the same operations as the former array
    form kept in the tests, so the same bits, without the per-array Python
    overhead); the geometry at the refined minima is :func:`candidates_at`.
    """
    g = np.ascontiguousarray(field.gap, dtype=np.float64)
    P, J = g.shape
    found = field.minima
    if found is not None and found[0] == K and found[1] == window:
        minima = found[2]          # found by the field's kernel (the same indices)
    else:
        minima = _local_minima(g, K, window)
    idx, t, gref, ridge = _refined_minima(g, int(K), float(window), MERGE_RIDGE, minima)
    valid = idx >= 0
    j = np.maximum(idx, 0)
    return candidates_at(field, circles, part, part_index, np.arange(P)[:, None], j, t, gref,
                         valid, ridge, lateral)


@njit(inline="always")
def _nan_to_num(x, big):
    """``np.nan_to_num(x)`` of a scalar (nan -> 0, +-inf -> +-big), as
    :func:`parabolic_minimum` applies it to arrays."""
    if np.isnan(x):
        return 0.0
    if x == np.inf:
        return big
    if x == -np.inf:
        return -big
    return x


@njit(inline="always")
def _ridge(g, p, a, b):
    """Highest gap of row ``p`` between circles ``a`` and ``b`` (both included;
    inf unless ``b > a``): the ridge between two minima."""
    if b <= a:
        return np.inf
    v = g[p, a]
    for j in range(a + 1, b + 1):
        if g[p, j] > v:
            v = g[p, j]
    return v


@njit(cache=True)
def _refined_minima(g, K, window, merge_ridge, idx_all):
    """Compiled minima of :func:`extract_candidates`, row by row: the K deepest local
    minima within ``window`` of the row's deepest (``idx_all``, from
    :func:`_local_minima`, which has its own compiled entry for the warm-up), those
    separated by a ridge lower than ``merge_ridge`` merged (the shallower dropped),
    and each refined by :func:`parabolic_minimum`.  Returns ``(idx, t, gap, ridge)``
    (P, K): circle index (-1: no candidate, empty slots last), sub-grid offset,
    refined gap and the ridge to the next candidate (inf where there is none).
    The operations and their order are those of the former array form
    (tests/contact/rigid_reference.py)."""
    P, J = g.shape
    idx_out = np.full((P, K), -1, np.int64)
    t_out = np.zeros((P, K))
    g_out = np.zeros((P, K))
    r_out = np.full((P, K), np.inf)
    idx = np.empty(K, np.int64)
    keep = np.empty(K, np.int64)
    drop = np.zeros(K, np.bool_)
    big = np.finfo(np.float64).max
    for p in range(P):
        for m in range(K):
            idx[m] = idx_all[p, m]
        for _ in range(K - 1):
            any_tiny = False
            for m in range(K):
                drop[m] = False
            for m in range(K):
                nx = idx[m + 1] if m + 1 < K else -1
                if idx[m] < 0 or nx < 0:
                    continue
                a = idx[m]
                b = nx
                ridge = _ridge(g, p, a, b)
                gi = g[p, a]
                gn = g[p, b]
                if ridge - max(gi, gn) < merge_ridge:
                    any_tiny = True
                    if gi > gn:
                        drop[m] = True
                    else:
                        drop[m + 1] = True
            if not any_tiny:
                break
            n = 0
            for m in range(K):
                if idx[m] >= 0 and not drop[m]:
                    keep[n] = idx[m]
                    n += 1
            for m in range(K):
                idx[m] = keep[m] if m < n else -1
        for m in range(K):
            c = idx[m]
            idx_out[p, m] = c
            jc = max(c, 0)
            jm = min(max(jc - 1, 0), J - 1)
            jp = min(max(jc + 1, 0), J - 1)
            g0 = g[p, jc]
            gm = g[p, jm]
            gp = g[p, jp]
            # parabolic_minimum, element by element
            cc = gm - 2.0 * g0 + gp
            tt = 0.0
            if np.isfinite(cc) and cc > 0:
                tt = 0.5 * (gm - gp) / cc
            tt = min(max(_nan_to_num(tt, big), -0.5), 0.5)
            dg = _nan_to_num(gm - gp, big)
            gr = g0 - 0.25 * dg * tt
            if not (np.isfinite(gr) and gr <= g0):
                gr = g0
            t_out[p, m] = tt
            g_out[p, m] = gr
            nx = idx[m + 1] if m + 1 < K else -1
            if c >= 0 and nx >= 0:
                r_out[p, m] = _ridge(g, p, c, nx)
    return idx_out, t_out, g_out, r_out


@np.errstate(invalid="ignore")
def candidates_at(field: GapField, circles: WheelCircles, part: RailPart, part_index: int,
                  rows, j, t, gap, valid, ridge, lateral: bool = False) -> Candidates:
    """Contact geometry at circle ``j`` (+ fraction ``t`` toward the next) of ``rows``.

    Used for the refined minima of :func:`extract_candidates` and, with
    ``t = 0``, for candidates continued past a contact jump
    (:func:`simcore.contact.tables.continue_candidates`).
    """
    J = field.gap.shape[1]
    jm = np.clip(j - 1, 0, J - 1)
    jp = np.clip(j + 1, 0, J - 1)
    side_j = np.where(t >= 0, jp, jm)
    rows = np.broadcast_to(rows, j.shape)

    tabs = np.abs(t)
    # a lazy field's slope and d2 come from one rail sample at each circle set
    sampled = {}
    if field.slope is None and field.lazy is not None:
        srf = field.lazy[1].surface
        for key, jj in (("a0", j), ("a1", side_j)):
            _, dz, d2z = srf.sample(field.Y_at(rows, jj))
            sampled[("slope", key)] = dz
            sampled[("d2", key)] = d2z

    def at(name):
        if (name, "a0") in sampled:
            a0, a1 = sampled[(name, "a0")], sampled[(name, "a1")]
        else:
            a0 = field.at(name, rows, j)
            a1 = field.at(name, rows, side_j)
        out = a0 + tabs * (a1 - a0)
        return np.where(np.isfinite(out), out, a0)

    def at1(arr1d):
        a0 = arr1d[j]
        out = a0 + np.abs(t) * (arr1d[side_j] - a0)
        return np.where(np.isfinite(out), out, a0)

    X = at("X")
    Y = at("Y")
    Z = at("Z")
    slope = at("slope")
    d2 = at("d2")

    if lateral:
        zb, Sb = circles.back
        zq = np.linspace(zb[0], zb[-1], J)
        Sq = np.interp(zq, zb, Sb)
        S = at1(Sq)
        zw = at1(zq)
        r0 = circles.r[np.argmin(np.abs(circles.S))] + circles.z[np.argmin(np.abs(circles.S))]
        radius = r0 - zw
        # face normal leans outward: contact angle about -90 deg
        contact_angle = np.arctan2(-1.0, -slope)
        wheel_angle = np.full_like(S, -0.5 * np.pi)
        k_wl = np.zeros_like(S)          # plane flange back: no transverse curvature
        k_wlong = np.zeros_like(S)       # and none along the rolling direction
        k_rl = -d2 / (1 + slope**2) ** 1.5
    else:
        S = at1(circles.S)
        zw = at1(circles.z)
        dzw = at1(circles.dz)
        d2zw = at1(circles.d2z)
        radius = at1(circles.r)
        contact_angle = np.arctan(slope)
        wheel_angle = np.arctan(dzw)
        k_wl = d2zw / (1 + dzw**2) ** 1.5
        k_wlong = np.cos(wheel_angle) / radius
        k_rl = -d2 / (1 + slope**2) ** 1.5

    y_r, z_r = part.to_profile_coords(Y, Z)
    nan = np.nan

    def mask(a):
        return np.where(valid, a, nan)

    return Candidates(
        valid=valid,
        part=np.full(valid.shape, part_index, dtype=np.intp),
        gap=mask(gap), X=mask(X), Y=mask(Y), Z=mask(Z),
        y_wheel=mask(S), z_wheel=mask(zw), y_rail=mask(y_r), z_rail=mask(z_r),
        contact_angle=mask(contact_angle), rolling_radius=mask(radius),
        wheel_angle=mask(wheel_angle), k_wheel_lat=mask(k_wl), k_wheel_long=mask(k_wlong),
        k_rail_lat=mask(k_rl), ridge=np.where(valid, ridge, np.inf),
        lateral=np.full(valid.shape, lateral), circle=np.where(valid, j, -1),
    )


def concat_candidates(items: list[Candidates]) -> Candidates:
    """Join candidate sets of several rail parts along the slot axis."""
    kw = {f: np.concatenate([getattr(c, f) for c in items], axis=1)
          for f in Candidates.INDEX_FIELDS + Candidates.FIELDS}
    return Candidates(**kw)


@dataclass
class SideGeometry:
    """Everything the search needs for one side."""

    circles: WheelCircles
    parts: tuple[RailPart, ...]


def side_geometry(wheelset: Wheelset, track: Track, side: str,
                  step: float = WHEEL_SEARCH_STEP) -> SideGeometry:
    circles = WheelCircles.from_wheel(wheelset.wheel(side), wheelset.a0, step)
    return SideGeometry(circles, track.side(side).parts)


def _circle_steps(circles: WheelCircles) -> tuple[float, float]:
    """``(smallest A step, largest |r| step)`` between neighbouring wheel circles [m]
    (cached on ``circles``): with them the kernels know when the circles' lateral
    positions ``y + A_j cos(phi) + r_j sin(phi)`` increase with ``j``
    (:func:`_circles_increase`)."""
    cache = circles.__dict__.get("_steps")
    if cache is None:
        A = np.asarray(circles.A, float)
        r = np.asarray(circles.r, float)
        if A.size < 2:
            cache = (1.0, 0.0)
        else:
            cache = (float(np.min(np.diff(A))), float(np.max(np.abs(np.diff(r)))))
        circles.__dict__["_steps"] = cache
    return cache


@njit(inline="always")
def _circles_increase(cf, sf, dA_min, dr_max):
    """True when every circle lies laterally beyond the previous one by more than
    1e-9 m (far above the rounding of their positions), so that a rail grid's
    range of circles is one run of consecutive circles (found by bisection,
    :func:`_first_at_or_beyond`).  False (NaN steps, a wheel profile steep enough
    against the roll) makes the kernels visit every circle."""
    return dA_min * cf - dr_max * abs(sf) > 1e-9


@njit(inline="always")
def _first_at_or_beyond(Yc, y0, dy, thr):
    """First circle index j with ``(Yc[j] - y0) / dy >= thr`` (Yc increasing;
    ``Yc.size`` when there is none), with the kernels' own expression for the grid
    coordinate, so that the run found is exactly the circles the full loop would
    compute."""
    lo = 0
    hi = Yc.size
    while lo < hi:
        mid = (lo + hi) // 2
        if (Yc[mid] - y0) / dy >= thr:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True)
def _min_gap_no_yaw(y, phi, A, r, y0s, dys, offs, zs, dzs, out_h, out_d):
    """Compiled :func:`min_vertical_gap` for zero yaw (the contact tables' case).

    Rail parts are concatenated: part k's grid starts at ``y0s[k]`` with
    spacing ``dys[k]`` and its heights ``zs[offs[k]:offs[k+1]]`` (slopes ``dzs``).
    Each circle's lateral position ``Y_j = y + A_j cos(phi) + r_j sin(phi)`` and
    lowest point ``A_j sin(phi) - r_j cos(phi)`` (wheelset centre at height 0) are
    computed once per position for all parts (issue 12: the same expressions as
    before, so the same bits, without repeating them per part).
    """
    P = y.size
    J = A.size
    Yc = np.empty(J)
    Vc = np.empty(J)
    for p in range(P):
        cf = np.cos(phi[p])
        sf = np.sin(phi[p])
        for j in range(J):
            Yc[j] = y[p] + A[j] * cf + r[j] * sf
            Vc[j] = A[j] * sf - r[j] * cf
        best = np.inf
        dbest = 0.0
        for k in range(y0s.size):
            o0 = offs[k]
            n = offs[k + 1] - o0
            y0 = y0s[k]
            dy = dys[k]
            gm2 = np.inf
            gm1 = np.inf
            for j in range(J + 1):
                g = np.inf
                if j < J:
                    t = (Yc[j] - y0) / dy
                    if t >= 1.0 and t < n - 2:
                        i = int(t)
                        f = t - i
                        zr = zs[o0 + i] + f * (zs[o0 + i + 1] - zs[o0 + i])
                        if np.isfinite(zr):
                            g = Vc[j] - zr
                # is j-1 a local minimum?  (ends count unrefined)
                if gm1 < np.inf and gm1 <= gm2 and gm1 < g:
                    h = gm1
                    if gm2 < np.inf and g < np.inf:
                        c = gm2 - 2.0 * gm1 + g
                        if c > 0.0:
                            tt = 0.5 * (gm2 - g) / c
                            if tt > 0.5:
                                tt = 0.5
                            elif tt < -0.5:
                                tt = -0.5
                            hr = gm1 - 0.25 * (gm2 - g) * tt
                            if hr < h:
                                h = hr
                    if h < best:
                        best = h
                        jj = j - 1
                        tj = (Yc[jj] - y0) / dy
                        ij = int(tj)
                        fj = tj - ij
                        sl = dzs[o0 + ij] + fj * (dzs[o0 + ij + 1] - dzs[o0 + ij])
                        if not np.isfinite(sl):
                            sl = 0.0
                        dbest = A[jj] * cf + r[jj] * sf - sl * (r[jj] * cf - A[jj] * sf)
                gm2 = gm1
                gm1 = g
        out_h[p] = best
        out_d[p] = dbest


#: Wheel circles per block of the pruned min-gap kernel (:func:`_min_gap_pruned`).
MIN_GAP_BLOCK = 24


@njit(cache=True)
def _range_tables(zs, offs):
    """Sparse tables of the packed rail heights for range maxima and minima in O(1):
    ``(hi, lo, base, lg, bad)``; part k's level l (maxima / minima of ``2**l`` heights
    from each index, non-finite heights left out) starts at ``base[k] + l * n_k``,
    ``lg[m]`` is floor(log2(m)), and ``bad[offs[k] + k + i]`` counts part k's
    non-finite heights before index i."""
    K = offs.size - 1
    nmax = 1
    for k in range(K):
        nmax = max(nmax, offs[k + 1] - offs[k])
    lg = np.zeros(nmax + 1, np.int64)
    for m in range(2, nmax + 1):
        lg[m] = lg[m // 2] + 1
    base = np.zeros(K + 1, np.int64)
    for k in range(K):
        n = offs[k + 1] - offs[k]
        base[k + 1] = base[k] + n * (lg[max(n, 1)] + 1)
    hi = np.empty(base[K])
    lo = np.empty(base[K])
    bad = np.zeros(offs[K] + K, np.int64)
    for k in range(K):
        o0 = offs[k]
        n = offs[k + 1] - o0
        b = base[k]
        for i in range(n):
            v = zs[o0 + i]
            bad[o0 + k + i + 1] = bad[o0 + k + i]
            if np.isfinite(v):
                hi[b + i] = v
                lo[b + i] = v
            else:
                hi[b + i] = -np.inf
                lo[b + i] = np.inf
                bad[o0 + k + i + 1] += 1
        for lv in range(1, lg[max(n, 1)] + 1):
            h = 1 << (lv - 1)
            cur = b + lv * n
            prev = b + (lv - 1) * n
            for i in range(n - (1 << lv) + 1):
                hi[cur + i] = max(hi[prev + i], hi[prev + i + h])
                lo[cur + i] = min(lo[prev + i], lo[prev + i + h])
    return hi, lo, base, lg, bad


def _circle_blocks(circles: "WheelCircles", block: int):
    """Per block of ``block`` wheel circles and the one on each side of it (whose gaps
    enter its minimum test and parabola): the least and largest ``A`` and ``r``,
    arrays (4, blocks) (cached on ``circles``)."""
    key = f"_blocks{block}"
    cache = circles.__dict__.get(key)
    if cache is None:
        cache = _block_extents(np.ascontiguousarray(circles.A, float),
                               np.ascontiguousarray(circles.r, float), int(block))
        circles.__dict__[key] = cache
    return cache


@njit(cache=True)
def _block_extents(A, r, block):
    """:func:`_circle_blocks`, compiled."""
    J = A.size
    nb = (J + block - 1) // block
    out = np.empty((4, nb))
    for b in range(nb):
        a0 = np.inf
        a1 = -np.inf
        r0 = np.inf
        r1 = -np.inf
        for j in range(max(b * block - 1, 0), min((b + 1) * block, J - 1) + 1):
            a0 = min(a0, A[j])
            a1 = max(a1, A[j])
            r0 = min(r0, r[j])
            r1 = max(r1, r[j])
        out[0, b] = a0
        out[1, b] = a1
        out[2, b] = r0
        out[3, b] = r1
    return out


@njit(cache=True)
def _min_gap_pruned(y, phi, A, r, y0s, dys, offs, zs, dzs, hi, lo, base, lg, bad, block,
                    blocks, out_h, out_d):
    """:func:`_min_gap_no_yaw` visiting only the blocks of ``block`` wheel circles that
    can hold the deepest gap: the same bits (issue 12, tab12).

    Per position and rail part, each block of circles (``blocks``:
    :func:`_circle_blocks`) gets a lower bound of the refined gaps of its circles.
    Its circles and the one on each side (whose gaps enter the minimum test and the
    parabola) lie laterally within ``y + A cos(phi) + r sin(phi)`` over the block's
    least and largest ``A`` and ``r``, and their lowest points ``V = A sin(phi) - r
    cos(phi)`` likewise; with ``Z`` the rail heights under that lateral range (range
    maxima and minima of :func:`_range_tables`; the rail is interpolated linearly
    between its grid heights) every finite gap lies in ``[LB, UB] = [min V - max Z,
    max V - min Z]``, and the parabolic refinement lowers a minimum by at most
    ``0.125 |g(j-1) - g(j+1)| <= 0.125 (UB - LB)``: the bound is
    ``LB - 0.125 (UB - LB) - 1e-12 m`` (rounding).  The deepest gap is at most any
    circle's gap (the deepest circle is a local minimum): the least ``UB`` of the
    blocks whose circles all have a finite gap, and the lowest gap of the block with
    the lowest ``LB`` (evaluated first), cap the search; the blocks are then visited in the full kernel's order (part, circle), skipping those whose
    bound is above the cap or above the deepest refined gap found so far.  The
    skipped circles cannot reach the minimum, and the visited ones are tested with
    the full kernel's expressions, neighbours and strict comparison in the same
    order: the minimum, the circle it is taken at (the first in that order on a tie)
    and its lever are the full kernel's bits (tests/contact/test_rigid_speed.py)."""
    P = y.size
    J = A.size
    K = y0s.size
    nb = blocks.shape[1]
    bnd = np.empty((max(K, 1), nb))
    for p in range(P):
        yp = y[p]
        cf = np.cos(phi[p])
        sf = np.sin(phi[p])
        lbmin = np.inf
        kb = -1
        bb = -1
        cap = np.inf
        for b in range(nb):
            a0 = blocks[0, b]
            a1 = blocks[1, b]
            r0 = blocks[2, b]
            r1 = blocks[3, b]
            ra = r0 * sf
            rb = r1 * sf
            ylo = (yp + a0 * cf) + min(ra, rb)
            yhi = (yp + a1 * cf) + max(ra, rb)
            aa = a0 * sf
            ab = a1 * sf
            vlo = min(aa, ab) - r1 * cf
            vhi = max(aa, ab) - r0 * cf
            for k in range(K):
                n = offs[k + 1] - offs[k]
                y0 = y0s[k]
                dy = dys[k]
                bound = np.inf
                tl = (ylo - y0) / dy
                th = (yhi - y0) / dy
                if th >= 1.0 and tl < n - 2:
                    # grid cells i0..i1 (heights i0..i1 + 1) under the circles' range
                    i0 = 1 if tl < 1.0 else int(tl)
                    i1 = n - 3 if th >= n - 2 else int(th)
                    m = i1 + 2 - i0
                    lv = lg[m]
                    q = base[k] + lv * n
                    e = i1 + 2 - (1 << lv)
                    zhi = max(hi[q + i0], hi[q + e])
                    zlo = min(lo[q + i0], lo[q + e])
                    if zhi > -np.inf:
                        lb = vlo - zhi
                        ub = vhi - zlo
                        bound = lb - 0.125 * (ub - lb) - 1e-12
                        c = offs[k] + k
                        if (tl >= 1.0 and th < n - 2 and ub < cap
                                and bad[c + i1 + 2] == bad[c + i0]):
                            cap = ub      # every circle of the block has a gap <= ub
                        if lb < lbmin:
                            lbmin = lb
                            kb = k
                            bb = b
                bnd[k, b] = bound
        best = np.inf
        dbest = 0.0
        if kb < 0:
            out_h[p] = best
            out_d[p] = dbest
            continue
        # the cap: the lowest gap of the most promising block, if lower
        o0 = offs[kb]
        n = offs[kb + 1] - o0
        y0 = y0s[kb]
        dy = dys[kb]
        for j in range(max(bb * block - 1, 0), min((bb + 1) * block, J - 1) + 1):
            # the gap of circle j, with _min_gap_no_yaw's expressions (written out
            # here and below: a called function costs its arrays' reference counts)
            t = ((yp + A[j] * cf + r[j] * sf) - y0) / dy
            if t >= 1.0 and t < n - 2:
                i = int(t)
                f = t - i
                zr = zs[o0 + i] + f * (zs[o0 + i + 1] - zs[o0 + i])
                if np.isfinite(zr):
                    g = (A[j] * sf - r[j] * cf) - zr
                    if g < cap:
                        cap = g
        for k in range(K):
            o0 = offs[k]
            n = offs[k + 1] - o0
            y0 = y0s[k]
            dy = dys[k]
            for b in range(nb):
                if not (bnd[k, b] <= cap and bnd[k, b] <= best):
                    continue
                ja = b * block
                jb = min(ja + block, J)
                gm2 = np.inf
                gm1 = np.inf
                for j in range(ja - 1, jb + 1):
                    g = np.inf
                    if j >= 0 and j < J:
                        t = ((yp + A[j] * cf + r[j] * sf) - y0) / dy
                        if t >= 1.0 and t < n - 2:
                            i = int(t)
                            f = t - i
                            zr = zs[o0 + i] + f * (zs[o0 + i + 1] - zs[o0 + i])
                            if np.isfinite(zr):
                                g = (A[j] * sf - r[j] * cf) - zr
                    # is j-1 (a circle of the block) a local minimum?  (ends count
                    # unrefined; as _min_gap_no_yaw)
                    if j > ja and gm1 < np.inf and gm1 <= gm2 and gm1 < g:
                        h = gm1
                        if gm2 < np.inf and g < np.inf:
                            c = gm2 - 2.0 * gm1 + g
                            if c > 0.0:
                                tt = 0.5 * (gm2 - g) / c
                                if tt > 0.5:
                                    tt = 0.5
                                elif tt < -0.5:
                                    tt = -0.5
                                hr = gm1 - 0.25 * (gm2 - g) * tt
                                if hr < h:
                                    h = hr
                        if h < best:
                            best = h
                            jj = j - 1
                            tj = ((yp + A[jj] * cf + r[jj] * sf) - y0) / dy
                            ij = int(tj)
                            fj = tj - ij
                            sl = dzs[o0 + ij] + fj * (dzs[o0 + ij + 1] - dzs[o0 + ij])
                            if not np.isfinite(sl):
                                sl = 0.0
                            dbest = A[jj] * cf + r[jj] * sf - sl * (r[jj] * cf - A[jj] * sf)
                    gm2 = gm1
                    gm1 = g
        out_h[p] = best
        out_d[p] = dbest


def _packed_surfaces(sg: "SideGeometry"):
    """The vertical rail parts' surfaces as concatenated arrays (cached on sg)."""
    cache = sg.__dict__.get("_packed")
    if cache is None:
        parts = [p for p in sg.parts if p.search == "vertical"]
        y0s = np.array([p.surface.y0 for p in parts], float)
        dys = np.array([p.surface.dy for p in parts], float)
        offs = np.concatenate([[0], np.cumsum([p.surface.z.size for p in parts])]).astype(np.int64)
        zs = np.concatenate([p.surface.z for p in parts]) if parts else np.zeros(0)
        dzs = np.concatenate([p.surface.dz for p in parts]) if parts else np.zeros(0)
        cache = (y0s, dys, offs, zs, dzs)
        sg.__dict__["_packed"] = cache
    return cache


def _packed_ranges(sg: "SideGeometry"):
    """:func:`_range_tables` of :func:`_packed_surfaces` (cached on sg)."""
    cache = sg.__dict__.get("_ranges")
    if cache is None:
        _, _, offs, zs, _ = _packed_surfaces(sg)
        cache = _range_tables(np.ascontiguousarray(zs, float), offs)
        sg.__dict__["_ranges"] = cache
    return cache


def min_vertical_gap(sg: SideGeometry, y, phi, psi):
    """Deepest vertical gap of one side with the wheelset centre at height 0.

    Returns ``(h, dh_dphi)``: the minimum of ``g_j - zc`` over all circles
    and vertical rail parts (refined between circles by a parabola), and its
    derivative with respect to roll at the minimiser (envelope theorem),
    arrays (P,).  Without yaw a compiled kernel does the work.
    """
    if not np.any(psi != 0):
        h = np.empty(y.size)
        d = np.empty(y.size)
        _min_gap_pruned(np.ascontiguousarray(y, float), np.ascontiguousarray(phi, float),
                        sg.circles.A, sg.circles.r, *_packed_surfaces(sg), *_packed_ranges(sg),
                        MIN_GAP_BLOCK, _circle_blocks(sg.circles, MIN_GAP_BLOCK), h, d)
        return h, d
    zc = np.zeros_like(y)
    best = np.full(y.shape, np.inf)
    deriv = np.zeros(y.shape)
    rows = np.arange(y.size)
    for part in sg.parts:
        if part.search != "vertical":
            continue
        f = vertical_gaps(sg.circles, part, y, zc, phi, psi, full=False)
        g = f.gap
        # refine every local minimum of the grid, so that the deepest refined
        # one is found even where two minima are within a grid error
        gl_, gr_ = g[:, :-2], g[:, 2:]
        gc = g[:, 1:-1]
        ismin = (gc <= gl_) & (gc < gr_)
        pr, pj = np.nonzero(ismin)
        _, href = parabolic_minimum(gl_[pr, pj], gc[pr, pj], gr_[pr, pj])
        cand = np.full(g.shape, np.inf)
        cand[pr, pj + 1] = href
        # array ends count unrefined
        cand[:, 0] = np.minimum(cand[:, 0], np.where(g[:, 0] < g[:, 1], g[:, 0], np.inf))
        cand[:, -1] = np.minimum(cand[:, -1], np.where(g[:, -1] < g[:, -2], g[:, -1], np.inf))
        j = np.argmin(cand, axis=1)
        h = cand[rows, j]
        better = h < best
        if not better.any():
            continue
        A = sg.circles.A[j]
        r = sg.circles.r[j]
        s = np.nan_to_num(part.surface.sample(f.Y[rows, j])[1])
        cf, sf = np.cos(phi), np.sin(phi)
        cp = np.cos(psi)
        # d(Z - Zr(Y))/dphi with the contact-locus angle held (small yaw)
        d = A * cf + r * sf - s * (r * cp * cf - A * cp * sf)
        best = np.where(better, h, best)
        deriv = np.where(better, d, deriv)
    return best, deriv


@dataclass
class RigidSolution:
    """Wheelset resting on both rails, arrays over positions (P,).

    Attributes
    ----------
    y, yaw : numpy.ndarray
        Prescribed lateral shift [m] (track frame, + left) and yaw [rad].
    zc : numpy.ndarray
        Height of the wheelset centre above the top-of-rail plane [m].
    roll : numpy.ndarray
        Wheelset roll [rad], right-hand about x (left wheel up for > 0).
    left, right : Candidates
        Contact candidates of each wheel, in each side frame, with the
        rigid gap (0 for the touching ones).
    lever_left, lever_right : numpy.ndarray
        d(gap)/d(roll) of each side's touching point [m/rad], side frame.
    radius_left, radius_right : float
        Nominal rolling radii of the wheels [m].
    """

    y: np.ndarray
    yaw: np.ndarray
    zc: np.ndarray
    roll: np.ndarray
    left: Candidates
    right: Candidates
    lever_left: np.ndarray
    lever_right: np.ndarray
    radius_left: float = 0.46
    radius_right: float = 0.46

    def side(self, side: str) -> Candidates:
        return self.left if side == "left" else self.right


def side_params(side: str, y, roll, yaw):
    """Wheelset motion expressed in a side frame (the right side is mirrored)."""
    if side == "left":
        return y, roll, yaw
    return -y, -roll, -yaw


def rigid_roll(wheelset: Wheelset, track: Track, y, yaw=0.0, *, geometry=None,
               max_iter: int = 80, roll_guess=None) -> np.ndarray:
    """The roll [rad] of :func:`solve_rigid` alone, without the contact candidates.

    Same arguments, iteration and errors as :func:`solve_rigid`, whose roll it
    equals bit for bit; for callers that only need the roll, e.g. a table build
    task's warm-up section, whose roll starts the next section (issue 12).
    """
    y, yaw, gl, gr = _positions_and_geometry(wheelset, track, y, yaw, geometry)
    return _rigid_roll(y, yaw, gl, gr, max_iter, roll_guess)[0]


def _positions_and_geometry(wheelset: Wheelset, track: Track, y, yaw, geometry):
    """``(y, yaw, left, right)``: the positions as float arrays (yaw broadcast to
    ``y``) and the given or newly built search geometry of both sides."""
    y = np.atleast_1d(np.asarray(y, dtype=float))
    yaw = np.broadcast_to(np.asarray(yaw, dtype=float), y.shape).copy()
    gl, gr = geometry if geometry is not None else (
        side_geometry(wheelset, track, "left"), side_geometry(wheelset, track, "right"))
    return y, yaw, gl, gr


def _rigid_roll(y, yaw, gl: SideGeometry, gr: SideGeometry, max_iter: int, roll_guess):
    """The bracketed roll Newton of :func:`solve_rigid` (see its notes): returns
    ``(roll, hl, lever_left, lever_right)``, arrays (P,), ``hl`` the left side's
    deepest gap with the wheelset centre at height 0 [m]."""
    if not np.all(np.isfinite(y)) or not np.all(np.isfinite(yaw)):
        raise ContactError("lateral shift and yaw must be finite numbers")

    def F(phi, sel):
        ys, ps = y[sel], yaw[sel]
        hl, dl = min_vertical_gap(gl, *side_params("left", ys, phi, ps))
        hr, dr = min_vertical_gap(gr, *side_params("right", ys, phi, ps))
        return hl - hr, dl + dr, hl, dl, dr

    P = y.size
    lo = np.full(P, -ROLL_BRACKET)
    hi = np.full(P, ROLL_BRACKET)
    phi = np.zeros(P) if roll_guess is None else np.clip(
        np.broadcast_to(np.asarray(roll_guess, float), (P,)), -0.9 * ROLL_BRACKET,
        0.9 * ROLL_BRACKET).copy()
    f = np.full(P, np.inf)
    hl = np.full(P, np.nan)
    dl = np.zeros(P)
    dr = np.zeros(P)
    # last roll with both wheels over a rail, per position (NaN: none yet), and
    # whether a bracket end is such a roll off the rail
    phi_ok = np.full(P, np.nan)
    lo_off = np.zeros(P, dtype=bool)
    hi_off = np.zeros(P, dtype=bool)
    active = np.arange(P)
    for it in range(max_iter):
        fa, dfa, hla, dla, dra = F(phi[active], active)
        # A trial roll can carry a wheel's circles (moved laterally by r sin(roll))
        # off a narrow rail head, e.g. a wing rail at the crossing throat: no gap
        # there, which is neither side of the root.  Such a trial becomes the
        # bracket end on its side (the rigid state sought is the one reached from
        # the start without leaving the rail) and is stepped back halfway to the
        # last roll that had a gap on both sides.  A position that never had one
        # (its starting roll), or whose bracket closes on such an end without a
        # root (the wheel rolls off its rail before both wheels touch), is
        # "no contact".
        off = ~np.isfinite(fa)
        first = off & np.isnan(phi_ok[active])
        if first.any():
            f[active] = fa
            break
        if off.any():
            back = active[off]
            below = phi[back] < phi_ok[back]
            lo[back] = np.where(below, np.maximum(lo[back], phi[back]), lo[back])
            lo_off[back] |= below
            hi[back] = np.where(below, hi[back], np.minimum(hi[back], phi[back]))
            hi_off[back] |= ~below
            phi[back] = 0.5 * (phi[back] + phi_ok[back])
            keep = ~off
            active_off, active = back, active[keep]
            fa, dfa, hla, dla, dra = fa[keep], dfa[keep], hla[keep], dla[keep], dra[keep]
        else:
            active_off = active[:0]
        f[active], hl[active], dl[active], dr[active] = fa, hla, dla, dra
        phi_ok[active] = phi[active]
        conv = np.abs(fa) < RIGID_TOL
        # an edge contact closes the bracket on a step instead of a root
        conv |= (hi[active] - lo[active]) < 1e-9
        pa = phi[active]
        lo[active] = np.where(fa < 0, pa, lo[active])
        hi[active] = np.where(fa > 0, pa, hi[active])
        lo_off[active] &= ~(fa < 0)
        hi_off[active] &= ~(fa > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = np.where(dfa > 0, pa - fa / dfa, np.nan)
        inside = np.isfinite(new) & (new > lo[active]) & (new < hi[active])
        # Newton near a kink (rail edge) can creep inside the bracket without
        # closing it: after a few iterations every other step bisects
        if it >= 8 and it % 2 == 1:
            inside[:] = False
        phi[active] = np.where(conv, pa, np.where(inside, new, 0.5 * (lo[active] + hi[active])))
        active = np.sort(np.concatenate([active[~conv], active_off]))
        if active.size == 0:
            break
    rolled_off = (lo_off | hi_off) & (np.abs(f) > 1e-8) & (hi - lo <= 1e-9)
    if not np.all(np.isfinite(f)) or rolled_off.any():
        k = int(np.argmax(~np.isfinite(f) | rolled_off))
        raise ContactError(
            f"no contact found at lateral shift y = {y[k] * 1e3:.3f} mm: the wheel is off the "
            "rail (check the gauge, flange-back distance and profiles)")
    # A rail edge (a cut switch-rail face, a nose tip) makes the deepest gap a
    # step function of roll where a wheel circle crosses the edge: there the
    # bracket closes on the step instead of a root, which is the edge contact.
    notconv = (np.abs(f) > 1e-8) & (hi - lo > 1e-9)
    if notconv.any():
        k = int(np.argmax(notconv))
        raise ContactError(
            f"rigid contact did not converge at lateral shift y = {y[k] * 1e3:.3f} mm")
    return phi, hl, dl, dr


def solve_rigid(wheelset: Wheelset, track: Track, y, yaw=0.0, *, geometry=None,
                max_iter: int = 80, check_clearance: bool = True, fields: dict | None = None,
                roll_guess=None) -> RigidSolution:
    """Rigid contact: both wheels touch, wheelset height and roll solved.

    Parameters
    ----------
    wheelset, track
    y : array_like
        Lateral shift(s) of the wheelset [m] (track frame, + to the left).
    yaw : array_like
        Yaw angle(s) [rad] (right-hand about z, nose to the left for > 0).
    geometry : tuple of SideGeometry, optional
        Pre-built ``(left, right)`` search geometry, to reuse across calls.
    roll_guess : array_like, optional
        Starting roll [rad] per position (e.g. a neighbouring section's).
    fields : dict, optional
        Filled with ``{side: [(part_index, GapField, WheelCircles, RailPart), ...]}`` of the
        vertical searches, for callers that continue candidates.
    check_clearance : bool
        Raise :class:`ContactError` when a wheel has climbed its flange (the
        contact has reached the flange tip arc where its slope is below
        :data:`FLANGE_CLIMB_ANGLE`): beyond the flange clearance.

    Returns
    -------
    RigidSolution

    Notes
    -----
    Solves ``min_j h_L(phi) = min_j h_R(phi)`` for the roll ``phi`` with a
    bracketed Newton iteration (vectorised over positions, bisection where
    Newton leaves the bracket), then ``zc = -min_j h_L``.  A trial roll at which a
    wheel has no rail below it bounds the bracket and is stepped back (issue 8, the
    worn wheel at the 1:15 crossing throat, docs/turnout-pass.md); ``ContactError``
    "no contact found" where the starting roll has none, or where the bracket closes
    on such a roll without a root.
    """
    y, yaw, gl, gr = _positions_and_geometry(wheelset, track, y, yaw, geometry)
    phi, hl, dl, dr = _rigid_roll(y, yaw, gl, gr, max_iter, roll_guess)
    zc = -hl
    cands = {}
    for side, sg in (("left", gl), ("right", gr)):
        ys, ph, ps = side_params(side, y, phi, yaw)
        items = []
        for k, part in enumerate(sg.parts):
            if part.search == "vertical":
                fld = vertical_gaps(sg.circles, part, ys, zc, ph, ps, keep_Y=False)
                items.append(extract_candidates(fld, sg.circles, part, k))
                if fields is not None:
                    fields.setdefault(side, []).append((k, fld, sg.circles, part))
            else:
                fld = lateral_gaps(sg.circles, part, ys, zc, ph)
                items.append(extract_candidates(fld, sg.circles, part, k, lateral=True))
        cands[side] = concat_candidates(items)
    sol = RigidSolution(y, yaw, zc, phi, cands["left"], cands["right"], dl, dr,
                        wheelset.left.radius, wheelset.right.radius)
    if check_clearance:
        check_flange_clearance(sol, gl.circles, gr.circles)
    return sol


def check_flange_clearance(sol: RigidSolution, left: WheelCircles, right: WheelCircles):
    """Raise :class:`ContactError` where a touching wheel rides on its flange tip."""
    for side, circ in (("left", left), ("right", right)):
        c = sol.side(side)
        touching = c.valid & ~c.lateral & (c.gap < 1e-7)
        beyond = touching & (c.y_wheel < circ.S_limit - 1e-9)
        if beyond.any():
            p = int(np.argmax(beyond.any(axis=1)))
            raise ContactError(
                f"lateral shift y = {sol.y[p] * 1e3:.3f} mm is beyond the flange clearance: the "
                f"{side} wheel has climbed onto its flange tip (contact at "
                f"S = {np.nanmin(c.y_wheel[p]) * 1e3:.2f} mm on the wheel)")
