"""The compiled force evaluation and time step of a vehicle on a route.

State (see :mod:`simcore.dynamics.system` for how it is assembled):

``q[i] = (x, y, z, roll, pitch, yaw)`` of body ``i`` relative to the
track-following frame at its own distance ``s_i = s_ref + x0_i + x`` (x
[m] along, y [m] left of the centreline, z [m] of the centre of gravity above
the top-of-rail plane, angles [rad]; yaw relative to the track heading).
``v[i] = (dx, dy, dz, droll, dpitch, w_z)`` with ``w_z`` the *absolute* yaw
rate, so that ``d yaw / dt = w_z - V kappa(s_i)`` and an abrupt curve entry
needs no impulse.  For a wheelset ``v[i, 4]`` is the spin rate above free
rolling at its nominal radius (``omega = V / r0 + v[i, 4]``).

Equations of motion per body (constant speed ``V``, small rotations
relative to the frame, no cant):
``m ddx = Fx``; ``m ddy = Fy - m V^2 kappa``; ``m ddz = Fz - m g``;
``Ixx ddroll = Mx - (Izz - Iyy) w_pitch w_z``; ``Iyy ddpitch = My``;
``Izz dw_z = Mz - (Iyy - Ixx) droll w_pitch`` (gyroscopic terms matter for
wheelsets).  The reference carbody's ``x`` is held (constant speed).

Integration: a linearly implicit Euler step for each wheelset with its
creep-force damping and normal contact stiffness (the stiff terms; C from
the linear theory of [Kalker1990]: creep time constants below 1 ms at low
speed), symplectic Euler for the other bodies, backward Euler for the
massless rails (with their contact
stiffness), explicit updates for the friction, series-damper and track
piece states.  The normal contact is Hertz's spring, or on request
(``RunSettings.contact_damping``) Hunt and Crossley's damped one
(:func:`hunt_crossley_force`, backward Euler in the rate).  The step is first
order; its error is measured by halving (``tests/dynamics``,
``benchmarks/bench_turnout_pass.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from simcore.constants import GRAVITY
from simcore.contact.track_tables import (
    F_C, F_A1, F_B1, F_DELTA, F_GAP, F_KFAC, F_LAT, F_LEVER, F_OFFY, F_R, F_Y, F_YR, F_YW, F_Z,
    F_ZR, NFIELD, S_BLEND, _row_candidates, match_candidates,
    match_candidates_into, row_candidates_sparse)
from simcore.dynamics.creep_kernels import creep_law_with, kalker_at
# the per-patch record's columns (units in simcore.dynamics.patch_record);
# re-exported here for callers that still import them from the kernels
from simcore.dynamics.patch_record import (  # noqa: F401
    NPR, PR_A, PR_B, PR_DELTA, PR_ETA, PR_FLAT, PR_FVERT, PR_FX, PR_FY, PR_MZ, PR_N, PR_PART,
    PR_PEN, PR_PHI, PR_R, PR_X, PR_XI, PR_YR, PR_YW, PR_ZR)
from simcore.dynamics.peak_record import (
    NPK, PK_DQ_STEP, PK_DY_STEP, PK_P0_MAX, PK_PEN_MAX, PK_Q_MAX, PK_Q_MIN, PK_STEPS_MIN,
    PK_Y_MAX, PK_YQ_MAX)

# element types
E_SPRING, E_FRICTION, E_BUMP, E_SHEAR, E_SERIES = 0, 1, 2, 3, 4



@njit(cache=True)
def frame_at(geo_s0, geo_ds, heading, X, Y, kappa, s):
    """Track frame at distance s: (X, Y, heading, curvature)."""
    n = heading.size
    t = (s - geo_s0) / geo_ds
    if t < 0.0:
        t = 0.0
    if t > n - 1.000001:
        t = n - 1.000001
    i = int(t)
    f = t - i
    return (X[i] + f * (X[i + 1] - X[i]), Y[i] + f * (Y[i + 1] - Y[i]),
            heading[i] + f * (heading[i + 1] - heading[i]), kappa[i])


@njit(cache=True)
def point_pose(q, i, pos0, d, s_ref, geo):
    """Plan position (X, Y), height Z of a body point with nominal offset d."""
    s0, ds, hd, Xg, Yg, kg = geo
    si = s_ref + pos0[i, 0] + q[i, 0]
    Xi, Yi, hi, ki = frame_at(s0, ds, hd, Xg, Yg, kg, si)
    H = hi + q[i, 5]
    roll = q[i, 3]
    pitch = q[i, 4]
    dx = d[0] + pitch * d[2]
    dy = d[1] - roll * d[2]
    dz = d[2] + roll * d[1] - pitch * d[0]
    lat = pos0[i, 1] + q[i, 1]
    cg_x = Xi - math.sin(hi) * lat
    cg_y = Yi + math.cos(hi) * lat
    ch, sh = math.cos(H), math.sin(H)
    return cg_x + ch * dx - sh * dy, cg_y + sh * dx + ch * dy, pos0[i, 2] + q[i, 2] + dz, hi, ki


@njit(cache=True)
def _curve_force(curve_v, curve_f, n, v):
    """Piecewise-linear symmetric force-velocity curve."""
    av = abs(v)
    sgn = 1.0 if v >= 0 else -1.0
    for k in range(n - 1):
        if av <= curve_v[k + 1]:
            f = curve_f[k] + (av - curve_v[k]) * (curve_f[k + 1] - curve_f[k]) / (
                curve_v[k + 1] - curve_v[k])
            return sgn * f
    slope = (curve_f[n - 1] - curve_f[n - 2]) / (curve_v[n - 1] - curve_v[n - 2])
    return sgn * (curve_f[n - 1] + (av - curve_v[n - 1]) * slope)


@njit(cache=True)
def _curve_velocity(curve_v, curve_f, n, F):
    """Inverse of :func:`_curve_force` (the curve is monotonic)."""
    aF = abs(F)
    sgn = 1.0 if F >= 0 else -1.0
    for k in range(n - 1):
        if aF <= curve_f[k + 1] and curve_f[k + 1] > curve_f[k]:
            return sgn * (curve_v[k] + (aF - curve_f[k]) * (curve_v[k + 1] - curve_v[k]) / (
                curve_f[k + 1] - curve_f[k]))
    slope = (curve_f[n - 1] - curve_f[n - 2]) / (curve_v[n - 1] - curve_v[n - 2])
    return sgn * (curve_v[n - 1] + (aF - curve_f[n - 1]) / slope)


# The named steps below are inlined where they are called (numba IR inlining), so
# that splitting the kernels into them costs no calls in the time step.
#: Columns of the per-body frame cache of :func:`element_forces`
#: (:func:`body_frames`): track frame X, Y [m], heading [rad], curvature
#: [1/m] at the body, sin and cos of that heading, cos and sin of the body's
#: absolute heading (track heading + yaw).
BF_X, BF_Y, BF_H, BF_K, BF_SH, BF_CH, BF_CHB, BF_SHB = range(8)
NBF = 8


@njit(cache=True, inline="always")
def body_frames(q, s_ref, pos0, geo, bf):
    """Fill ``bf`` (NB, NBF) with each body's track frame and the sines and
    cosines :func:`point_pose` needs, once per force evaluation (the suspension
    elements share bodies: 66 elements of the container wagon on 11 bodies
    called the frame look-up and four trigonometric functions 132 times a step)."""
    s0, ds, hd, Xg, Yg, kg = geo
    for i in range(pos0.shape[0]):
        si = s_ref + pos0[i, 0] + q[i, 0]
        Xi, Yi, hi, ki = frame_at(s0, ds, hd, Xg, Yg, kg, si)
        H = hi + q[i, 5]
        bf[i, BF_X] = Xi
        bf[i, BF_Y] = Yi
        bf[i, BF_H] = hi
        bf[i, BF_K] = ki
        bf[i, BF_SH] = math.sin(hi)
        bf[i, BF_CH] = math.cos(hi)
        bf[i, BF_CHB] = math.cos(H)
        bf[i, BF_SHB] = math.sin(H)


@njit(cache=True, inline="always")
def _point_pose_cached(q, i, pos0, d, bf):
    """:func:`point_pose` from the body's row of :func:`body_frames` (the same
    operations on the same values: bit-identical)."""
    roll = q[i, 3]
    pitch = q[i, 4]
    dx = d[0] + pitch * d[2]
    dy = d[1] - roll * d[2]
    dz = d[2] + roll * d[1] - pitch * d[0]
    lat = pos0[i, 1] + q[i, 1]
    cg_x = bf[i, BF_X] - bf[i, BF_SH] * lat
    cg_y = bf[i, BF_Y] + bf[i, BF_CH] * lat
    ch = bf[i, BF_CHB]
    sh = bf[i, BF_SHB]
    return (cg_x + ch * dx - sh * dy, cg_y + sh * dx + ch * dy, pos0[i, 2] + q[i, 2] + dz,
            bf[i, BF_H], bf[i, BF_K])


@njit(cache=True, inline="always")
def _get_element_frame(q, s_ref, geo, a, b, point):
    """The frame of a connection element: the track frame at its mid position ``se``
    [m] (``s_ref`` plus the element's x offset ``point[0]``, plus the mean x of the
    two bodies, or of body ``b`` alone for a track-fixed element ``a < 0``).
    Returns ``(Xe, Ye, he, ke, ce, se)``: its origin [m], heading [rad], curvature
    [1/m] and the cosine and sine of the heading."""
    s0, ds, hd, Xg, Yg, kg = geo
    if a >= 0:
        s_e = s_ref + point[0] + 0.5 * (q[a, 0] + q[b, 0])
    else:
        s_e = s_ref + point[0]
    Xe, Ye, he, ke = frame_at(s0, ds, hd, Xg, Yg, kg, s_e)
    return Xe, Ye, he, ke, math.cos(he), math.sin(he)


@njit(cache=True, inline="always")
def _get_element_motion(q, v, V, pos0, a, b, da, db, point, bf, Xe, Ye, he, ke, ce, sne):
    """Deflection and deflection rate of a connection element in its own frame.

    The element joins point ``db`` [m] of body ``b`` to point ``da`` of body
    ``a`` (or, for ``a < 0``, to the track-fixed point ``point`` = (x offset,
    y, z) [m]); its frame is the track frame at the element's mid position
    (:func:`_get_element_frame`: origin ``Xe, Ye``, heading ``he``, curvature
    ``ke``, ``ce, sne`` the heading's cosine and sine; for ``a < 0`` the track
    frame at the track point, which is the same position).
    Returns ``(u0, u1, u2, r0, r1, r2, w0, w1, w2, wr0, wr1, wr2, ha, hb)``:
    relative displacement along, across and up [m], relative roll, pitch and yaw
    [rad], their rates [m/s, rad/s] (frame-relative, the yaw rate less ``V kappa``
    of the frame) and the headings [rad] of the two bodies' frames.
    """
    Xb, Yb, Zb, hb, kb = _point_pose_cached(q, b, pos0, db, bf)
    if a >= 0:
        Xa, Ya, Za, ha, ka = _point_pose_cached(q, a, pos0, da, bf)
    else:
        Xa = Xe - sne * point[1]
        Ya = Ye + ce * point[1]
        Za = point[2]
        ha = he
    dX = Xb - Xa
    dY = Yb - Ya
    u0 = ce * dX + sne * dY
    u1 = -sne * dX + ce * dY
    u2 = Zb - Za
    # relative rotations
    if a >= 0:
        r0 = q[b, 3] - q[a, 3]
        r1 = q[b, 4] - q[a, 4]
        r2 = (hb + q[b, 5]) - (ha + q[a, 5])
    else:
        r0 = q[b, 3]
        r1 = q[b, 4]
        r2 = (hb + q[b, 5]) - he
    # relative velocities of the points (frame-relative rates)
    wzb = v[b, 5] - V * kb
    w0 = v[b, 0] + v[b, 4] * db[2] - wzb * db[1]
    w1 = v[b, 1] + wzb * db[0] - v[b, 3] * db[2]
    w2 = v[b, 2] + v[b, 3] * db[1] - v[b, 4] * db[0]
    wr0 = v[b, 3]
    wr1 = v[b, 4]
    wr2 = v[b, 5]
    if a >= 0:
        wza = v[a, 5] - V * ka
        w0 -= v[a, 0] + v[a, 4] * da[2] - wza * da[1]
        w1 -= v[a, 1] + wza * da[0] - v[a, 3] * da[2]
        w2 -= v[a, 2] + v[a, 3] * da[1] - v[a, 4] * da[0]
        wr0 -= v[a, 3]
        wr1 -= v[a, 4]
        wr2 -= v[a, 5]
    else:
        wr2 -= V * ke
    return u0, u1, u2, r0, r1, r2, w0, w1, w2, wr0, wr1, wr2, ha, hb


@njit(cache=True, inline="always")
def _get_spring_force(p, static, u0, u1, u2, r0, r1, r2, w0, w1, w2, wr0, wr1, wr2):
    """Linear spring and viscous damper per axis: ``f = -k u - c w`` [N, N m] with
    ``p = (kx, ky, kz, kroll, kpitch, kyaw, cx, ..., cyaw)``; at rest the
    dampers carry nothing.  Returns ``(f0, f1, f2, m0, m1, m2)``."""
    f0 = -p[0] * u0 - p[6] * w0
    f1 = -p[1] * u1 - p[7] * w1
    f2 = -p[2] * u2 - p[8] * w2
    m0 = -p[3] * r0 - p[9] * wr0
    m1 = -p[4] * r1 - p[10] * wr1
    m2 = -p[5] * r2 - p[11] * wr2
    if static:
        f0 = -p[0] * u0
        f1 = -p[1] * u1
        f2 = -p[2] * u2
        m0 = -p[3] * r0
        m1 = -p[4] * r1
        m2 = -p[5] * r2
    return f0, f1, f2, m0, m1, m2


@njit(cache=True, inline="always")
def _get_friction_force(p, estate, e, static, commit, init, u0, u1, u2):
    """Coulomb friction with a stick stiffness (elastic-plastic, return mapping).

    ``p = (mu, preload [N], normal axis (-1 none), normal stiffness [N/m],
    stick stiffness [N/m], axis code)``; axis code 0 x, 1 y, 2 z, 3 xy.  The
    normal force is the preload less the normal stiffness times the normal
    deflection (>= 0); the trial traction ``T - k_s (u - u_prev)`` is scaled
    back onto ``|T| <= mu N``.  ``estate[e]`` holds the traction and the
    deflection of the last committed step.  Returns ``(f0, f1, f2)`` [N].
    """
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    mu = p[0]
    N = p[1]
    nax = int(p[2])
    if nax >= 0:
        un = u0 if nax == 0 else (u1 if nax == 1 else u2)
        N = p[1] - p[3] * un
    if N < 0.0:
        N = 0.0
    ax = int(p[5])
    if init:
        estate[e, 0] = 0.0
        estate[e, 1] = 0.0
        estate[e, 2] = u0 if ax == 0 or ax == 3 else (u1 if ax == 1 else u2)
        estate[e, 3] = u1 if ax == 3 else 0.0
    elif not static:
        ua = u0 if ax == 0 else (u1 if ax == 1 else u2)
        ub = u1 if ax == 3 else 0.0
        tr0 = estate[e, 0] - p[4] * (ua - estate[e, 2])
        tr1 = estate[e, 1] - p[4] * (ub - estate[e, 3]) if ax == 3 else 0.0
        mag = math.sqrt(tr0 * tr0 + tr1 * tr1)
        lim = mu * N
        if mag > lim and mag > 0.0:
            tr0 *= lim / mag
            tr1 *= lim / mag
        if commit:
            estate[e, 0] = tr0
            estate[e, 1] = tr1
            estate[e, 2] = ua
            estate[e, 3] = ub
        if ax == 0 or ax == 3:
            f0 = tr0
        elif ax == 1:
            f1 = tr0
        else:
            f2 = tr0
        if ax == 3:
            f1 = tr1
    return f0, f1, f2


@njit(cache=True, inline="always")
def _get_bump_force(p, u0, u1, u2):
    """Bump stop on one axis: beyond the clearance ``c`` [m], ``f = -(k o + k3
    o^3) sign(x)`` with ``o = |x| - c`` (``p = (axis, c, k [N/m], k3 [N/m^3])``).
    Returns ``(f0, f1, f2)`` [N]."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    ax = int(p[0])
    x = u0 if ax == 0 else (u1 if ax == 1 else u2)
    over = abs(x) - p[1]
    if over > 0.0:
        fb = -(p[2] * over + p[3] * over * over * over) * (1.0 if x > 0 else -1.0)
        if ax == 0:
            f0 = fb
        elif ax == 1:
            f1 = fb
        else:
            f2 = fb
    return f0, f1, f2


@njit(cache=True, inline="always")
def _get_shear_force(p, static, u0, u1, u2, w0, w1, w2):
    """Shear spring of height ``h`` (rubber pad, chevron): ``f = -k u - c w``
    per axis [N] and the moments ``(-h/2 f_y, h/2 f_x)`` [N m] of forces
    acting at its ends (``p = (kx, ky, kz, h [m], cx, cy, cz)``; no damping at
    rest).  Returns ``(f0, f1, f2, m0, m1)``."""
    f0 = -p[0] * u0 - (0.0 if static else p[4] * w0)
    f1 = -p[1] * u1 - (0.0 if static else p[5] * w1)
    f2 = -p[2] * u2 - (0.0 if static else p[6] * w2)
    m0 = -0.5 * p[3] * f1
    m1 = 0.5 * p[3] * f0
    return f0, f1, f2, m0, m1


@njit(cache=True, inline="always")
def _get_series_force(p, estate, e, static, commit, init, dt, u0, u1, u2):
    """Nonlinear damper in series with a spring (Maxwell element) on one axis.

    ``p = (axis, k_s [N/m], n, v[0..9] [m/s], F[0..9] [N])``: the spring
    carries ``F = k_s (x - x_d)`` with ``x_d`` the damper's stroke
    (``estate[e, 0]``), which moves at the curve's velocity for ``F``
    (:func:`_curve_velocity`, explicit Euler over ``dt`` [s]).  Nothing at
    rest.  Returns the element force ``-F`` along its axis as ``(f0, f1, f2)``.
    """
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    ax = int(p[0])
    x = u0 if ax == 0 else (u1 if ax == 1 else u2)
    if init:
        estate[e, 0] = x
    if static or init:
        fs = 0.0
    else:
        fs = p[1] * (x - estate[e, 0])
        if commit:
            n = int(p[2])
            vd = _curve_velocity(p[3:13], p[13:23], n, fs)
            estate[e, 0] += dt * vd
    if ax == 0:
        f0 = -fs
    elif ax == 1:
        f1 = -fs
    else:
        f2 = -fs
    return f0, f1, f2


@njit(cache=True)
def element_forces(q, v, s_ref, V, pos0, geo, etype, ea, eb, epoint, eda, edb, eparam,
                   estate, static, F, dt, commit, init=False):
    """Add all connection element forces to F (NB, 6); update element states if commit.

    ``init`` resets the history states to the current deflections (friction
    sticks unloaded, series dampers relaxed), as at the start of a run.

    The bodies' track frames are looked up once (:func:`body_frames`).
    Per element: its deflection and rate (:func:`_get_element_motion`), the
    force of its type (:func:`_get_spring_force`, :func:`_get_friction_force`,
    :func:`_get_bump_force`, :func:`_get_shear_force`,
    :func:`_get_series_force`), applied ``+f`` at body ``b`` and ``-f`` at
    body ``a`` (:func:`_apply`), rotated from the element frame (heading
    ``he``) into the body's track frame (heading ``h``) by ``cos(he - h) = cos
    he cos h + sin he sin h`` and ``sin(he - h) = sin he cos h - cos he sin h``
    from the sines and cosines already at hand (the element frame's and
    :func:`body_frames`'), not two more trigonometric calls per body: the same
    rotation to round-off (about 1e-16 absolute).

    An element between the same two bodies as the element before it and at the
    same x offset has that element's frame (:func:`_get_element_frame`: a frame
    look-up and two trigonometric calls less); at the same point (and body
    offsets) its motion too: a suspension point's spring, damper and bump stops
    follow one another (the container wagon's 66 elements take 28 frames and 38
    motions).  The same operations on the same values: bit-identical.
    """
    NE = etype.size
    bf = np.empty((pos0.shape[0], NBF))
    body_frames(q, s_ref, pos0, geo, bf)
    # the element before's frame and motion (see the docstring: reused by the next
    # element between the same bodies at the same x offset, or the same point)
    pa_ = -2
    pb_ = -2
    px = np.nan
    same_point = False
    Xe = Ye = he = ke = ce = se = 0.0
    u0 = u1 = u2 = r0 = r1 = r2 = w0 = w1 = w2 = wr0 = wr1 = wr2 = ha = hb = 0.0
    for e in range(NE):
        a = ea[e]
        b = eb[e]
        da = eda[e]
        db = edb[e]
        pt = epoint[e]
        if e > 0 and a == pa_ and b == pb_ and pt[0] == px:
            # same bodies, same x offset: the same element frame; at the same point
            # (and body offsets) the same motion too
            same_point = (pt[1] == epoint[e - 1, 1] and pt[2] == epoint[e - 1, 2]
                          and da[0] == eda[e - 1, 0] and da[1] == eda[e - 1, 1]
                          and da[2] == eda[e - 1, 2] and db[0] == edb[e - 1, 0]
                          and db[1] == edb[e - 1, 1] and db[2] == edb[e - 1, 2])
        else:
            same_point = False
            Xe, Ye, he, ke, ce, se = _get_element_frame(q, s_ref, geo, a, b, pt)
            pa_ = a
            pb_ = b
            px = pt[0]
        if not same_point:
            (u0, u1, u2, r0, r1, r2, w0, w1, w2, wr0, wr1, wr2, ha,
             hb) = _get_element_motion(q, v, V, pos0, a, b, da, db, pt, bf, Xe, Ye, he, ke, ce,
                                       se)
        p = eparam[e]
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        m0 = 0.0
        m1 = 0.0
        m2 = 0.0
        t = etype[e]
        if t == E_SPRING:
            f0, f1, f2, m0, m1, m2 = _get_spring_force(p, static, u0, u1, u2, r0, r1, r2,
                                                       w0, w1, w2, wr0, wr1, wr2)
        elif t == E_FRICTION:
            f0, f1, f2 = _get_friction_force(p, estate, e, static, commit, init, u0, u1, u2)
        elif t == E_BUMP:
            f0, f1, f2 = _get_bump_force(p, u0, u1, u2)
        elif t == E_SHEAR:
            f0, f1, f2, m0, m1 = _get_shear_force(p, static, u0, u1, u2, w0, w1, w2)
        elif t == E_SERIES:
            f0, f1, f2 = _get_series_force(p, estate, e, static, commit, init, dt, u0, u1, u2)
        # apply +f at b, -f at a (element frame -> body frames)
        _apply(F, b, f0, f1, f2, m0, m1, m2, ce * bf[b, BF_CH] + se * bf[b, BF_SH],
               se * bf[b, BF_CH] - ce * bf[b, BF_SH], db)
        if a >= 0:
            _apply(F, a, -f0, -f1, -f2, -m0, -m1, -m2, ce * bf[a, BF_CH] + se * bf[a, BF_SH],
                   se * bf[a, BF_CH] - ce * bf[a, BF_SH], da)


@njit(cache=True)
def _apply(F, i, f0, f1, f2, m0, m1, m2, c, s, d):
    """Add an element's force ``(f0, f1, f2)`` [N] and moment ``(m0, m1, m2)``
    [N m] (element frame) acting at point ``d`` [m] of body ``i``; ``c, s`` the
    cosine and sine of the element frame's heading less the body's."""
    fx = c * f0 - s * f1
    fy = s * f0 + c * f1
    F[i, 0] += fx
    F[i, 1] += fy
    F[i, 2] += f2
    F[i, 3] += d[1] * f2 - d[2] * fy + c * m0 - s * m1
    F[i, 4] += d[2] * fx - d[0] * f2 + s * m0 + c * m1
    F[i, 5] += d[0] * fy - d[1] * fx + m2


#: Rows of the candidate buffer per table slot K: matched candidates, then
#: those of the section before and of the section after that have no match
#: (:func:`lookup_faded`).
CANDIDATE_ROWS_PER_SLOT = 3
#: Most rails (part indices) of one side that :func:`lookup_faded` tells apart;
#: a rail of a higher index is always treated as beginning or ending.
TREND_PARTS = 32


#: Interpolate a rail that moves against the route frame between two sections at
#: a fixed shift relative to itself where its contacts do not match
#: (:func:`rail_frame_shift`).
RAIL_FRAME_SHIFT = True
#: Smallest lateral move [m] of a rail between two sections that
#: :func:`rail_frame_shift` treats as a move (float32 storage of the offsets).
RAIL_SHIFT_MIN = 1.0e-6


@njit(cache=True, inline="always")
def _unmatched_rails(pa, pb, match, used_b):
    """Which rails (part index below ``TREND_PARTS``) have a candidate left
    unmatched in section ``a`` (``open_a``) and in section ``b`` (``open_b``),
    after :func:`match_candidates` (and :func:`match_continuing_rails`).

    A candidate that only one section has is faded in or out over the interval
    (weight ``f`` or ``1 - f``) where the other section has every contact of
    that rail matched: the contact begins or ends beside the rail's continuing
    ones (a second contact of the nose forming as the nose widens), there is
    no contact in the other section that it could be a jump of.  Taken from the
    nearer section at full weight, as the table's look-up does, it added its
    whole penetration at the interval's midpoint: a step of 1.6-1.7 x Q0 in Q
    within one 0.25 ms step at tip + 0.166 m of the 1:9 R190 nose, the last
    flag of the 5 and 10 km/h seed-000 rigid passes (issue 8, docs/turnout-pass.md
    "A contact that begins beside a continuing one").  Where the rail has an
    unmatched candidate in both sections, the contact jumps along the profile
    and the nearer section's is taken as before (fading both made the result
    depend on the discrete matching).
    """
    K = pa.shape[0]
    open_a = np.zeros(TREND_PARTS, np.bool_)
    open_b = np.zeros(TREND_PARTS, np.bool_)
    for k in range(K):
        if 0 <= pa[k] < TREND_PARTS and match[k] < 0:
            open_a[pa[k]] = True
        if 0 <= pb[k] < TREND_PARTS and not used_b[k]:
            open_b[pb[k]] = True
    return open_a, open_b


@njit(cache=True)
def rail_frame_shift(fields, part, zc_tab, roll_tab, side, ia, ib, y0, dy, ya, yb, fs, p, tol,
                     out, outpart, weight, n, extra):
    """Candidates of rail ``p`` between table rows ``ia`` and ``ib`` (two sections),
    each looked up at the wheelset's shift relative to that rail.

    Where a rail moves laterally against the route frame between two sections
    (the straight stock rail behind the curved switch rail's tip: its gauge face
    lies the switch-rail top width ``w`` behind the route's gauge line, and
    ``w`` changes by about 7 mm/m 0.5 m from the 1:9 toe, 0.74 mm over a 0.1 m
    section interval), a contact jump of that rail (flange root -> flange flank)
    lies at a different route-frame shift in the two sections.  A wheelset
    between the two jump positions then meets the state before the jump in one
    section and after it in the other; their candidates do not match, and the
    nearer section's set replaces the other at the interval's midpoint: the
    load-carrying flange-root contact vanished there in the 1:9 R190 diverging
    trailing pass (issue 8) and the wheel fell and was thrown.  Here the rail's
    candidates are taken at the same position relative to the rail in both
    sections: at ``ya = y - sg f d`` in section ``a`` and ``yb = y + sg (1 - f)
    d`` in section ``b`` (``d`` the rail's move ``offset_y(b) - offset_y(a)``
    [m], side frame, outward; ``sg`` +1 left, -1 right; ``f`` the position in
    the interval), i.e. the rail's own position is interpolated linearly and
    the wheel is placed against it; the rail's shape change (switch-rail
    lowering, nose width) is interpolated as before.  Matched candidates
    (same contact within ``tol``, then the same rail within ``S_BLEND``) are
    blended with ``f``, the rest taken from the nearer section or, beside
    contacts that all continue, faded (:func:`_unmatched_rails`).  For a contact
    whose fields vary linearly with the shift both lookups give the same
    result (the move cancels); they differ where the contact jumps.

    Appends to ``out``/``outpart``/``weight``: matched ones at row ``n`` while
    ``n < K``, others from row ``extra``; returns the new ``(n, extra)``.
    """
    Ny = fields.shape[2]
    K = fields.shape[3]
    nrow = out.shape[0]
    a = np.empty((K, NFIELD))
    b = np.empty((K, NFIELD))
    pa = np.empty(K, np.int16)
    pb = np.empty(K, np.int16)
    ta = (ya - y0) / dy
    ja = min(int(ta), Ny - 2)
    tb = (yb - y0) / dy
    jb = min(int(tb), Ny - 2)
    _row_candidates(fields, part, zc_tab, roll_tab, side, ia, ja, ta - ja, a, pa, tol)
    _row_candidates(fields, part, zc_tab, roll_tab, side, ib, jb, tb - jb, b, pb, tol)
    match, used_b = match_candidates(a, pa, b, pb, p, tol)
    open_a, open_b = _unmatched_rails(pa, pb, match, used_b)
    for k in range(K):
        if pa[k] != p:
            continue
        best = match[k]
        if best >= 0:
            r = n if n < K else extra
            if r >= nrow:
                continue
            for f in range(NFIELD):
                out[r, f] = a[k, f] + fs * (b[best, f] - a[k, f])
            if n < K:
                n += 1
            else:
                extra += 1
            outpart[r] = p
            weight[r] = 1.0
            continue
        # a contact that ends beside the rail's continuing ones fades out
        wk = (1.0 - fs) if not open_b[p] else (1.0 if fs < 0.5 else 0.0)
        if wk > 0.0 and extra < nrow:
            for f in range(NFIELD):
                out[extra, f] = a[k, f]
            outpart[extra] = p
            weight[extra] = wk
            extra += 1
    for m in range(K):
        if pb[m] != p or used_b[m] or extra >= nrow:
            continue
        wm = fs if not open_a[p] else (1.0 if fs >= 0.5 else 0.0)
        if wm > 0.0:
            for f in range(NFIELD):
                out[extra, f] = b[m, f]
            outpart[extra] = p
            weight[extra] = wm
            extra += 1
    return n, extra


@njit(cache=True)
def match_continuing_rails(a, pa, b, pb, match, used_b):
    """Pair the candidates of two sections' rows that lie on one physical rail
    under two part names (a closure rail that continues as its wing rail past
    the knuckle; a crossing nose that continues as the leg rail).

    A rail's part name changes at a section boundary, not at a physical joint:
    the closure rail bends at the knuckle and runs on as the wing rail, the
    same steel.  :func:`match_candidates` pairs only candidates of the same
    part, so the contact the wheel rides on ends (faded out) in one section
    and a new one appears in the other.  Where the other section already has
    a part of that name (the other route's wing rail, met by the flange back)
    the new one was taken at full weight from the interval's midpoint, on top
    of the faded one: 1.32 x the contact stiffness for a continuous contact.

    Here a candidate of ``a`` with no match is paired with one of ``b`` with
    no match of another part when both are running-surface (not lateral)
    contacts, the ``a`` part has no running-surface candidate in ``b`` and the
    ``b`` part none in ``a`` (one name ends where the other begins), and the
    two are the same contact: wheel coordinate ``F_YW`` and contact point
    ``F_Y`` (side frame) each within ``S_BLEND`` [m].  Nearest ``F_YW``
    first.  Updates ``match``/``used_b`` in place; returns a (K,) boolean,
    True for a candidate of ``a`` paired here.
    """
    K = a.shape[0]
    vert_a = np.zeros(TREND_PARTS, np.bool_)
    vert_b = np.zeros(TREND_PARTS, np.bool_)
    for k in range(K):
        if 0 <= pa[k] < TREND_PARTS and a[k, F_LAT] < 0.5:
            vert_a[pa[k]] = True
        if 0 <= pb[k] < TREND_PARTS and b[k, F_LAT] < 0.5:
            vert_b[pb[k]] = True
    cross = np.zeros(K, np.bool_)
    for k in range(K):
        if (pa[k] < 0 or pa[k] >= TREND_PARTS or match[k] >= 0 or a[k, F_LAT] >= 0.5
                or vert_b[pa[k]]):
            continue
        best = -1
        bestd = S_BLEND
        for m in range(K):
            if (pb[m] < 0 or pb[m] >= TREND_PARTS or used_b[m] or pb[m] == pa[k]
                    or b[m, F_LAT] >= 0.5 or vert_a[pb[m]]):
                continue
            if abs(a[k, F_Y] - b[m, F_Y]) > S_BLEND:
                continue
            d = abs(a[k, F_YW] - b[m, F_YW])
            if d <= bestd:
                bestd = d
                best = m
        if best >= 0:
            used_b[best] = True
            match[k] = best
            cross[k] = True
    return cross


@njit(cache=True)
def lookup_faded(s_grid, y0, dy, fields, part, sec, zc_tab, roll_tab, side, s, y, tol, out,
                 outpart, weight):
    """Candidates of one wheel at (s, y), with a contact that begins or ends faded in.

    As :func:`simcore.contact.track_tables._lookup` (same matching of the
    candidates of the two sections around ``s``: the same contact within
    ``tol``, then the same rail within ``S_BLEND``), except for a candidate
    that only one of the two sections has (a rail that begins or ends, such
    as a crossing nose or a switch rail tip, or a contact that jumps along
    the profile).  The table lookup takes such a candidate from the nearer
    section, so it appears at the interval's midpoint with its full
    penetration: a step in the normal force (the nose-tip spikes of issue 8).
    Here a candidate of a rail that the other section does not have at all
    (the rail begins or ends in the interval) is kept over the whole interval
    with ``weight`` (the factor on its Hertz constant ``C``): ``1 - f`` for a
    rail that ends, ``f`` for one that begins, ``f = (s - s_i) / (s_i+1 -
    s_i)``.  That is the linear interpolation in ``s`` that a matched
    candidate's fields get, with ``C = 0`` at the section that lacks the
    rail, so the normal force and the contact stiffness are continuous in
    ``s``; the fade length is the table's section spacing (0.02 m at a
    crossing, 0.1 m along a switch in the catalogue turnouts; refining the
    sections shortens it, which the convergence study checks).  The contact
    geometry of a faded candidate (position, angle, radii, gap) is that of its
    own section.  A candidate whose rail both sections have but that finds no
    match (a contact jumping along the profile, or merging with another) is
    taken from the nearer section as before: fading those too made the
    result depend on the matching (a discrete decision that flips with the
    lateral shift and with float rounding), which the mirror-symmetry and
    step-halving tests showed.  Except where every contact of that rail in
    the other section is matched: then the candidate begins or ends beside
    continuing ones and is faded as well (:func:`_unmatched_rails`).  Unless
    that rail moved against the route frame between the two sections (its
    ``F_OFFY`` differs): then all its
    candidates are looked up at the wheel's shift relative to the rail
    (:func:`rail_frame_shift`), where the jump of the two sections coincides.
    A contact that continues on the same physical rail under another part
    name (closure -> wing at the knuckle) is matched and blended as one
    (:func:`match_continuing_rails`), not faded out under one name while
    the other appears.

    Parameters
    ----------
    out : ndarray (3K, NFIELD)
        Filled with the candidates: matched ones first, then the unmatched
        ones of both sections; ``outpart`` (3K,) their rail index (-1 empty)
        and ``weight`` (3K,) their factor [-] in 0..1.

    Returns
    -------
    zc, roll, inside
        Rigid wheelset height [m] and roll [rad] there; ``inside`` False when
        ``y`` is outside the table's lateral range.
    """
    K = fields.shape[3]
    return lookup_faded_with(s_grid, y0, dy, fields, part, sec, zc_tab, roll_tab, side, s, y,
                             tol, out, outpart, weight, np.empty((2, K, NFIELD)),
                             np.empty((2, K), np.int16), np.empty(K, np.int64),
                             np.empty(K, np.bool_))


@njit(cache=True)
def lookup_faded_with(s_grid, y0, dy, fields, part, sec, zc_tab, roll_tab, side, s, y, tol, out,
                      outpart, weight, ab, pab, match, used_b):
    """:func:`lookup_faded` with the caller's work arrays: ``ab`` (2, K, NFIELD) and
    ``pab`` (2, K) int16 for the two sections' candidates, ``match`` (K,) int64 and
    ``used_b`` (K,) bool for their pairing (:func:`contact_forces` allocates them once
    a step for its eight to sixteen look-ups instead of six arrays in each).

    Where every candidate of both sections finds its match (plain track, and most
    of a turnout), the candidates are the matched blends in the order of section
    ``a``: the general path's result (no rail is faded, shifted or renamed then:
    :func:`match_continuing_rails`, :func:`_unmatched_rails` and the rail-shift
    test act on unmatched candidates only), taken without building its per-rail
    arrays: the same bits.
    """
    Ns = s_grid.size
    Ny = fields.shape[2]
    K = fields.shape[3]
    nrow = out.shape[0]
    for r in range(nrow):
        outpart[r] = -1
        weight[r] = 0.0
    t = (y - y0) / dy
    if not (t >= 0.0 and t <= Ny - 1):
        return np.nan, np.nan, False
    j = int(t)
    if j > Ny - 2:
        j = Ny - 2
    fy = t - j
    if Ns == 1 or s <= s_grid[0]:
        i = 0
        fs = 0.0
    elif s >= s_grid[Ns - 1]:
        i = Ns - 2
        fs = 1.0
    else:
        i = np.searchsorted(s_grid, s) - 1
        fs = (s - s_grid[i]) / (s_grid[i + 1] - s_grid[i])
    if Ns == 1:
        zc, roll = _row_candidates(fields, part, zc_tab, roll_tab, side, sec[0], j, fy, out,
                                   outpart, tol)
        for k in range(K):
            weight[k] = 1.0
        return zc, roll, True
    a = ab[0]
    b = ab[1]
    pa = pab[0]
    pb = pab[1]
    # (a candidate's fields are read below only where its part is a rail)
    za, ra = row_candidates_sparse(fields, part, zc_tab, roll_tab, side, sec[i], j, fy, a, pa,
                                   tol)
    zb, rb = row_candidates_sparse(fields, part, zc_tab, roll_tab, side, sec[i + 1], j, fy, b,
                                   pb, tol)
    zc = za + fs * (zb - za)
    roll = ra + fs * (rb - ra)
    for k in range(K):
        match[k] = -1
        used_b[k] = False
    match_candidates_into(a, pa, b, pb, -1, tol, match, used_b)
    all_matched = True
    for k in range(K):
        if (pa[k] >= 0 and match[k] < 0) or (pb[k] >= 0 and not used_b[k]):
            all_matched = False
            break
    if all_matched:
        n = 0
        for k in range(K):
            if pa[k] < 0:
                continue
            best = match[k]
            for f in range(NFIELD):
                out[n, f] = a[k, f] + fs * (b[best, f] - a[k, f])
            outpart[n] = pa[k]
            weight[n] = 1.0
            n += 1
        return zc, roll, True
    # one rail under two part names (closure -> wing): one contact, blended
    cross = match_continuing_rails(a, pa, b, pb, match, used_b)
    # which rails each section has: a contact of a rail the other section lacks
    # (a rail that begins or ends) is faded; one whose rail is in both
    # sections but finds no match (a contact that jumps along the profile) is
    # taken from the nearer section, as the table's own look-up does
    in_a = np.zeros(TREND_PARTS, np.bool_)
    in_b = np.zeros(TREND_PARTS, np.bool_)
    off_a = np.zeros(TREND_PARTS)
    off_b = np.zeros(TREND_PARTS)
    for k in range(K):
        if 0 <= pa[k] < TREND_PARTS:
            in_a[pa[k]] = True
            off_a[pa[k]] = a[k, F_OFFY]
        if 0 <= pb[k] < TREND_PARTS:
            in_b[pb[k]] = True
            off_b[pb[k]] = b[k, F_OFFY]
    # a rail whose contacts in one section all continue in the other: a contact
    # of it that only the other section has begins (or ends) beside them, and is
    # faded as well (open_a/open_b: the rail has a contact left unmatched there)
    open_a, open_b = _unmatched_rails(pa, pb, match, used_b)
    # a rail in both sections whose contacts do not all match and that moves
    # against the route frame between them: looked up at a fixed shift
    # relative to itself (rail_frame_shift)
    shifted = np.zeros(TREND_PARTS, np.bool_)
    if RAIL_FRAME_SHIFT:
        for k in range(K):
            if 0 <= pa[k] < TREND_PARTS and match[k] < 0 and in_b[pa[k]]:
                shifted[pa[k]] = True
            if 0 <= pb[k] < TREND_PARTS and not used_b[k] and in_a[pb[k]]:
                shifted[pb[k]] = True
        sg = 1.0 if side == 0 else -1.0
        for p in range(TREND_PARTS):
            if not shifted[p]:
                continue
            d = off_b[p] - off_a[p]
            ya = y - sg * fs * d
            yb = y + sg * (1.0 - fs) * d
            ta = (ya - y0) / dy
            tb = (yb - y0) / dy
            if (abs(d) < RAIL_SHIFT_MIN or not (0.0 <= ta <= Ny - 1)
                    or not (0.0 <= tb <= Ny - 1)):
                shifted[p] = False
    # a rail looked up at its own shift takes all its candidates there
    # (rail_frame_shift): a continuing contact of it is left to that
    for k in range(K):
        if cross[k] and (shifted[pa[k]] or shifted[pb[match[k]]]):
            used_b[match[k]] = False
            match[k] = -1
            cross[k] = False
    n = 0
    extra = K
    for p in range(TREND_PARTS):
        if shifted[p]:
            d = off_b[p] - off_a[p]
            sg = 1.0 if side == 0 else -1.0
            n, extra = rail_frame_shift(fields, part, zc_tab, roll_tab, side, sec[i], sec[i + 1],
                                        y0, dy, y - sg * fs * d, y + sg * (1.0 - fs) * d, fs,
                                        p, tol, out, outpart, weight, n, extra)
    for k in range(K):
        if pa[k] < 0:
            continue
        if pa[k] < TREND_PARTS and shifted[pa[k]]:
            continue
        best = match[k]
        if best >= 0:
            r = n if n < K else extra
            if r >= nrow:
                continue
            for f in range(NFIELD):
                out[r, f] = a[k, f] + fs * (b[best, f] - a[k, f])
            # a contact continuing under another part name carries the name
            # of the nearer section (where its wear and records go)
            outpart[r] = pb[best] if cross[k] and fs >= 0.5 else pa[k]
            weight[r] = 1.0
            if n < K:
                n += 1
            else:
                extra += 1
            continue
        # faded: the rail ends, or nothing of it is left unmatched in b (a rail
        # that b lacks has nothing open there either)
        ends = pa[k] >= TREND_PARTS or not open_b[pa[k]]
        wk = (1.0 - fs) if ends else (1.0 if fs < 0.5 else 0.0)
        if wk > 0.0 and extra < nrow:
            for f in range(NFIELD):
                out[extra, f] = a[k, f]
            outpart[extra] = pa[k]
            weight[extra] = wk
            extra += 1
    for m in range(K):
        if pb[m] < 0 or used_b[m]:
            continue
        if pb[m] < TREND_PARTS and shifted[pb[m]]:
            continue
        begins = pb[m] >= TREND_PARTS or not open_a[pb[m]]
        wm = fs if begins else (1.0 if fs >= 0.5 else 0.0)
        if wm > 0.0 and extra < nrow:
            for f in range(NFIELD):
                out[extra, f] = b[m, f]
            outpart[extra] = pb[m]
            weight[extra] = wm
            extra += 1
    return zc, roll, True


@njit(cache=True, inline="always")
def _get_side_state(q, v, pos0, tr, trd, b, w, side, sg, y_rel, kw):
    """The wheelset's state in one side's frame, relative to that side's rail.

    Side frame: the track frame mirrored for the right wheel (``sg = -1``):
    lateral positive outward, vertical up.  Returns ``(ys, zs, roll_s, yaw_s,
    vy_s, vz_s, droll_s, wz_s, kap_s)``: lateral shift ``sg y_rel`` [m],
    height of the wheelset centre above the rail's deflected top [m], roll
    and yaw [rad], their rates [rad/s], the wheelset's lateral and vertical
    velocities relative to this side's rail [m/s], and the track curvature
    [1/m], all in the side frame.

    The creepages are the slip of the wheel over the rail surface, so the rail's
    own velocity is taken off the wheelset's ([Kalker1990]: the relative velocity
    of the bodies at the contact; the rail translates, it does not roll): laterally
    (outward) ``sg trd[w, 0] + trd[w, 1 + side]`` (the track piece, track frame +
    left, and the rail on it, outward), vertically (up) ``trd[w, 3 + side]``.  On
    the rigid track both are zero.  (Before issue 8's lateral-track diagnosis they
    were left out: a wheel rolling on a rail that moves with it then had the rail's
    velocity over ``V`` as spurious creepage, largest at low speed.)  The implicit
    step takes the rail velocities' creep damping too (:func:`_add_creep_damping`).
    """
    ys = sg * y_rel
    zs = (pos0[b, 2] + q[b, 2]) - tr[w, 3 + side]
    roll_s = sg * q[b, 3]
    yaw_s = sg * q[b, 5]
    vy_s = sg * v[b, 1] - (sg * trd[w, 0] + trd[w, 1 + side])
    vz_s = v[b, 2] - trd[w, 3 + side]
    droll_s = sg * v[b, 3]
    wz_s = sg * v[b, 5]
    kap_s = sg * kw
    return ys, zs, roll_s, yaw_s, vy_s, vz_s, droll_s, wz_s, kap_s


@njit(cache=True, inline="always")
def _get_penetration(cand, k, roll_s, zs, dr):
    """Rigid penetration of candidate ``k`` (the gap's closure, [m], > 0 in contact).

    A lateral (flange-back, check-rail) candidate has a horizontal gap:
    ``pen = -(gap + lever roll)``; a running-surface one a vertical gap
    ``g = gap - dr + zs + lever roll`` projected on the contact normal,
    ``pen = -g cos(delta)`` (``delta`` the contact angle [rad], ``dr`` the
    wheel's radius less that of its contact table, ``ws_dr`` [m], ``zs`` the
    wheelset height over the rail [m]).
    Returns ``(lateral, delta, cos delta, sin delta, pen)``.
    """
    lateral = cand[k, F_LAT] > 0.5
    delta = cand[k, F_DELTA]
    cd = math.cos(delta)
    sd = math.sin(delta)
    if lateral:
        pen = -(cand[k, F_GAP] + cand[k, F_LEVER] * roll_s)
    else:
        g = cand[k, F_GAP] - dr + zs + cand[k, F_LEVER] * roll_s
        pen = -g * cd
    return lateral, delta, cd, sd, pen


@njit(cache=True, inline="always")
def _get_gap_gradient(cand, k, lateral, td, cd, sg):
    """Gradient of the gap over the wheelset's lateral, vertical and roll
    coordinates (track frame) and this side's rail lateral and vertical
    deflections, and the penetration per unit gap.

    Returns ``(gy, gz, glat, gvert, proj, gr)`` (dimensionless but ``gr``
    [m/rad]): a horizontal gap moves with the wheelset shift, roll about the
    wheel point's radius and the rail's lateral deflection (``proj = 1``); a
    vertical one with ``-tan(delta)`` of the shift, the height and the rail's
    deflections (``proj = cos delta``; ``td = tan delta``, computed once a candidate
    for this and :func:`_get_contact_point`).
    """
    if lateral:
        gy, gz, glat, gvert, proj = sg, 0.0, -1.0, 0.0, 1.0
    else:
        gy, gz, glat, gvert, proj = -td * sg, 1.0, td, -1.0, cd
    gr = cand[k, F_LEVER] * sg
    return gy, gz, glat, gvert, proj, gr


@njit(cache=True, inline="always")
def _set_implicit_candidate(cg, w, side, k, C, pen, proj, gy, gz, gr, glat, gvert, gt, bear):
    """Hand a candidate near contact to the rails' implicit update
    (:func:`local_newton`): its Hertz constant ``C`` [N/m^1.5], penetration
    [m], projection and gap gradient (as :func:`_get_gap_gradient`; ``gt`` over
    the track piece's lateral position, track frame + left), and whether its rail
    part is held by the bearers (``bear``, :func:`_on_bearers`: then ``glat = 0``
    and its lateral reaction loads the track piece; ``CG_FB`` starts at 0 and
    :func:`contact_forces` sets it once the candidate carries a force)."""
    cg[w, side, k, CG_ON] = 1.0
    cg[w, side, k, CG_C] = C
    cg[w, side, k, CG_PEN] = pen
    cg[w, side, k, CG_PROJ] = proj
    cg[w, side, k, CG_GY] = gy
    cg[w, side, k, CG_GZ] = gz
    cg[w, side, k, CG_GR] = gr
    cg[w, side, k, CG_GLAT] = glat
    cg[w, side, k, CG_GVERT] = gvert
    cg[w, side, k, CG_GT] = gt
    cg[w, side, k, CG_BEAR] = 1.0 if bear else 0.0
    cg[w, side, k, CG_FB] = 0.0
    cg[w, side, k, CG_NH] = 0.0


@njit(cache=True, inline="always")
def _get_penetration_rate(v, trd, b, w, side, sg, proj, gy, gz, gr, glat, gvert, gt, bear):
    """Rate of a candidate's penetration from the wheelset's and its rails' motion [m/s].

    ``dpen/dt = -proj (gy vy + gz vz + gr droll + glat (dx_lat + sg dy_t) + gvert
    dx_vert)`` (track frame velocities of wheelset body ``b`` [m/s, rad/s], this
    side's rail deflection rates ``trd[w, 1 + side]`` (lateral, outward) and
    ``trd[w, 3 + side]`` (vertical, up) and the track piece's ``trd[w, 0]``
    [m/s]); positive when the contact closes.  A candidate on a part held by the
    bearers (``bear``, :func:`_on_bearers`) has ``glat = 0`` and moves with the track
    piece only: ``glat (dx_lat + sg dy_t)`` becomes ``gt dy_t``.  The same gradient as the
    implicit step (:func:`local_newton`), so that the rate at the start of a step
    is the backward-Euler rate ``(pen - pen0) / dt`` of the step before.  The
    part from rolling along ``s`` over a changing section is
    :func:`_get_rolling_penetration_rate`'s (added by the caller).
    """
    if bear:
        lat = gt * trd[w, 0]
    else:
        lat = glat * (trd[w, 1 + side] + sg * trd[w, 0])
    rate = gy * v[b, 1] + gz * v[b, 2] + gr * v[b, 3] + lat + gvert * trd[w, 3 + side]
    return -proj * rate


#: Step along s [m] of the gap's s derivative (:func:`_get_rolling_penetration_rate`).
S_DERIVATIVE = 1e-4


@njit(cache=True, inline="always")
def _get_rolling_penetration_rate(cand, cand2, cpart, cpart2, k, proj, vx):
    """Penetration rate of candidate ``k`` from rolling along ``s`` [m/s]:
    ``-proj vx dgap/ds`` with ``vx`` [m/s] the wheelset's speed along the
    track and ``dgap/ds`` from the candidate ``S_DERIVATIVE`` further on
    (``cand2``; the table's gap is linear in ``s`` between sections, so this is
    its slope there).  A wheel that follows a rising or falling rail with a
    steady penetration has ``dpen/dt = 0``: its vertical velocity is matched by
    this term.  Zero where the candidate further on is another one (another
    rail, or a contact more than 1 mm away on the wheel)."""
    if cpart2[k] != cpart[k] or abs(cand2[k, F_YW] - cand[k, F_YW]) > 1e-3:
        return 0.0
    return -proj * vx * (cand2[k, F_GAP] - cand[k, F_GAP]) / S_DERIVATIVE


@njit(cache=True, inline="always")
def hunt_crossley_force(C, pen, rate, chi):
    """Normal force of a damped Hertz contact (Hunt-Crossley) and its tangent.

    ``N = C pen^1.5 (1 + chi rate)``, clamped at ``N >= 0`` (no tensile force
    when the contact opens fast), [HuntCrossley1975]: ``C`` [N/m^1.5] the Hertz
    constant, ``pen`` [m] the penetration (> 0 in contact), ``rate`` [m/s] its
    rate (> 0 closing), ``chi = 1.5 alpha`` [s/m] with ``alpha`` the damping
    factor of :class:`simcore.dynamics.integrate.RunSettings.contact_damping`
    (coefficient of restitution ``e ~ 1 - alpha v_impact``).  The damping
    force is continuous at first touch (it vanishes with ``pen``) and zero at
    rest (``rate = 0``).  Returns ``(N [N], dN/dpen [N/m], dN/drate [N s/m])``.
    """
    if pen <= 0.0:
        return 0.0, 0.0, 0.0
    H = C * pen ** 1.5
    f = 1.0 + chi * rate
    if f <= 0.0:
        return 0.0, 0.0, 0.0
    return H * f, 1.5 * C * math.sqrt(pen) * f, H * chi


@njit(cache=True, inline="always")
def _get_contact_point(cand, k, lateral, td, a0, dr, roll_s, sin_yaw):
    """Contact point relative to the wheelset centre (side frame) [m] and the
    rolling radius there.

    The wheel centre sits at ``-A sin(yaw)`` (``A`` the half gauge of the
    wheel point, ``a0 + F_YW``; ``sin_yaw`` the sine of the side-frame yaw,
    :func:`_get_wheel_rotation`); the contact-locus point leads it by ``r
    tan(delta) sin(yaw)`` on running surfaces (``td = tan delta``).  Across and
    up, the wheel point at ``A`` along the axle and radius ``r`` below it, with the
    wheelset's own side-frame roll ``roll_s`` [rad] (positive lifting this side):
    ``ry = A cos(roll) + r sin(roll)``, ``rz = A sin(roll) - r cos(roll)``.
    The table's ``F_Y - y``, ``F_Z - zc`` are the same point at the table's
    rigid roll at that side's shift; on a flexible track the two sides are
    looked up at different shifts (the rails deflect apart) and the wheelset's
    roll is not the table's, and that roll's ``A (roll_table - roll)`` in
    ``rz`` entered the creepages as a rolling-radius error (6.3 mm on the
    wheel opposite a flanging one at 1.6 mm gauge spread: the steering
    reversed, issue 8).  Returns ``(rx, ry, rz, rr)``.
    """
    A = a0 + cand[k, F_YW]
    rr = cand[k, F_R] + dr
    rx = -A * sin_yaw
    if not lateral:
        rx += rr * td * sin_yaw
    cr = math.cos(roll_s)
    sr = math.sin(roll_s)
    ry = A * cr + rr * sr
    rz = A * sr - rr * cr
    return rx, ry, rz, rr


@njit(cache=True, inline="always")
def _get_wheel_rotation(v, b, V, omega, kap_s, ys, droll_s, wz_s, roll_s, yaw_s):
    """What the creepages of all patches of a wheel share (side frame), computed
    once a wheel rather than once a patch: the wheelset's angular velocity
    ``Omega = (droll - omega sin yaw cos roll, omega cos yaw cos roll, w_z +
    omega sin roll)`` [rad/s] (spin ``omega`` about the axis ``(-sin yaw cos
    roll, cos yaw cos roll, sin roll)``), the centre's speed along the track
    ``V (1 - kappa ys) + dx`` [m/s] and ``sin yaw``.  Returns ``(Ox, Oy, Oz,
    vx0, sin_yaw)``."""
    sin_yaw = math.sin(yaw_s)
    Ox = droll_s - omega * sin_yaw * math.cos(roll_s)
    Oy = omega * math.cos(yaw_s) * math.cos(roll_s)
    Oz = wz_s + omega * math.sin(roll_s)
    vx0 = V * (1.0 - kap_s * ys) + v[b, 0]
    return Ox, Oy, Oz, vx0, sin_yaw


@njit(cache=True, inline="always")
def _get_creepages(V, Ox, Oy, Oz, vx0, vy_s, vz_s, rx, ry, rz, cd, sd):
    """Creepages ``(xi, eta, phi)`` [1, 1, 1/m] of a contact ([Kalker1990]).

    The absolute velocity of the wheel's material point (side frame), with
    the angular velocity ``Omega`` of the wheelset [rad/s] and the centre's
    velocity ``(vx0, vy, vz)`` (:func:`_get_wheel_rotation`), is ``v = (vx0,
    vy, vz) + Omega x r``; ``xi = vx / V``, ``eta`` its component in the
    contact plane across the rolling direction over ``V``, ``phi`` the spin
    ``Omega . n / V`` with ``n = (0, -sin delta, cos delta)``.
    """
    vx = vx0 + Oy * rz - Oz * ry
    vy = vy_s + Oz * rx - Ox * rz
    vz = vz_s + Ox * ry - Oy * rx
    xi = vx / V
    eta = (vy * cd + vz * sd) / V
    phi = (-Oy * sd + Oz * cd) / V
    return xi, eta, phi


@njit(cache=True, inline="always")
def _add_wheel_force(F, Fr, b, w, side, sg, N, Fx, Fy, Mz, rx, ry, rz, cd, sd):
    """Add a patch's force and moment to its wheelset and its reaction to the rail.

    Force on the wheel in the side frame ``f = (Fx, Fy cos d - N sin d, Fy
    sin d + N cos d)`` [N] (creep forces ``Fx, Fy`` [N] in the contact plane,
    normal force ``N`` [N], contact angle ``d``), and its moment about the
    wheelset centre ``r x f + Mz n`` [N m] with ``n = (0, -sin d, cos d)``.
    Side -> track frame: y and the x, z moment components flip with ``sg``.
    ``Fr[w, side]`` gets the opposite lateral and vertical force (on the
    rail).  Returns the wheel's lateral and vertical force ``(fY, fZ)`` [N].
    """
    fX = Fx
    fY = Fy * cd - N * sd
    fZ = Fy * sd + N * cd
    mX = ry * fZ - rz * fY
    mY = rz * fX - rx * fZ - Mz * sd
    mZ = rx * fY - ry * fX + Mz * cd
    F[b, 0] += fX
    F[b, 1] += sg * fY
    F[b, 2] += fZ
    F[b, 3] += sg * mX
    F[b, 4] += mY
    F[b, 5] += sg * mZ
    Fr[w, side, 0] -= fY
    Fr[w, side, 1] -= fZ
    return fY, fZ


@njit(cache=True, inline="always")
def _set_patch_record(rec, w, side, k, cand, part, N, a_, b_, xi, eta, phi, Fx, Fy, Mz,
                      delta, rr, pen, fY, fZ, rx):
    """Write a patch's row of the record (columns and units:
    :mod:`simcore.dynamics.patch_record`)."""
    rec[w, side, k, PR_N] = N
    rec[w, side, k, PR_A] = a_
    rec[w, side, k, PR_B] = b_
    rec[w, side, k, PR_XI] = xi
    rec[w, side, k, PR_ETA] = eta
    rec[w, side, k, PR_PHI] = phi
    rec[w, side, k, PR_FX] = Fx
    rec[w, side, k, PR_FY] = Fy
    rec[w, side, k, PR_MZ] = Mz
    rec[w, side, k, PR_YW] = cand[k, F_YW]
    rec[w, side, k, PR_YR] = cand[k, F_YR]
    rec[w, side, k, PR_ZR] = cand[k, F_ZR]
    rec[w, side, k, PR_DELTA] = delta
    rec[w, side, k, PR_R] = rr
    rec[w, side, k, PR_PART] = part + 1
    rec[w, side, k, PR_PEN] = pen
    rec[w, side, k, PR_FLAT] = fY
    rec[w, side, k, PR_FVERT] = fZ
    rec[w, side, k, PR_X] = rx


@njit(cache=True, inline="always")
def _add_contact_stiffness(Kw, Gv, w, side, C, pen, proj, gy, gz, gr, glat, gvert):
    """Add a patch's normal contact stiffness to the implicit step's ``Kw[w]``.

    Over the wheelset DOFs (track frame: x, y, z, roll, spin, yaw) and its rail
    deflections (side frames: ``6 + side`` lateral outward, ``8 + side``
    vertical up): ``K = -kn proj^2 G G^T`` with ``G`` the gradient of the gap
    (:func:`_get_gap_gradient`) and ``kn = dN/dpen = 1.5 C sqrt(pen)`` [N/m]
    the tangent of Hertz's ``N = C pen^1.5`` ([Hertz1882], [Johnson1985]).
    """
    kn = 1.5 * C * math.sqrt(pen)
    for r in range(10):
        Gv[r] = 0.0
    Gv[1] = gy
    Gv[2] = gz
    Gv[3] = gr
    Gv[6 + side] = glat
    Gv[8 + side] = gvert
    fac = kn * proj * proj
    for r in range(10):
        if Gv[r] == 0.0:
            continue
        for c in range(10):
            Kw[w, r, c] -= fac * Gv[r] * Gv[c]


@njit(cache=True, inline="always")
def _add_creep_damping(Cw, J, D, Cacc, w, side, C11, C22, C23, C33, G, V, a_, b_, xi, eta,
                       phi, Fx, Fy, rx, ry, rz, cd, sd, sg, bear=False):
    """Add a patch's creep-force damping to the implicit step's ``Cw[w]`` [N s/m].

    Linear theory ([Kalker1990]): ``(Fx, Fy, Mz) = -G ab (C11 xi, C22 eta +
    sqrt(ab) C23 phi, -sqrt(ab) C23 eta + ab C33 phi)`` with ``G`` [Pa] and
    the semi-axes ``a, b`` [m], scaled by the secant ``eps <= 1`` of the
    saturating law (``|(Fx, Fy)|`` over the linear one); the slip velocities
    ``(V xi, V eta, V phi)`` per DOF rate are the rows of ``J``,
    so ``Cw -= eps / V J^T D J`` (``Cacc`` (>= 11,) a work row); ``C11 .. C33``
    Kalker's coefficients at ``a_, b_``
    (:func:`simcore.dynamics.creep_kernels.kalker_at`, looked up once by the caller
    for this and the creep law).

    Columns: the wheelset's six track-frame rates; with an (11, 11) ``Cw[w]``
    (a flexible track) also the rails' deflection rates (``6 + side`` lateral
    outward, ``8 + side`` vertical up) and the track piece's (``10``, track frame
    + left), which the lateral slip loses (``-cos d``, ``-sin d``, ``-sg cos d``:
    the slip is relative to the rail, :func:`_get_side_state`).  Rows: the
    generalised creep forces on those coordinates (``J^T`` of the traction on
    the wheel: on the rail ``-Fy cos d`` outward and ``-Fy sin d`` up, as
    :func:`_add_wheel_force` gives it); none on the track piece, which the
    rails' springs load (:func:`local_newton`).  A patch on a rail part held by the
    bearers (``bear``, :func:`_on_bearers`) slips over the track piece, not over the
    running rail's lateral deflection: its column ``6 + side`` is zero, and its
    lateral reaction is a force on the track piece (row ``10``) instead of on the
    rail (row ``6 + side`` zero); vertically it stays on the rail (``8 + side``).
    """
    ab = a_ * b_
    cab = math.sqrt(ab)
    f11 = G * ab * C11
    f22 = G * ab * C22
    f23 = G * ab * cab * C23
    f33 = G * ab * ab * C33
    # secant of the saturating law relative to linear theory
    Fl = math.hypot(f11 * xi, f22 * eta + f23 * phi)
    eps = math.hypot(Fx, Fy) / Fl if Fl > 0.0 else 1.0
    if eps > 1.0:
        eps = 1.0
    n = Cw.shape[1]
    for r in range(3):
        for c in range(n):
            J[r, c] = 0.0
    J[0, 0] = 1.0
    J[0, 4] = rz
    J[0, 5] = -ry * sg
    J[1, 1] = cd * sg
    J[1, 2] = sd
    J[1, 3] = (-rz * cd + ry * sd) * sg
    J[1, 4] = -rx * sd
    J[1, 5] = rx * cd * sg
    J[2, 4] = -sd
    J[2, 5] = cd * sg
    if n > 6:
        J[1, 6 + side] = 0.0 if bear else -cd
        J[1, 8 + side] = -sd
        J[1, 10] = -cd * sg
    D[0, 0] = f11
    D[1, 1] = f22
    D[1, 2] = f23
    D[2, 1] = -f23
    D[2, 2] = f33
    sc = eps / V
    # Cacc[c] = sum over i, j of J[i, r] D[i, j] J[j, c], in the order i, j as
    # written out; the terms left out (J[i, r] D[i, j] = 0: D has five entries of
    # nine) are exact zeros, and adding a zero to a sum that starts at +0.0 leaves
    # it unchanged: the same bits as the full double loop
    for r in range(n if bear else min(n, 10)):
        for c in range(n):
            Cacc[c] = 0.0
        for i in range(3):
            Jir = J[i, r]
            if Jir == 0.0:
                continue
            for j in range(3):
                t = Jir * D[i, j]
                if t == 0.0:
                    continue
                for c in range(n):
                    Cacc[c] += t * J[j, c]
        for c in range(n):
            Cw[w, r, c] -= sc * Cacc[c]


@njit(cache=True, inline="always")
def _on_bearers(bearer, ti, side, p):
    """Whether rail part ``p`` of side ``side`` of table ``ti`` is held laterally by
    the bearers rather than by its running rail's lateral deflection.

    ``bearer`` is the flat per-part support table of
    :meth:`simcore.dynamics.integrate.TrackModel.bearer_array`: ``bearer[0] = NP``
    (parts per side; 0 switches the distinction off, as on the rigid track), then
    ``bearer[1 + (2 ti + side) NP + p]`` = 1 for a part on the bearers (check rail,
    wing rail, crossing nose), 0 for one on the running rail (plain, stock, switch
    and closure rails).
    """
    n_p = int(bearer[0])
    if p < 0 or p >= n_p:
        return False
    return bearer[1 + (2 * ti + side) * n_p + p] > 0.5


@njit(cache=True, inline="always")
def _mark_bearers(bearer, ti, side, cpart, onb):
    """``onb[k]``: candidate ``k`` is on a part held by the bearers
    (:func:`_on_bearers`); returns how many are."""
    n = 0
    for k in range(cpart.size):
        onb[k] = cpart[k] >= 0 and _on_bearers(bearer, ti, side, cpart[k])
        if onb[k]:
            n += 1
    return n


@njit(cache=True, inline="always")
def _merge_bearer_candidates(bearer, ti, side, cand, cpart, cwt, candb, cpartb, cwtb, onb):
    """Replace the bearer-held candidates of a look-up at the wheelset's position
    relative to the running rail (``cand``, ``cpart``, ``cwt``) by those of a look-up
    at its position relative to the bearers (``candb`` ...): the running-rail parts'
    candidates keep their slots, the bearer parts' fill the other slots in order.
    ``onb[k]`` marks the slots filled from ``candb``.  Returns how many bearer
    candidates found no free slot (dropped: the two look-ups are a few mm apart and
    give each part about as many candidates, and the buffer holds
    :data:`CANDIDATE_ROWS_PER_SLOT` rows a table slot; the count is not recorded in a
    run, so whether it ever happens is not measured)."""
    K2 = cpart.size
    j = 0
    for k in range(K2):
        onb[k] = False
        if cpart[k] >= 0 and not _on_bearers(bearer, ti, side, cpart[k]):
            continue
        while j < K2 and not (cpartb[j] >= 0 and _on_bearers(bearer, ti, side, cpartb[j])):
            j += 1
        if j < K2:
            for f in range(cand.shape[1]):
                cand[k, f] = candb[j, f]
            cpart[k] = cpartb[j]
            cwt[k] = cwtb[j]
            onb[k] = True
            j += 1
        else:
            cpart[k] = -1
    lost = 0
    while j < K2:
        if cpartb[j] >= 0 and _on_bearers(bearer, ti, side, cpartb[j]):
            lost += 1
        j += 1
    return lost


@njit(cache=True)
def contact_forces(q, v, tr, trd, s_ref, V, pos0, geo, ws_body, ws_table, ws_dr, ws_r0, a0,
                   t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol,
                   law, ktab, mu, G, lp0, lp1, lp2, lp3, static,
                   F, Fr, Cw, Kw, kfac, rec, cg, ok, bearer, chi=0.0):
    """Wheel-rail forces of every wheelset.

    Adds forces to F (NB, 6); fills Fr (NW, 2, 2) forces on the rails (side
    frame: lateral outward, vertical up), Cw (NW, 6, 6) creep damping (NW, 11, 11
    on a flexible track: with the rails' and track piece's rates,
    :func:`_add_creep_damping`) and
    Kw (NW, 10, 10) contact stiffness over the wheelset DOFs and its four rail
    deflections for the implicit step, kfac (NW, 2) support stiffness factor
    under the most loaded patch, rec (NW, 2, 2K, NPR) patch records, and
    cg (NW, 2, 2K, NCG) what the rails' nonlinear implicit update needs of
    every candidate (:func:`local_newton`).
    ``ok[w]`` is 0 when the wheelset is outside the contact table.
    ``chi = 1.5 alpha`` [s/m] (``alpha`` the Hunt-Crossley damping factor,
    ``RunSettings.contact_damping``; 0: an undamped Hertz spring, as before):
    with ``chi > 0`` the normal force is :func:`hunt_crossley_force` at the
    penetration rate :func:`_get_penetration_rate` (not in a static call), the
    contact ellipse follows the elastic part ``C pen^1.5`` and the creep law's
    traction bound the whole ``N``.

    Per-part lateral support (flexible tracks; ``bearer``, :func:`_on_bearers`): a
    candidate on a check rail, wing rail or crossing nose is held by the bearers,
    i.e. by the track piece (lateral position ``tr[w, 0]``, track frame + left), not
    by its side's running-rail deflection ``tr[w, 1 + side]``.  Its gap is looked up
    at the wheelset's position relative to the track piece, ``q_y - tr[w, 0]``
    (:func:`_merge_bearer_candidates`), its slip is over the track piece's velocity,
    its gap gradient over the rail's lateral deflection is zero (``glat = 0``; over
    the track piece ``gt``, as for a running-rail candidate), and its lateral
    reaction is a force on the track piece (``cg[..., CG_FB]``, taken by
    :func:`step` and :func:`local_newton`) instead of on the rail (``Fr[..., 0]``).
    Vertically it stays on its side's rail deflection.  A check rail's flange-back
    force then no longer moves the running rail, and the nose and the check rail
    keep their distance (the check gauge) whatever the running rails do.

    Per wheel and contact candidate, in order: the side-frame state
    (:func:`_get_side_state`), the penetration (:func:`_get_penetration`)
    and gap gradient (:func:`_get_gap_gradient`), Hertz's normal force
    ``N = C pen^1.5`` [N] with the semi-axes ``a, b = (A1, B1) N^(1/3)`` [m]
    ([Hertz1882]), the contact point (:func:`_get_contact_point`), the
    creepages (:func:`_get_creepages`, with the wheel's rotation once a wheel,
    :func:`_get_wheel_rotation`), the creep law
    (:func:`simcore.dynamics.creep_kernels.creep_law`), the forces
    (:func:`_add_wheel_force`), the record (:func:`_set_patch_record`) and the
    implicit step's stiffness and damping (:func:`_add_contact_stiffness`,
    :func:`_add_creep_damping`).
    """
    s0, ds, hd, Xg, Yg, kg = geo
    NW = ws_body.size
    K2 = rec.shape[2]
    damped = chi > 0.0 and not static
    # the candidates here ([0]) and a little further along ([1]: the gap's s
    # derivative, damped only), and the creep damping's and contact
    # stiffness's work arrays, in four allocations (numba allocates every
    # array separately)
    cands = np.empty((3, K2, NFIELD))
    cparts = np.empty((3, K2), np.int16)
    cwts = np.empty((3, K2))
    cand, cand2, candb = cands[0], cands[1], cands[2]
    cpart, cpart2, cpartb = cparts[0], cparts[1], cparts[2]
    cwt, cwt2, cwtb = cwts[0], cwts[1], cwts[2]
    # candidate k on a rail part held by the bearers (here, and further on)
    onbs = np.zeros((2, K2), np.bool_)
    onb, onb2 = onbs[0], onbs[1]
    work = np.zeros((3, 25))
    # the look-ups' work arrays (lookup_faded_with)
    Kt = t_fields.shape[4]
    lk_ab = np.empty((2, Kt, NFIELD))
    lk_pab = np.empty((2, Kt), np.int16)
    lk_match = np.empty(Kt, np.int64)
    lk_used = np.empty(Kt, np.bool_)
    J = work[:, 0:11]
    D = work[:, 11:14]
    Gv = work[0, 14:24]
    Cacc = work[1, 14:25]
    for w in range(NW):
        b = ws_body[w]
        ti = ws_table[w]
        sw = s_ref + pos0[b, 0] + q[b, 0]
        _, _, hw, kw = frame_at(s0, ds, hd, Xg, Yg, kg, sw)
        for r in range(Cw.shape[1]):
            for c in range(Cw.shape[2]):
                Cw[w, r, c] = 0.0
        for r in range(10):
            for c in range(10):
                Kw[w, r, c] = 0.0
        ok[w] = 1
        omega = V / ws_r0[w] + v[b, 4]
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            Fr[w, side, 0] = 0.0
            Fr[w, side, 1] = 0.0
            kfac[w, side] = 1.0
            for k in range(K2):
                # only a loaded patch's row is ever written (_set_patch_record, N > 0
                # or NaN), so a row with PR_N = 0 is all zeros already: 27 rows of 19
                # columns a wheel were cleared for about 1.1 loaded patches
                if rec[w, side, k, PR_N] != 0.0:
                    for f in range(NPR):
                        rec[w, side, k, f] = 0.0
                cg[w, side, k, CG_ON] = 0.0
            # wheelset relative to this side's rail (track frame, + left)
            rail_y = tr[w, 0] + sg * tr[w, 1 + side]
            y_rel = q[b, 1] - rail_y
            zc, rl, inside = lookup_faded_with(t_s[ti], t_y0, t_dy, t_fields[ti], t_part[ti],
                                               t_sec[ti], t_zc[ti], t_roll[ti], side, sw, y_rel,
                                               tol, cand, cpart, cwt, lk_ab, lk_pab, lk_match,
                                               lk_used)
            if not inside:
                ok[w] = 0
                continue
            if damped:
                lookup_faded_with(t_s[ti], t_y0, t_dy, t_fields[ti], t_part[ti], t_sec[ti],
                                  t_zc[ti], t_roll[ti], side, sw + S_DERIVATIVE, y_rel, tol,
                                  cand2, cpart2, cwt2, lk_ab, lk_pab, lk_match, lk_used)
            ys, zs, roll_s, yaw_s, vy_s, vz_s, droll_s, wz_s, kap_s = _get_side_state(
                q, v, pos0, tr, trd, b, w, side, sg, y_rel, kw)
            Ox, Oy, Oz, vx0, sin_yaw = _get_wheel_rotation(v, b, V, omega, kap_s, ys, droll_s,
                                                           wz_s, roll_s, yaw_s)
            # the parts held by the bearers: the wheelset relative to the track piece
            # (side frame: lateral shift, lateral velocity, speed along the track)
            ys_b, vy_b, vx0_b, zc_b = ys, vy_s, vx0, zc
            if _mark_bearers(bearer, ti, side, cpart, onb) > 0:
                y_rel_b = q[b, 1] - tr[w, 0]
                ys_b = sg * y_rel_b
                vy_b = sg * v[b, 1] - sg * trd[w, 0]
                vx0_b = V * (1.0 - kap_s * ys_b) + v[b, 0]
                if y_rel_b != y_rel:
                    zc_b, _, inside = lookup_faded_with(t_s[ti], t_y0, t_dy, t_fields[ti],
                                                        t_part[ti], t_sec[ti], t_zc[ti],
                                                        t_roll[ti], side, sw, y_rel_b, tol,
                                                        candb, cpartb, cwtb, lk_ab, lk_pab,
                                                        lk_match, lk_used)
                    if not inside:
                        ok[w] = 0
                        continue
                    _merge_bearer_candidates(bearer, ti, side, cand, cpart, cwt, candb,
                                             cpartb, cwtb, onb)
                    if damped:
                        lookup_faded_with(t_s[ti], t_y0, t_dy, t_fields[ti], t_part[ti],
                                          t_sec[ti], t_zc[ti], t_roll[ti], side,
                                          sw + S_DERIVATIVE, y_rel_b, tol, candb, cpartb, cwtb,
                                          lk_ab, lk_pab, lk_match, lk_used)
                        _merge_bearer_candidates(bearer, ti, side, cand2, cpart2, cwt2, candb,
                                                 cpartb, cwtb, onb2)
            dr = ws_dr[w, side]
            best_n = 0.0
            for k in range(K2):
                if cpart[k] < 0:
                    continue
                lateral, delta, cd, sd, pen = _get_penetration(cand, k, roll_s, zs, dr)
                # a candidate the table has on one side of the section
                # interval only enters (or leaves) with its contact constant
                # faded linearly over the interval (lookup_faded)
                C = cand[k, F_C] * cwt[k]
                # (tan delta once for the gap gradient and the contact point)
                td = math.tan(delta) if not lateral else 0.0
                gy, gz, glat, gvert, proj, gr = _get_gap_gradient(cand, k, lateral, td, cd, sg)
                # over the track piece's lateral position (track frame + left); a part
                # on the bearers does not follow the rail's lateral deflection
                gt = glat * sg
                bear = onb[k]
                if bear:
                    glat = 0.0
                # every candidate near contact goes to the implicit step, so
                # that one closing during the step is seen there
                if pen > -CG_WINDOW and C > 0.0:
                    _set_implicit_candidate(cg, w, side, k, C, pen, proj, gy, gz, gr, glat,
                                            gvert, gt, bear)
                    if damped:
                        # (the damping fields stay zero in an undamped run)
                        cg[w, side, k, CG_N0] = 0.0
                        cg[w, side, k, CG_CHI] = chi
                        cg[w, side, k, CG_RCONV] = _get_rolling_penetration_rate(
                            cand, cand2, cpart, cpart2, k, proj, V + v[b, 0])
                if pen <= 0.0:
                    continue
                N = C * pen ** 1.5
                if C > 0.0:
                    # (an implicit candidate's start force for local_newton, the
                    # same product)
                    cg[w, side, k, CG_NH] = N
                n13 = 0.0
                if damped:
                    n13 = N ** (1.0 / 3.0)
                    rate = _get_penetration_rate(v, trd, b, w, side, sg, proj, gy, gz, gr,
                                                 glat, gvert, gt, bear) \
                        + cg[w, side, k, CG_RCONV]
                    N, _, _ = hunt_crossley_force(C, pen, rate, chi)
                    # the force the step's explicit part holds (local_newton)
                    cg[w, side, k, CG_N0] = N
                if N <= 0.0:
                    continue
                if n13 == 0.0:
                    n13 = N ** (1.0 / 3.0)
                a_ = cand[k, F_A1] * n13
                b_ = cand[k, F_B1] * n13
                if bear:
                    rx, ry, rz, rr = _get_contact_point(cand, k, lateral, td, a0, dr, roll_s,
                                                        sin_yaw)
                    xi, eta, phi = _get_creepages(V, Ox, Oy, Oz, vx0_b, vy_b, vz_s, rx, ry,
                                                  rz, cd, sd)
                else:
                    rx, ry, rz, rr = _get_contact_point(cand, k, lateral, td, a0, dr, roll_s,
                                                        sin_yaw)
                    xi, eta, phi = _get_creepages(V, Ox, Oy, Oz, vx0, vy_s, vz_s, rx, ry, rz,
                                                  cd, sd)
                C11 = C22 = C23 = C33 = 0.0
                if static:
                    Fx = 0.0
                    Fy = 0.0
                    Mz = 0.0
                else:
                    C11, C22, C23, C33 = kalker_at(ktab, a_, b_)
                    Fx, Fy, Mz = creep_law_with(law, ktab, C11, C22, C23, C33, a_, b_, N, xi,
                                                eta, phi, V, mu, G, lp0, lp1, lp2, lp3)
                fr_lat = Fr[w, side, 0]
                fY, fZ = _add_wheel_force(F, Fr, b, w, side, sg, N, Fx, Fy, Mz, rx, ry, rz,
                                          cd, sd)
                if bear:
                    # the lateral reaction is on the bearers (track piece, + left)
                    Fr[w, side, 0] = fr_lat
                    cg[w, side, k, CG_FB] = -sg * fY
                if N > best_n:
                    best_n = N
                    kfac[w, side] = cand[k, F_KFAC]
                _set_patch_record(rec, w, side, k, cand, cpart[k], N, a_, b_, xi, eta, phi,
                                  Fx, Fy, Mz, delta, rr, pen, fY, fZ, rx)
                _add_contact_stiffness(Kw, Gv, w, side, C, pen, proj, gy, gz, gr, glat, gvert)
                if not static:
                    _add_creep_damping(Cw, J, D, Cacc, w, side, C11, C22, C23, C33, G, V, a_,
                                       b_, xi, eta, phi, Fx, Fy, rx, ry, rz, cd, sd, sg, bear)


@njit(cache=True)
def body_accel_forces(q, v, V, pos0, mass, inertia, geo, s_ref, ws_of_body, ws_r0, F):
    """Add gravity, the curving frame's inertial force and gyroscopic moments."""
    s0, ds, hd, Xg, Yg, kg = geo
    NB = mass.size
    for i in range(NB):
        si = s_ref + pos0[i, 0] + q[i, 0]
        _, _, hi, ki = frame_at(s0, ds, hd, Xg, Yg, kg, si)
        F[i, 1] -= mass[i] * V * V * ki
        F[i, 2] -= mass[i] * GRAVITY
        Ix, Iy, Iz = inertia[i, 0], inertia[i, 1], inertia[i, 2]
        wx = v[i, 3]
        wy = v[i, 4]
        w = ws_of_body[i]
        if w >= 0:
            wy = wy + V / ws_r0[w]
        wz = v[i, 5]
        F[i, 3] -= (Iz - Iy) * wy * wz
        F[i, 5] -= (Iy - Ix) * wx * wy


@njit(cache=True)
def solve_small(A, b, n):
    """Solve ``A x = b`` for the leading ``n`` unknowns in place (``b`` becomes
    ``x``; ``A`` is overwritten): Gaussian elimination with partial pivoting.
    For the 5..10 unknowns of a wheelset step this avoids LAPACK's call and
    allocation overhead, which dominated the step."""
    for c in range(n):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        piv = A[c, c]
        for r in range(c + 1, n):
            f = A[r, c] / piv
            if f != 0.0:
                for j in range(c, n):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for j in range(c + 1, n):
            acc -= A[c, j] * b[j]
        b[c] = acc / A[c, c]


# per-candidate data for a wheelset's implicit step (contact_forces -> local_newton)
# (CG_N0: the normal force at the start of the step that the step's explicit
# part holds, CG_CHI: the Hunt-Crossley 1.5 alpha [s/m], CG_RCONV: the penetration
# rate from rolling along s [m/s]; set only with contact damping on, :func:`contact_forces`)
# CG_GT: the gap's gradient over the track piece's lateral position (track frame +
# left); CG_BEAR: 1 for a candidate on a rail part held by the bearers (its lateral
# reaction goes to the track piece, :func:`_on_bearers`), CG_FB: that candidate's
# lateral force on the track piece at the start of the step [N, track frame + left];
# CG_NH: Hertz's C pen^1.5 [N] at the start of the step (0 for pen <= 0), which
# local_newton's undamped residual subtracts in every iteration (contact_forces has it)
(CG_ON, CG_C, CG_PEN, CG_PROJ, CG_GY, CG_GZ, CG_GR, CG_GLAT, CG_GVERT, CG_N0, CG_CHI,
 CG_RCONV, CG_GT, CG_BEAR, CG_FB, CG_NH) = range(16)
NCG = 16
#: Candidates this close to contact [m of penetration] enter the implicit step.
CG_WINDOW = 2e-4
#: Newton iterations of a wheelset's implicit step (at most).
NEWTON_ITERATIONS = 8
#: A wheelset's step stops iterating when every balance holds within this
#: [N] (momentum rows: [N] as impulse / dt).
NEWTON_FORCE_TOLERANCE = 1.0


@njit(cache=True)
def local_newton(side_cg, A0, rhs, u, n, flexible, x, yt, kr, cr, kt, ct, dt, R, Jm, g):
    """Backward-Euler step of one wheelset with its massless rails and track piece,
    solved by Newton's method with the Hertz normal forces exact.

    The linearly implicit step (one Newton iteration with the contact stiffness
    of the start of the step) overshoots when a contact stiffens or closes
    within the step: for the massless rails (time constant ``cr / k_contact``,
    ~0.3 ms in flange contact) the rails then chatter, and a wheelset meeting a
    stiffer candidate takes a spurious impact.  Here each candidate's
    penetration is linear in the unknowns,
    ``pen = pen0 - proj (G_q . dt v + G_r . dx)``, and its normal force
    ``N = C pen^1.5`` exact; creep forces and suspension forces stay as in the
    linear system.

    Unknowns ``u``: the wheelset's six velocities at the end of the step
    (track frame x, y, z, roll, spin, yaw); if ``flexible``, also the rail
    increments (lateral L, R outward; vertical L, R up) and the track piece's
    lateral increment (index 10); with the rail masses (``n`` =
    :data:`NLOC_MASS`) also the sleepers' vertical increments (11, 12), whose
    rows and the rails' inertia are linear and in ``A0`` (:func:`_add_rail_mass_rows`).

    Residual: ``A0 u - rhs - dt (Fc(u) - Fc(0))`` for the wheelset and rail
    rows, with ``A0``/``rhs`` the linear system without its contact-stiffness
    terms and ``Fc`` the generalised normal forces ``N proj G``; the track
    piece: ``(ct + dt kt) dyt + dt kt yt = dt kr (xL + dxL - xR - dxR) +
    cr (dxL - dxR) + dt (Fb + Fc_t(u) - Fc_t(0))``, with the forces of the candidates
    on parts held by the bearers (``CG_BEAR``, :func:`_on_bearers`): ``Fb`` their
    lateral force at the start of the step and their creep damping (in ``A0[10]``,
    ``rhs[10]``: :func:`step`, :func:`_add_rail_creep_damping`), ``Fc_t`` their
    generalised normal force ``N proj gt`` on the track piece (``CG_GT``).  Without
    such a candidate ``A0[10]`` and ``rhs[10]`` are zero.

    Parameters
    ----------
    side_cg : ndarray (2, 2K, NCG)
        The wheelset's candidates (:func:`contact_forces`).
    A0 : ndarray (13, 13), rhs : ndarray (13,)
        Linear part (read only; the Jacobian is a working copy).
    u : ndarray (13,)
        In: start guess (the linearly implicit solution); out: the solution.
    x : ndarray (4,), yt : float
        Rail deflections and track piece position at the start [m].
    R, g : ndarray (13,), Jm : ndarray (13, 13)
        Work arrays (the caller's, allocated once a step: numba allocates an
        array per call, which a step of four wheelsets paid twelve times).
    """
    K2 = side_cg.shape[1]
    for _ in range(NEWTON_ITERATIONS):
        for r in range(n):
            acc = -rhs[r]
            for c in range(n):
                Jm[r, c] = A0[r, c]
                acc += A0[r, c] * u[c]
            R[r] = acc
        if flexible:
            # (A0[10] and rhs[10] hold only the bearer-held parts' creep damping and
            # start forces: step)
            R[10] += (ct + dt * kt) * u[10] + dt * kt * yt - dt * kr[0] * (x[0] + u[6]) \
                + dt * kr[1] * (x[1] + u[7]) - cr[0] * u[6] + cr[1] * u[7]
            Jm[10, 10] += ct + dt * kt
            Jm[10, 6] += -dt * kr[0] - cr[0]
            Jm[10, 7] += dt * kr[1] + cr[1]
        for side in range(2):
            sgn = 1.0 if side == 0 else -1.0
            for k in range(K2):
                c = side_cg[side, k]
                if c[CG_ON] < 0.5:
                    continue
                # gradient of the gap over the unknowns (velocities enter as dt v)
                for r in range(n):
                    g[r] = 0.0
                g[1] = c[CG_GY] * dt
                g[2] = c[CG_GZ] * dt
                g[3] = c[CG_GR] * dt
                # gradient of the generalised force direction (per unit N proj)
                bear = flexible and c[CG_BEAR] > 0.5
                if flexible:
                    g[6 + side] = c[CG_GLAT]
                    g[8 + side] = c[CG_GVERT]
                    g[10] = c[CG_GT] if bear else c[CG_GLAT] * sgn
                dg = 0.0
                for r in range(n):
                    dg += g[r] * u[r]
                pen = c[CG_PEN] - c[CG_PROJ] * dg
                pen0 = c[CG_PEN]
                if c[CG_CHI] > 0.0:
                    # damped contact: backward-Euler rate over the step
                    N0 = c[CG_N0]
                    N, kn, kd = hunt_crossley_force(c[CG_C], pen,
                                                    (pen - pen0) / dt + c[CG_RCONV],
                                                    c[CG_CHI])
                    kn += kd / dt
                else:
                    # (C pen0^1.5, or 0 for pen0 <= 0: contact_forces')
                    N0 = c[CG_NH]
                    N = c[CG_C] * pen ** 1.5 if pen > 0.0 else 0.0
                    kn = 1.5 * c[CG_C] * math.sqrt(pen) if pen > 0.0 else 0.0
                # force directions: d(gap)/d(coordinate) of the wheelset (y, z, roll)
                # and of the rails; the track piece takes no force directly
                f1 = c[CG_GY]
                f2 = c[CG_GZ]
                f3 = c[CG_GR]
                dN = N - N0
                if dN == 0.0 and kn == 0.0:
                    continue
                pr = c[CG_PROJ]
                R[1] -= dt * dN * pr * f1
                R[2] -= dt * dN * pr * f2
                R[3] -= dt * dN * pr * f3
                if flexible:
                    R[6 + side] -= dt * dN * pr * c[CG_GLAT]
                    R[8 + side] -= dt * dN * pr * c[CG_GVERT]
                if bear:
                    R[10] -= dt * dN * pr * c[CG_GT]
                if kn > 0.0:
                    # dN/du = kn dpen/du = -kn proj g
                    for col in range(n):
                        if g[col] == 0.0:
                            continue
                        d = -kn * pr * g[col]
                        Jm[1, col] -= dt * d * pr * f1
                        Jm[2, col] -= dt * d * pr * f2
                        Jm[3, col] -= dt * d * pr * f3
                        if flexible:
                            Jm[6 + side, col] -= dt * d * pr * c[CG_GLAT]
                            Jm[8 + side, col] -= dt * d * pr * c[CG_GVERT]
                        if bear:
                            Jm[10, col] -= dt * d * pr * c[CG_GT]
        worst = 0.0
        for r in range(n):
            if abs(R[r]) > worst:
                worst = abs(R[r])
        if worst <= dt * NEWTON_FORCE_TOLERANCE:
            break
        solve_small(Jm, R, n)
        for r in range(n):
            u[r] -= R[r]


#: Unknowns of a wheelset step with the rail masses: the wheelset's six
#: velocities, the four rail increments, the track piece's and the two sleepers'.
NLOC_MASS = 13


@njit(cache=True, inline="always")
def _add_rail_mass_rows(A, A0, rhs, tr, trd, w, side, fr, track, kf, dt):
    """Rows of one wheel's vertical rail mass and its sleeper in the implicit step.

    Backward Euler for the rail (effective mass ``m_r`` [kg], displacement
    ``z_r`` [m] up, on the pad ``k_p`` [N/m], ``c_p`` [N s/m]) over the sleeper
    (``m_s`` [kg], ``z_s`` [m] up, on the ballast ``k_b``, ``c_b``), with the
    unknowns the increments ``dz_r`` (row ``8 + side``) and ``dz_s`` (row ``11 +
    side``) over the step ``dt`` [s] (velocities ``dz / dt`` at its end)::

        m_r (dz_r/dt - v_r) = dt (F - k_p (z_r + dz_r - z_s - dz_s) - c_p (dz_r - dz_s)/dt)
        m_s (dz_s/dt - v_s) = dt (k_p (z_r + dz_r - z_s - dz_s) + c_p (dz_r - dz_s)/dt
                                  - k_b (z_s + dz_s) - c_b dz_s/dt)

    rows in impulse [N s], as the massless rail's ``(c + dt k) dz = dt (F - k
    z)``; ``F`` [N] the contact force on the rail at the start of the step
    (``fr``, up; the Newton iteration of :func:`local_newton` adds its change)
    and ``kf`` the support stiffness factor under the wheel (scales ``k_p,
    c_p, k_b, c_b``).  The rail's contact stiffness columns are the caller's.
    ``track[9:15] = m_r, k_p, c_p, m_s, k_b, c_b`` (TrackModel.mass_array).
    """
    mr = track[9]
    kp = track[10] * kf
    cp = track[11] * kf
    ms = track[12]
    kb = track[13] * kf
    cb = track[14] * kf
    ri = 8 + side
    si = 11 + side
    zr = tr[w, 3 + side]
    zs = tr[w, 5 + side]
    a_p = cp + dt * kp
    d_r = mr / dt + a_p
    A[ri, ri] += d_r
    A0[ri, ri] = d_r
    A[ri, si] = -a_p
    A0[ri, si] = -a_p
    rhs[ri] = mr * trd[w, 3 + side] + dt * (fr - kp * (zr - zs))
    d_s = ms / dt + a_p + cb + dt * kb
    A[si, si] = d_s
    A0[si, si] = d_s
    A[si, ri] = -a_p
    A0[si, ri] = -a_p
    rhs[si] = ms * trd[w, 5 + side] + dt * (kp * (zr - zs) - kb * zs)


@njit(cache=True, inline="always")
def _add_rail_creep_damping(A, A0, rhs, Cw, v, trd, w, i, dt):
    """The creep damping's rail terms in wheelset ``w``'s (body ``i``) implicit step.

    The lateral slip is relative to the rail (:func:`_get_side_state`), so the creep
    forces depend on the rails' and track piece's rates too (``Cw[w]`` columns 6..10,
    :func:`_add_creep_damping`), and the rails' rows take the creep forces' change
    (rows 6..9; row 10, the track piece, that of patches on parts held by the
    bearers, :func:`_add_creep_damping`).  Linearised at the start of the step as the
    wheelset's creep
    damping: ``F(v') = F + Cw (v' - v)`` with the rails' end rates ``u / dt`` (their
    unknowns are increments [m]); the wheelset's rows are momenta [N s] and the
    rails' impulses [N s], so both take ``dt Cw (v' - v)``; so does the track piece's
    row (10), zero but for bearer-held patches.  ``rhs`` holds the step's explicit
    forces (with the creep forces at ``v``), so ``-dt Cw v`` joins it.
    """
    for r in range(11):
        acc = 0.0
        for c in range(6, 11):
            k = Cw[w, r, c]
            A[r, c] -= k
            A0[r, c] -= k
            acc += k * (trd[w, 1 + c - 6] if c < 10 else trd[w, 0])
        if r >= 6:
            for c in range(6):
                k = Cw[w, r, c]
                A[r, c] -= dt * k
                A0[r, c] -= dt * k
                acc += k * v[i, c]
        rhs[r] -= dt * acc


# status codes of a step
ST_OK, ST_NAN, ST_OFF_TABLE, ST_RUNAWAY, ST_LIFT = 0, 1, 2, 3, 4


@njit(cache=True)
def step(q, v, tr, trd, estate, s_ref, dt, V, pos0, mass, inertia, geo, ws_of_body, fixed_x,
         etype, ea, eb, epoint, eda, edb, eparam,
         ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll,
         tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, F, Fr, Cw, Kw, kfac, rec, cg, ok):
    """Advance the state by one step ``dt``; returns a status code."""
    NB = mass.size
    NW = ws_body.size
    s0, ds, hd, Xg, Yg, kg = geo
    for i in range(NB):
        for j in range(6):
            F[i, j] = 0.0
    element_forces(q, v, s_ref, V, pos0, geo, etype, ea, eb, epoint, eda, edb, eparam,
                   estate, False, F, dt, True)
    # track[15:]: the per-part lateral support table (TrackModel.bearer_array)
    contact_forces(q, v, tr, trd, s_ref, V, pos0, geo, ws_body, ws_table, ws_dr, ws_r0, a0,
                   t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol,
                   law, ktab, mu, G, lp0, lp1, lp2, lp3, False, F, Fr, Cw, Kw, kfac, rec, cg, ok,
                   track[15:], track[7])
    for w in range(NW):
        if ok[w] == 0:
            return ST_OFF_TABLE
    body_accel_forces(q, v, V, pos0, mass, inertia, geo, s_ref, ws_of_body, ws_r0, F)
    # velocities.  Wheelsets: backward Euler in creep damping and contact,
    # solved together with their massless rail deflections and track piece
    # (the stiff wheel-rail coupling must not be split): a linearly implicit
    # solve gives the start, Newton with exact Hertz forces the solution.
    flexible = track[6] < 0.5
    # rail masses on pads over sleeper masses (TrackModel.with_mass): the rail
    # rows get their inertia and two sleeper rows (11, 12) join the step
    massive = flexible and track[8] > 0.5
    n_lin = 10 if flexible else 6
    n_loc = 11 if flexible else 6
    if massive:
        n_lin = NLOC_MASS
        n_loc = NLOC_MASS
    # the step's work arrays in two allocations (numba allocates every array
    # separately; A, A0 and every vector are cleared or written before use)
    mats = np.zeros((3, NLOC_MASS, NLOC_MASS))
    A = mats[0]
    A0 = mats[1]
    Jm = mats[2]
    vecs = np.zeros((8, NLOC_MASS))
    rhs = vecs[0]
    rhs0 = vecs[1]
    u = vecs[2]
    kr = vecs[3, :4]
    cr = vecs[4, :4]
    xr = vecs[5, :4]
    R = vecs[6]
    g = vecs[7]
    for i in range(NB):
        w = ws_of_body[i]
        m6 = (mass[i], mass[i], mass[i], inertia[i, 0], inertia[i, 1], inertia[i, 2])
        if w >= 0:
            # (the solves read the leading n_loc rows and columns only: 6 of 13 on
            # the rigid track)
            for r in range(NLOC_MASS):
                rhs[r] = 0.0
                u[r] = 0.0
            for r in range(n_loc):
                for c in range(n_loc):
                    A[r, c] = 0.0
                    A0[r, c] = 0.0
            for r in range(6):
                acc = 0.0
                for c in range(6):
                    A0[r, c] = -dt * Cw[w, r, c]
                    A[r, c] = A0[r, c] - dt * dt * Kw[w, r, c]
                    acc += Cw[w, r, c] * v[i, c]
                A0[r, r] += m6[r]
                A[r, r] += m6[r]
                rhs[r] = m6[r] * v[i, r] + dt * F[i, r] - dt * acc
            rhs10 = 0.0
            if flexible:
                kr[0] = track[2]
                kr[1] = track[2]
                cr[0] = track[3]
                cr[1] = track[3]
                kr[2] = track[4] * kfac[w, 0]
                kr[3] = track[4] * kfac[w, 1]
                cr[2] = track[5] * kfac[w, 0]
                cr[3] = track[5] * kfac[w, 1]
                for m in range(4):
                    ri = 6 + m
                    fr = Fr[w, m % 2, 0] if m < 2 else Fr[w, m % 2, 1]
                    x = tr[w, 1 + m]
                    xr[m] = x
                    # wheelset rows: rail displacement increments
                    for r in range(6):
                        A[r, ri] = -dt * Kw[w, r, ri]
                    # rail rows: (c + dt k - dt K_rr) dr - dt^2 K_rq v' = dt (F - k x)
                    for c in range(6):
                        A[ri, c] = -dt * dt * Kw[w, ri, c]
                    for c in range(4):
                        A[ri, 6 + c] = -dt * Kw[w, ri, 6 + c]
                    if massive and m >= 2:
                        _add_rail_mass_rows(A, A0, rhs, tr, trd, w, m - 2, fr, track,
                                            kfac[w, m - 2], dt)
                    else:
                        A[ri, ri] += cr[m] + dt * kr[m]
                        A0[ri, ri] = cr[m] + dt * kr[m]
                        rhs[ri] = dt * (fr - kr[m] * x)
                _add_rail_creep_damping(A, A0, rhs, Cw, v, trd, w, i, dt)
                # the lateral forces of the patches on parts held by the bearers on
                # the track piece (contact_forces' CG_FB, track frame + left)
                fb = 0.0
                for sd_ in range(2):
                    for k in range(cg.shape[2]):
                        if cg[w, sd_, k, CG_ON] > 0.5 and cg[w, sd_, k, CG_BEAR] > 0.5:
                            fb += cg[w, sd_, k, CG_FB]
                if fb != 0.0:
                    rhs[10] += dt * fb
                # local_newton's track-piece row takes only these (with the creep
                # damping's A0[10]); it adds the piece's springs itself
                rhs10 = rhs[10]
                if massive:
                    # the track piece's (linear) row in the start solve too
                    # (local_newton's R[10]; its contact coupling enters there)
                    A[10, 10] += track[1] + dt * track[0]
                    A[10, 6] += -dt * kr[0] - cr[0]
                    A[10, 7] += dt * kr[1] + cr[1]
                    rhs[10] += -dt * track[0] * tr[w, 0] + dt * kr[0] * xr[0] \
                        - dt * kr[1] * xr[1]
            for r in range(NLOC_MASS):
                rhs0[r] = rhs[r]
                u[r] = rhs[r]
            if flexible:
                rhs0[10] = rhs10
                if not massive:
                    # the massless start solve leaves the track piece out: its
                    # increment starts at zero
                    u[10] = 0.0
            solve_small(A, u, n_lin)
            local_newton(cg[w], A0, rhs0, u, n_loc, flexible, xr, tr[w, 0], kr, cr, track[0],
                         track[1], dt, R, Jm, g)
            for r in range(6):
                v[i, r] = u[r]
            if flexible:
                for m in range(4):
                    trd[w, 1 + m] = u[6 + m] / dt
                    tr[w, 1 + m] += u[6 + m]
                trd[w, 0] = u[10] / dt
                tr[w, 0] += u[10]
                if massive:
                    for m in range(2):
                        trd[w, 5 + m] = u[11 + m] / dt
                        tr[w, 5 + m] += u[11 + m]
        else:
            for r in range(6):
                v[i, r] += dt * F[i, r] / m6[r]
        if fixed_x[i]:
            v[i, 0] = 0.0
    # positions (yaw relative to the turning track frame)
    for i in range(NB):
        si = s_ref + pos0[i, 0] + q[i, 0]
        _, _, hi, ki = frame_at(s0, ds, hd, Xg, Yg, kg, si)
        for r in range(5):
            q[i, r] += dt * v[i, r]
        q[i, 5] += dt * (v[i, 5] - V * ki)
    for i in range(NB):
        for r in range(6):
            if not (math.isfinite(q[i, r]) and math.isfinite(v[i, r])):
                return ST_NAN
        if abs(q[i, 1]) > 1.0 or abs(q[i, 2]) > 1.0 or abs(v[i, 1]) > 50.0:
            return ST_RUNAWAY
    return ST_OK


#: Fewest steps per period of a wheel's oscillation on its contact stiffness
#: before a step is split into substeps (above the quality check's default of
#: 10, :mod:`simcore.indices.quality`, so that a split step passes it).
SUBSTEP_STEPS_PER_PERIOD = 12.0
#: Most substeps of one step.
MAX_SUBSTEPS = 8


@njit(cache=True, inline="always")
def contact_period(kc, m_half, m_rail=0.0, k_pad=0.0):
    """Period [s] of a wheel's oscillation on its contact stiffness ``kc`` [N/m].

    Rigid or massless rails: the wheel (``m_half`` [kg], half its wheelset) on
    ``kc``, ``T = 2 pi sqrt(m_half / kc)``.  With a rail mass ``m_rail`` [kg] on
    its pad ``k_pad`` [N/m] (:class:`simcore.dynamics.integrate.TrackModel`
    ``with_mass``) the wheel and the rail vibrate against each other on ``kc``
    (the P1 mode: reduced mass ``m_half m_rail / (m_half + m_rail)``) and the
    rail also on its pad; ``omega^2 = kc (1/m_half + 1/m_rail) + k_pad/m_rail``
    bounds the system's highest frequency from above (Gershgorin on the
    two-mass stiffness over mass), so the period is a lower bound of the
    shortest one.
    """
    if m_rail > 0.0:
        return 2.0 * math.pi / math.sqrt(kc / m_half + kc / m_rail + k_pad / m_rail)
    # (the rigid and massless-rail expression as before, to the last bit)
    return 2.0 * math.pi * math.sqrt(m_half / kc)


@njit(cache=True)
def shortest_contact_period(rec, ws_body, mass, m_rail=0.0, k_pad=0.0):
    """Shortest period [s] of a wheel on its contact over all wheels, ``inf`` without
    contact: a wheel of mass ``m/2`` (half its wheelset's) on its contact's normal
    stiffness ``k_c = sum 1.5 N / pen`` over its patches (Hertz, ``N = C pen^1.5``) of
    the last step (``rec``), with the rail mass ``m_rail`` [kg] on its pad ``k_pad``
    [N/m] when the track has them (:func:`contact_period`)."""
    NW = ws_body.size
    K2 = rec.shape[2]
    shortest = np.inf
    for w in range(NW):
        m_half = 0.5 * mass[ws_body[w]]
        for side in range(2):
            k = 0.0
            for j in range(K2):
                N = rec[w, side, j, PR_N]
                pen = rec[w, side, j, PR_PEN]
                if N > 0.0 and pen > 0.0:
                    k += 1.5 * N / pen
            if k > 0.0:
                T = contact_period(k, m_half, m_rail, k_pad)
                if T < shortest:
                    shortest = T
    return shortest


@njit(cache=True)
def substeps_needed(rec, ws_body, mass, dt, m_rail=0.0, k_pad=0.0):
    """Substeps for the next step so that the stiffest wheel contact is resolved.

    A landing wheel or a contact on a small radius (a nose tip, a kink) makes
    the wheel's contact period (:func:`shortest_contact_period`) short; the step
    is split so that it spans at least :data:`SUBSTEP_STEPS_PER_PERIOD`
    substeps (at most :data:`MAX_SUBSTEPS`).  The contact stiffness is that of
    the previous step (``rec``): a wheel that lands within a step is caught by
    the implicit step's candidates near contact (:data:`CG_WINDOW`) and the
    steps after it are split.
    """
    T = shortest_contact_period(rec, ws_body, mass, m_rail, k_pad)
    # (12 dt) / T of the shortest T is the largest over the wheels, to the bit
    worst = SUBSTEP_STEPS_PER_PERIOD * dt / T if T < np.inf else 0.0
    n = int(math.ceil(worst))
    if n < 1:
        n = 1
    if n > MAX_SUBSTEPS:
        n = MAX_SUBSTEPS
    return n


#: Split a step finer, from its start, when the contact at the start of one of
#: its substeps needs more substeps than the step was given (:func:`run_chunk`).
#: The first guess, :func:`substeps_needed` of the previous step's contact,
#: lags by one step: a contact that begins within a step with a high stiffness
#: (a flange back meeting the check rail's flare, a landing wheel) had its first
#: step unsplit, 7.5 steps per contact period at the 1:9 R190 check rail at 30
#: km/h, the ``step_size`` flag of the seed-000 rigid passes at 20-80 km/h
#: (issue 8, docs/turnout-pass.md "The step at a contact's onset").
RESPLIT_AT_ONSET = True


@njit(cache=True, inline="always")
def _save_step_state(q, v, tr, trd, estate, wpeak, wlast, q_s, v_s, tr_s, trd_s, estate_s,
                     wpeak_s, wlast_s):
    """Copy the integrator's state (bodies ``q``, ``v``; track ``tr``, ``trd``; element
    states ``estate``) and the peak hold's open interval (``wpeak``, ``wlast``) into the
    ``*_s`` arrays of the same shapes (or, with the arguments swapped, back)."""
    q_s[...] = q
    v_s[...] = v
    tr_s[...] = tr
    trd_s[...] = trd
    estate_s[...] = estate
    wpeak_s[...] = wpeak
    wlast_s[...] = wlast


@njit(cache=True, inline="always")
def _wheel_lifted(rec, q, tr, ws_body, lift_limit):
    """Wheel lift: a wheel carrying nothing (``sum N = 0`` over its patches)
    while its wheelset has risen more than ``lift_limit`` [m] (the flange
    height) above the rail."""
    NW = ws_body.size
    K2 = rec.shape[2]
    for w in range(NW):
        for side in range(2):
            load = 0.0
            for k in range(K2):
                load += rec[w, side, k, PR_N]
            if load <= 0.0:
                b = ws_body[w]
                if q[b, 2] - tr[w, 3 + side] > lift_limit:
                    return True
    return False


@njit(cache=True, inline="always")
def _get_wheel_forces(rec, w, side):
    """Force of a wheel on its rail from its loaded patches: ``(Y, Q, patches)``,
    Y [N] lateral outward (``-sum PR_FLAT``), Q [N] vertical down (``sum
    PR_FVERT``) and the number of patches with ``N > 0``."""
    K2 = rec.shape[2]
    Y = 0.0
    Q = 0.0
    npatch = 0
    for k in range(K2):
        if rec[w, side, k, PR_N] > 0.0:
            Y -= rec[w, side, k, PR_FLAT]
            Q += rec[w, side, k, PR_FVERT]
            npatch += 1
    return Y, Q, npatch


@njit(cache=True, inline="always")
def _record_wheelset(out_ws, i_out, w, b, q, v, tr, s_next, pos0):
    """Sample of wheelset ``w`` (body ``b``): y, z [m], roll, yaw [rad], spin
    above free rolling [rad/s], position s [m] (``s_next`` the reference's at
    the end of the step) and the track states (y_t, yrL, yrR, zrL, zrR [m])."""
    out_ws[i_out, w, 0] = q[b, 1]
    out_ws[i_out, w, 1] = q[b, 2]
    out_ws[i_out, w, 2] = q[b, 3]
    out_ws[i_out, w, 3] = q[b, 5]
    out_ws[i_out, w, 4] = v[b, 4]
    out_ws[i_out, w, 5] = s_next + pos0[b, 0] + q[b, 0]
    out_ws[i_out, w, 6] = tr[w, 0]
    out_ws[i_out, w, 7] = tr[w, 1]
    out_ws[i_out, w, 8] = tr[w, 2]
    out_ws[i_out, w, 9] = tr[w, 3]
    out_ws[i_out, w, 10] = tr[w, 4]


@njit(cache=True, inline="always")
def _record_wheel(out_wheel, wsum, i_out, w, side, Y, Q, npatch):
    """Sample of a wheel: Y, Q [N] and the patch count at the instant, the
    interval means of Y and Q [N] and the fraction of the interval's steps
    without load (from ``wsum``, which is then reset for the next interval)."""
    out_wheel[i_out, w, side, 0] = Y
    out_wheel[i_out, w, side, 1] = Q
    out_wheel[i_out, w, side, 2] = npatch
    cnt = wsum[w, side, 2]
    out_wheel[i_out, w, side, 3] = wsum[w, side, 0] / cnt if cnt > 0 else Y
    out_wheel[i_out, w, side, 4] = wsum[w, side, 1] / cnt if cnt > 0 else Q
    out_wheel[i_out, w, side, 5] = wsum[w, side, 3] / cnt if cnt > 0 else (
        1.0 if Q <= 0.0 else 0.0)
    for c4 in range(4):
        wsum[w, side, c4] = 0.0


@njit(cache=True, inline="always")
def _hold_peaks(wpeak, wlast, rec, w, side, Y, Q, s_w, m_half, h, m_rail=0.0, k_pad=0.0):
    """Fold this step of wheel ``(w, side)`` into the open interval's extremes
    ``wpeak`` (columns and units: :mod:`simcore.dynamics.peak_record`), each
    with the wheel's position ``s_w`` [m].  ``Y, Q`` [N] the step's wheel
    forces, ``wlast`` (NW, 2, 2) the previous step's (NaN before the first
    step; updated here), ``m_half`` [kg] the wheel's share of its wheelset
    mass and ``h`` [s] the (sub)step the step was integrated with; ``m_rail``
    [kg], ``k_pad`` [N/m] the rail mass and its pad when the track has them
    (the contact period of :func:`contact_period`)."""
    if Q > wpeak[w, side, PK_Q_MAX]:
        wpeak[w, side, PK_Q_MAX] = Q
        wpeak[w, side, PK_Q_MAX + 1] = s_w
    if Q < wpeak[w, side, PK_Q_MIN]:
        wpeak[w, side, PK_Q_MIN] = Q
        wpeak[w, side, PK_Q_MIN + 1] = s_w
    aY = abs(Y)
    if aY > wpeak[w, side, PK_Y_MAX]:
        wpeak[w, side, PK_Y_MAX] = aY
        wpeak[w, side, PK_Y_MAX + 1] = s_w
    if Q > 0.0 and Y / Q > wpeak[w, side, PK_YQ_MAX]:
        wpeak[w, side, PK_YQ_MAX] = Y / Q
        wpeak[w, side, PK_YQ_MAX + 1] = s_w
    # the first step of a run has no previous one (NaN: no comparison holds)
    dQ = abs(Q - wlast[w, side, 1])
    if dQ > wpeak[w, side, PK_DQ_STEP]:
        wpeak[w, side, PK_DQ_STEP] = dQ
        wpeak[w, side, PK_DQ_STEP + 1] = s_w
    dY = abs(Y - wlast[w, side, 0])
    if dY > wpeak[w, side, PK_DY_STEP]:
        wpeak[w, side, PK_DY_STEP] = dY
        wpeak[w, side, PK_DY_STEP + 1] = s_w
    wlast[w, side, 0] = Y
    wlast[w, side, 1] = Q
    K2 = rec.shape[2]
    kc = 0.0
    for k in range(K2):
        N = rec[w, side, k, PR_N]
        if N <= 0.0:
            continue
        ab = rec[w, side, k, PR_A] * rec[w, side, k, PR_B]
        if ab > 0.0:
            p0 = 1.5 * N / (math.pi * ab)
            if p0 > wpeak[w, side, PK_P0_MAX]:
                wpeak[w, side, PK_P0_MAX] = p0
                wpeak[w, side, PK_P0_MAX + 1] = s_w
        pen = rec[w, side, k, PR_PEN]
        if pen > wpeak[w, side, PK_PEN_MAX]:
            wpeak[w, side, PK_PEN_MAX] = pen
            wpeak[w, side, PK_PEN_MAX + 1] = s_w
        if pen > 0.0:
            kc += 1.5 * N / pen
    if kc > 0.0:
        steps = contact_period(kc, m_half, m_rail, k_pad) / h
        if steps < wpeak[w, side, PK_STEPS_MIN]:
            wpeak[w, side, PK_STEPS_MIN] = steps
            wpeak[w, side, PK_STEPS_MIN + 1] = s_w


@njit(cache=True, inline="always")
def _hold_substep_peaks(wpeak, wlast, rec, q, pos0, mass, ws_body, s_sub, h, m_rail, k_pad):
    """Fold every wheel's forces of an inner substep of a split step (``rec`` at the
    substep's start state, reference position ``s_sub`` [m], substep ``h`` [s]) into the
    peak hold (:func:`_hold_peaks`); the fixed and the adaptive drivers share it."""
    for w in range(ws_body.size):
        b = ws_body[w]
        for side in range(2):
            Ys, Qs, _ = _get_wheel_forces(rec, w, side)
            _hold_peaks(wpeak, wlast, rec, w, side, Ys, Qs, s_sub + pos0[b, 0] + q[b, 0],
                        0.5 * mass[b], h, m_rail, k_pad)


@njit(cache=True, inline="always")
def _fold_step_forces(wpeak, wlast, rec, q, pos0, mass, ws_body, s_last, h, m_rail, k_pad,
                      wnow, wsum, weight):
    """Fold every wheel's forces at the end of an accepted step into the peak hold
    (:func:`_hold_peaks`, last substep ``h`` [s] at reference position ``s_last`` [m]),
    this step's ``wnow`` (Y [N], Q [N], patches) and the interval sums ``wsum`` (Y, Q,
    weight, airborne weight) with ``weight``: 1 per step on the fixed path, the step
    length [s] on the adaptive one (``x * 1.0`` is ``x``: the fixed path's sums are
    unchanged to the bit)."""
    for w in range(ws_body.size):
        b = ws_body[w]
        s_w = s_last + pos0[b, 0] + q[b, 0]
        m_half = 0.5 * mass[b]
        for side in range(2):
            Ys, Qs, npatch = _get_wheel_forces(rec, w, side)
            _hold_peaks(wpeak, wlast, rec, w, side, Ys, Qs, s_w, m_half, h, m_rail, k_pad)
            wnow[w, side, 0] = Ys
            wnow[w, side, 1] = Qs
            wnow[w, side, 2] = npatch
            wsum[w, side, 0] += Ys * weight
            wsum[w, side, 1] += Qs * weight
            wsum[w, side, 2] += weight
            if Qs <= 0.0:
                wsum[w, side, 3] += weight


@njit(cache=True, inline="always")
def _record_peaks(out_peak, wpeak, i_out, w, side):
    """The open interval's extremes of a wheel as sample ``i_out``, and ``wpeak``
    reset for the next interval (the start values of
    :func:`simcore.dynamics.peak_record.reset_value`)."""
    for c in range(NPK):
        out_peak[i_out, w, side, c] = wpeak[w, side, c]
        wpeak[w, side, c] = np.nan
    wpeak[w, side, PK_Q_MAX] = -np.inf
    wpeak[w, side, PK_Q_MIN] = np.inf
    wpeak[w, side, PK_Y_MAX] = 0.0
    wpeak[w, side, PK_YQ_MAX] = -np.inf
    wpeak[w, side, PK_P0_MAX] = 0.0
    wpeak[w, side, PK_PEN_MAX] = 0.0
    wpeak[w, side, PK_DQ_STEP] = 0.0
    wpeak[w, side, PK_DY_STEP] = 0.0
    wpeak[w, side, PK_STEPS_MIN] = np.inf


@njit(cache=True, inline="always")
def _record_patches(out_patch, rec, i_out, w, side):
    """The ``Kout`` most loaded patch records of a wheel (by ``PR_N``), ordered by
    their position on the wheel (``PR_YW``); empty slots all zeros."""
    K2 = rec.shape[2]
    Kout = out_patch.shape[3]
    used = np.zeros(K2, np.bool_)
    picked = np.full(Kout, -1, np.int64)
    for m in range(Kout):
        best = -1
        bestN = 0.0
        for k in range(K2):
            if not used[k] and rec[w, side, k, PR_N] > bestN:
                bestN = rec[w, side, k, PR_N]
                best = k
        if best < 0:
            break
        used[best] = True
        picked[m] = best
    for m in range(Kout):
        for m2 in range(m + 1, Kout):
            if picked[m] >= 0 and picked[m2] >= 0 and \
                    rec[w, side, picked[m2], PR_YW] < rec[w, side, picked[m], PR_YW]:
                tmp = picked[m]
                picked[m] = picked[m2]
                picked[m2] = tmp
    for m in range(Kout):
        k = picked[m]
        for f in range(NPR):
            out_patch[i_out, w, side, m, f] = rec[w, side, k, f] if k >= 0 else 0.0


@njit(cache=True, inline="always")
def _record_carbody_acc(out_acc, i_out, c, i, v, vprev, q, s_next, pos0, geo, V, dt):
    """Accelerations of carbody ``c`` (body ``i``) over the last step, by finite
    difference of its velocities: lateral [m/s^2] with the centripetal ``V^2
    kappa`` (the body's own track curvature), vertical, roll [rad/s^2], yaw
    (absolute rate), pitch."""
    si = s_next + pos0[i, 0] + q[i, 0]
    _, _, hi, ki = frame_at(geo[0], geo[1], geo[2], geo[3], geo[4], geo[5], si)
    out_acc[i_out, c, 0] = (v[i, 1] - vprev[c, 1]) / dt + V * V * ki
    out_acc[i_out, c, 1] = (v[i, 2] - vprev[c, 2]) / dt
    out_acc[i_out, c, 2] = (v[i, 3] - vprev[c, 3]) / dt
    out_acc[i_out, c, 3] = (v[i, 5] - vprev[c, 5]) / dt
    out_acc[i_out, c, 4] = (v[i, 4] - vprev[c, 4]) / dt


# nogil: the job's monitor thread (lease, cancel flag, time limits) runs
# while a chunk is being integrated
@njit(cache=True, nogil=True)
def run_chunk(n_steps, rec_every, i_out, q, v, tr, trd, estate, t0, s_start, dt, V, pos0, mass,
              inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb, eparam,
              ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc,
              t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, carbodies, lift_limit,
              F, Fr, Cw, Kw, kfac, rec, cg, ok,
              out_t, out_ws, out_wheel, out_patch, out_acc, out_body, out_sub, wsum,
              out_peak, wpeak, wlast):
    """Run up to ``n_steps`` steps from time ``t0``, recording every ``rec_every``.

    A step whose contact is too stiff for it is split into substeps
    (:func:`substeps_needed`, first from the previous step's contact; where the
    contact at the start of a substep needs more, the step is integrated again
    from its start with that many, :data:`RESPLIT_AT_ONSET`); ``out_sub`` records
    the most substeps of each sample interval.  ``out_wheel[..., 0:3]`` are the wheel forces Y, Q [N]
    and the patch count at the sample instant; ``out_wheel[..., 3:5]`` the
    means of Y and Q over the steps of the sample interval that ends there
    and ``out_wheel[..., 5]`` the fraction of those steps in which the wheel
    carried no load (lift-off between samples is measured, not sampled;
    ``wsum`` (NW, 2, 4) accumulates the sums, the step count and the lifted
    steps across chunks).  The interval means are the record's anti-aliasing: a wheelset
    oscillating on a stiff two-point contact (flange on a switch rail, tread
    on the stock rail: about 170 Hz) is sampled at 167 Hz at 30 km/h with
    the default 0.05 m spacing, and point samples of it alias into the
    EN 14363 20 Hz band (issue 8: the filtered peak Y in the facing switch
    panel changed 28 % when the step was halved).  ``out_peak`` (n, NW, 2,
    NPK) holds each wheel's extremes over every step of the sample interval
    (peak hold: Q, |Y|, Y/Q, Hertz p0, penetration, the step-to-step change
    of Q and Y, the fewest steps per contact period, each with the wheel's
    position; :mod:`simcore.dynamics.peak_record`; the substeps of a split
    step count as steps), accumulated in
    ``wpeak`` (NW, 2, NPK) across chunks, with the previous step's Y, Q in
    ``wlast`` (NW, 2, 2): a peak between two samples is kept, whatever the
    output spacing.  They are read, not fed back: the dynamics are those
    without them.  Returns ``(status,
    steps_done, i_out)``; on a failure the state is the one of the failing
    step.

    Per step: the substeps (:func:`step`), the wheel-lift check
    (:func:`_wheel_lifted`), the wheel forces (:func:`_get_wheel_forces`,
    summed once a step, for the interval means and the sample) and the peak
    hold (:func:`_hold_peaks`); per sample: :func:`_record_wheelset`,
    :func:`_record_wheel`, :func:`_record_peaks`, :func:`_record_patches`,
    :func:`_record_carbody_acc` and the body displacements.
    """
    NW = ws_body.size
    NB = mass.size
    vprev = np.empty((carbodies.size, 6))
    # this step's (Y, Q, patches) of every wheel
    wnow = np.empty((NW, 2, 3))
    status = ST_OK
    done = 0
    most_sub = 1
    # the rail mass and pad the contact period sees (0: rigid or massless rails)
    m_rail = track[9] if (track[6] < 0.5 and track[8] > 0.5) else 0.0
    k_pad = track[10] if m_rail > 0.0 else 0.0
    # the state at a step's start, to split the step finer (RESPLIT_AT_ONSET)
    q_s = np.empty_like(q)
    v_s = np.empty_like(v)
    tr_s = np.empty_like(tr)
    trd_s = np.empty_like(trd)
    estate_s = np.empty_like(estate)
    wpeak_s = np.empty_like(wpeak)
    wlast_s = np.empty_like(wlast)
    # substeps_needed of the current rec when the last substep computed it (> 0)
    need_rec = 0
    for n in range(n_steps):
        t = t0 + n * dt
        s_ref = s_start + V * t
        for c in range(carbodies.size):
            for r in range(6):
                vprev[c, r] = v[carbodies[c], r]
        # first guess: the contact of the previous step's start state (rec)
        if need_rec > 0:
            nsub = need_rec
        else:
            nsub = substeps_needed(rec, ws_body, mass, dt, m_rail, k_pad)
        need_rec = 0
        if RESPLIT_AT_ONSET:
            _save_step_state(q, v, tr, trd, estate, wpeak, wlast, q_s, v_s, tr_s, trd_s,
                             estate_s, wpeak_s, wlast_s)
        while True:
            h = dt / nsub
            redo = False
            for m in range(nsub):
                status = step(q, v, tr, trd, estate, s_ref + V * m * h, h, V, pos0, mass,
                              inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda,
                              edb, eparam, ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0,
                              t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol, law, ktab, mu,
                              G, lp0, lp1, lp2, lp3, track, F, Fr, Cw, Kw, kfac, rec, cg, ok)
                if status != ST_OK:
                    return status, done, i_out
                need_rec = 0
                if RESPLIT_AT_ONSET and nsub < MAX_SUBSTEPS:
                    # rec: the contact at this substep's start state, which the
                    # guess did not see (a contact that began or stiffened within
                    # the previous step): split finer from the step's start
                    need = substeps_needed(rec, ws_body, mass, dt, m_rail, k_pad)
                    # (after the step's last substep, the next step's first guess)
                    need_rec = need
                    if need > nsub:
                        _save_step_state(q_s, v_s, tr_s, trd_s, estate_s, wpeak_s,
                                         wlast_s, q, v, tr, trd, estate, wpeak, wlast)
                        nsub = need
                        redo = True
                        break
                if m < nsub - 1:
                    # a split step's inner substeps are held too (the last one below);
                    # rec holds the forces at the substep's start state, s_ref + V m h
                    _hold_substep_peaks(wpeak, wlast, rec, q, pos0, mass, ws_body,
                                        s_ref + V * m * h, h, m_rail, k_pad)
            if not redo:
                break
        if nsub > most_sub:
            most_sub = nsub
        if _wheel_lifted(rec, q, tr, ws_body, lift_limit):
            return ST_LIFT, done, i_out
        done += 1
        _fold_step_forces(wpeak, wlast, rec, q, pos0, mass, ws_body,
                          s_ref + V * (nsub - 1) * h, h, m_rail, k_pad, wnow, wsum, 1.0)
        if done % rec_every == 0 and i_out < out_t.size:
            out_t[i_out] = t + dt
            out_sub[i_out] = most_sub
            most_sub = 1
            s_next = s_ref + V * dt
            for w in range(NW):
                _record_wheelset(out_ws, i_out, w, ws_body[w], q, v, tr, s_next, pos0)
                for side in range(2):
                    _record_wheel(out_wheel, wsum, i_out, w, side, wnow[w, side, 0],
                                  wnow[w, side, 1], wnow[w, side, 2])
                    _record_peaks(out_peak, wpeak, i_out, w, side)
                    _record_patches(out_patch, rec, i_out, w, side)
            for c in range(carbodies.size):
                _record_carbody_acc(out_acc, i_out, c, carbodies[c], v, vprev, q, s_next, pos0,
                                    geo, V, dt)
            for i in range(NB):
                for r in range(6):
                    out_body[i_out, i, r] = q[i, r]
            i_out += 1
    return status, done, i_out


@njit(cache=True)
def init_element_states(q, s_ref, V, pos0, geo, etype, ea, eb, epoint, eda, edb, eparam,
                        estate):
    """History states of all elements relaxed at the current displacements."""
    F = np.zeros((pos0.shape[0], 6))
    element_forces(q, np.zeros_like(q), s_ref, V, pos0, geo, etype, ea, eb, epoint, eda, edb,
                   eparam, estate, True, F, 0.0, True, True)


@njit(cache=True)
def static_forces(q, s_ref, V, pos0, mass, inertia, geo, ws_of_body, etype, ea, eb, epoint,
                  eda, edb, eparam, estate, ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy,
                  t_fields, t_part, t_sec, t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3,
                  tr, F, Fr, Cw, Kw, kfac, rec, cg, ok):
    """Generalised forces at rest (no creep, no damping, no friction) for the static solution."""
    NB = mass.size
    v = np.zeros((NB, 6))
    trd = np.zeros_like(tr)
    for i in range(NB):
        for j in range(6):
            F[i, j] = 0.0
    element_forces(q, v, s_ref, V, pos0, geo, etype, ea, eb, epoint, eda, edb, eparam,
                   estate, True, F, 0.0, False)
    contact_forces(q, v, tr, trd, s_ref, V, pos0, geo, ws_body, ws_table, ws_dr, ws_r0, a0,
                   t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol,
                   law, ktab, mu, G, lp0, lp1, lp2, lp3, True, F, Fr, Cw, Kw, kfac, rec, cg, ok,
                   np.zeros(1))
    for i in range(NB):
        F[i, 2] -= mass[i] * GRAVITY
    return ok.min()
