"""Hertz normal contact of two elastic bodies, vectorised over many patches.

Geometry and material
---------------------
Near the contact point the undeformed gap between the bodies is
``h(x, y) = A x**2 + B y**2`` with

* ``A = (k_wx + k_rx) / 2`` [1/m] half the sum of the principal curvatures of
  wheel and rail in the rolling direction x,
* ``B = (k_wy + k_ry) / 2`` [1/m] the same in the lateral direction y,

curvatures positive where a surface is convex toward the other body (the
convention of :mod:`simcore.profiles.surface`).  Both bodies have Young's
modulus ``E`` [Pa] and Poisson's ratio ``nu``; the contact modulus is
``E* = E / (2 (1 - nu**2))`` ([Johnson1985]; ``1/E* = sum (1-nu_i^2)/E_i``).

Results ([Johnson1985] section 4.2; [Hertz1882])
------------------------------------------------
The contact ellipse has semi-axes ``a`` along x and ``b`` along y, the pressure
``p = p0 sqrt(1 - (x/a)**2 - (y/b)**2)`` with ``N = (2/3) pi a b p0`` and the
bodies approach by ``delta``; ``N = C_H delta**1.5``.  The longer semi-axis lies
along the direction of the *smaller* curvature.

Writing ``g = min(a, b) / max(a, b)`` and ``m = 1 - g**2`` (the parameter of the
complete elliptic integrals K(m), E(m)), the classic relations are expressed
here through Carlson's symmetric integrals, which avoids the cancellation in
``K - E`` near the circle (DLMF 19.25.1)::

    K - E          = (m / 3)      R_D(0, g^2, 1)
    E - (1 - m) K  = (m g^2 / 3)  R_D(0, 1, g^2)
    K              = R_F(0, g^2, 1)

so that the curvature ratio is ``B_big / A_small = R_D(0,1,g^2) / R_D(0,g^2,1)``.
With ``Q = [3 N / (4 E* (A + B))]**(1/3)`` the semi-axes are
``a_major = m_H Q`` and ``a_minor = n_H Q`` where the classic Hertz coefficients
(Timoshenko & Goodier, *Theory of Elasticity*, section 140, form
``a = m [3 pi N (k1 + k2) / (4 (A + B))]^(1/3)`` with ``k_i = (1 - nu_i^2) /
(pi E_i)``, i.e. ``pi (k1 + k2) = 1 / E*``) are::

    m_H = [2 S / (3 pi)]^(1/3),  n_H = g m_H,  S = R_D(0,g^2,1) + R_D(0,1,g^2)

and the approach is ``delta = d(g) (A + B) Q**2`` with ``d = 2 R_F(0,g^2,1) /
(pi m_H)``; ``C_H = 4 E* / (3 d**1.5 sqrt(A + B))``.  For a sphere of radius R on
a plane (A = B = 1/(2R)) this gives ``a = (3 N R / (4 E*))**(1/3)``,
``delta = a**2 / R``.

Two paths
---------
:func:`hertz_exact` solves the ellipticity equation for ``g`` per patch with a
bracketed Newton iteration on ``ln g`` (relative accuracy about 1e-13).
:func:`hertz_fast` reads ``ln m_H``, ``ln g`` and ``ln d`` from a cubic spline
table over ``u = |ln(B/A)|`` built once at import; its maximum relative error
in a, b, delta and p0 against :func:`hertz_exact` over curvature ratios
1e-3 .. 1e3 is below 1e-9 (measured about 3e-11; asserted < 1e-9 in
tests/contact/test_hertz.py).

Clamp outside Hertz validity
----------------------------
Non-positive (conformal or concave) or extremely unequal curvatures are outside
Hertz theory.  So that no NaN is produced, each curvature is floored at
``max(CURVATURE_FLOOR, max(A, B) / MAX_CURVATURE_RATIO)``; patches where this
changed A or B carry ``clamped = True``.  Their results are only indicative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline
from scipy.special import elliprd, elliprf

from simcore.constants import STEEL_E, STEEL_NU
from simcore.errors import ContactError

#: Smallest curvature used by the Hertz formulas [1/m]; smaller (or negative)
#: values are raised to it and the patch is flagged ``clamped``.
CURVATURE_FLOOR = 1e-6

#: Largest curvature ratio max(A, B) / min(A, B) [-] handled; the smaller
#: curvature is raised so that the ratio does not exceed it (flagged
#: ``clamped``).  1e5 covers the classic m, n table (theta = 1 deg is 1.3e4).
MAX_CURVATURE_RATIO = 1e5


_NEWTON_MAX_ITER = 60
_NEWTON_TOL = 1e-14
# Below this (r - 1) the near-circular series m = (4/3)(r - 1) is exact to
# rounding (next term O(m^2)).
_NEAR_CIRCLE = 1e-9


@dataclass(frozen=True)
class HertzPatch:
    """Hertz contact ellipses, one entry per patch (arrays of equal shape).

    Attributes
    ----------
    a : numpy.ndarray [m]
        Semi-axis along x (rolling direction).
    b : numpy.ndarray [m]
        Semi-axis along y (lateral direction).
    delta : numpy.ndarray [m]
        Approach of the two bodies (penetration of the undeformed surfaces).
    p0 : numpy.ndarray [Pa]
        Maximum pressure, ``3 N / (2 pi a b)``.
    C_H : numpy.ndarray [N/m^1.5]
        Hertz constant, ``N = C_H delta**1.5``.
    stiffness : numpy.ndarray [N/m]
        Normal contact stiffness ``dN/d delta = 1.5 C_H delta**0.5``.
    ellipticity : numpy.ndarray [-]
        ``a / b`` (defined from the geometry also when N = 0).
    clamped : numpy.ndarray of bool
        True where a curvature was raised (see module docstring).
    """

    a: np.ndarray
    b: np.ndarray
    delta: np.ndarray
    p0: np.ndarray
    C_H: np.ndarray
    stiffness: np.ndarray
    ellipticity: np.ndarray
    clamped: np.ndarray


def youngs_modulus(G, nu):
    """Young's modulus from shear modulus and Poisson's ratio.

    Parameters
    ----------
    G : float or array [Pa]
        Shear modulus (e.g. 82e9 in the Manchester benchmark, [CONTACT2025]).
    nu : float or array [-]
        Poisson's ratio.

    Returns
    -------
    E : float or numpy.ndarray [Pa]
        ``E = 2 G (1 + nu)``.
    """
    G = np.asarray(G, dtype=float)
    nu = np.asarray(nu, dtype=float)
    if np.any(~np.isfinite(G)) or np.any(G <= 0):
        raise ContactError("shear modulus G must be positive and finite")
    _check_nu(nu)
    E = 2.0 * G * (1.0 + nu)
    return float(E) if E.ndim == 0 else E


def contact_modulus(E, nu):
    """Contact modulus ``E* = E / (2 (1 - nu**2))`` [Pa] of two identical bodies."""
    E = np.asarray(E, dtype=float)
    nu = np.asarray(nu, dtype=float)
    _check_material(E, nu)
    return E / (2.0 * (1.0 - nu * nu))


# ---------------------------------------------------------------------------
# validation and clamping
# ---------------------------------------------------------------------------


def _check_nu(nu):
    if np.any(~np.isfinite(nu)) or np.any(nu <= -1.0) or np.any(nu > 0.5):
        raise ContactError("Poisson's ratio nu must lie in (-1, 0.5]")


def _check_material(E, nu):
    if np.any(~np.isfinite(E)) or np.any(E <= 0):
        raise ContactError("Young's modulus E must be positive and finite")
    _check_nu(nu)


def _clamp_curvatures(A, B):
    """Broadcast and floor the curvature sums; return (A, B, clamped)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if np.any(np.isnan(A)) or np.any(np.isnan(B)) or np.any(np.isinf(A)) or np.any(np.isinf(B)):
        raise ContactError("curvature sums A, B must be finite (got NaN or inf)")
    A, B = np.broadcast_arrays(A, B)
    floor = np.maximum(CURVATURE_FLOOR, np.maximum(A, B) / MAX_CURVATURE_RATIO)
    Ac = np.maximum(A, floor)
    Bc = np.maximum(B, floor)
    clamped = (Ac != A) | (Bc != B)
    return Ac, Bc, clamped


# ---------------------------------------------------------------------------
# exact ellipticity solve
# ---------------------------------------------------------------------------


def _solve_g(r):
    """g = min/max semi-axis ratio for curvature ratio r = max/min >= 1.

    Bracketed Newton iteration on t = ln g for
    F(t) = ln R_D(0,1,g^2) - ln R_D(0,g^2,1) - ln r, monotone decreasing in t.
    The root lies in [-ln r, 0] because the ratio exceeds r at g = 1/r.
    """
    r = np.asarray(r, dtype=float)
    lnr = np.log(r)
    g = np.ones_like(r)
    near = (r - 1.0) < _NEAR_CIRCLE
    g[near] = np.sqrt(1.0 - (4.0 / 3.0) * (r[near] - 1.0))
    work = ~near
    if not np.any(work):
        return g
    lnr_w = lnr[work]
    lo = -lnr_w.copy()
    hi = np.zeros_like(lnr_w)
    t = np.clip(-(2.0 / 3.0) * lnr_w, lo, hi)  # Johnson: a/b ~ (B/A)^(2/3)
    active = np.ones(t.shape, dtype=bool)
    for _ in range(_NEWTON_MAX_ITER):
        ti = t[active]
        g2 = np.exp(2.0 * ti)
        m = -np.expm1(2.0 * ti)  # 1 - g^2 without cancellation
        rda = elliprd(0.0, 1.0, g2)
        rdb = elliprd(0.0, g2, 1.0)
        K = elliprf(0.0, g2, 1.0)
        F = np.log(rda) - np.log(rdb) - lnr_w[active]
        # bracket update (F decreasing in t)
        lo_a, hi_a = lo[active], hi[active]
        lo_a = np.where(F > 0, ti, lo_a)
        hi_a = np.where(F <= 0, ti, hi_a)
        lo[active], hi[active] = lo_a, hi_a
        # d ln(ratio) / dt from dK/dm, dE/dm (Byrd & Friedman 710.00, 710.02)
        n1 = m * g2 * rda / 3.0  # E - (1-m) K
        d1 = m * rdb / 3.0  # K - E
        dn1 = -d1 / (2 * m) + K - n1 / (2 * m)
        dd1 = n1 / (2 * m * g2) + d1 / (2 * m)
        dF = (dn1 / n1 - dd1 / d1) * (-2.0 * g2) - 2.0
        step = -F / dF
        tn = ti + step
        outside = (tn <= lo_a) | (tn >= hi_a) | ~np.isfinite(tn)
        tn = np.where(outside, 0.5 * (lo_a + hi_a), tn)
        done = np.abs(tn - ti) < _NEWTON_TOL * np.maximum(1.0, np.abs(ti))
        done |= (hi_a - lo_a) < _NEWTON_TOL
        t[active] = tn
        idx = np.flatnonzero(active)
        active[idx[done]] = False
        if not np.any(active):
            break
    g[work] = np.exp(t)
    return g


def _coefficients_exact(u):
    """Exact (ln m_H, ln g, ln d) for u = |ln(B/A)| >= 0."""
    g = _solve_g(np.exp(u))
    g2 = g * g
    S = elliprd(0.0, g2, 1.0) + elliprd(0.0, 1.0, g2)
    mH = np.cbrt(2.0 * S / (3.0 * np.pi))
    d = 2.0 * elliprf(0.0, g2, 1.0) / (np.pi * mH)
    return np.log(mH), np.log(g), np.log(d)


# ---------------------------------------------------------------------------
# fast path table
# ---------------------------------------------------------------------------

_TABLE_NODES = 1025
_U_MAX = float(np.log(MAX_CURVATURE_RATIO))


def _build_table():
    u = np.linspace(0.0, _U_MAX, _TABLE_NODES)
    ln_m, ln_g, ln_d = _coefficients_exact(u)
    spline = CubicSpline(u, np.stack([ln_m, ln_g, ln_d], axis=-1), bc_type="not-a-knot")
    # spline.c: (4, n-1, 3) polynomial coefficients in (u - u_i), highest first
    return u[1] - u[0], np.ascontiguousarray(spline.c.transpose(1, 0, 2))


_TABLE_H, _TABLE_C = _build_table()  # (n-1, 4, 3)


def _coefficients_fast(u):
    """Table (ln m_H, ln g, ln d) for u in [0, ln MAX_CURVATURE_RATIO]."""
    s = u * (1.0 / _TABLE_H)
    i = np.minimum(s.astype(np.intp), _TABLE_C.shape[0] - 1)
    x = (s - i) * _TABLE_H
    c = _TABLE_C[i]  # (..., 4, 3)
    x = x[..., None]
    val = ((c[..., 0, :] * x + c[..., 1, :]) * x + c[..., 2, :]) * x + c[..., 3, :]
    return val[..., 0], val[..., 1], val[..., 2]


# ---------------------------------------------------------------------------
# assembly
# ---------------------------------------------------------------------------


def _geometry(A, B, E, nu, fast):
    Ac, Bc, clamped = _clamp_curvatures(A, B)
    E = np.asarray(E, dtype=float)
    nu = np.asarray(nu, dtype=float)
    _check_material(E, nu)
    Estar = E / (2.0 * (1.0 - nu * nu))
    lnr = np.log(Bc) - np.log(Ac)
    u = np.minimum(np.abs(lnr), _U_MAX)
    if fast:
        ln_m, ln_g, ln_d = _coefficients_fast(u)
    else:
        ln_m, ln_g, ln_d = _coefficients_exact(u.ravel())
        ln_m, ln_g, ln_d = (v.reshape(u.shape) for v in (ln_m, ln_g, ln_d))
    mH = np.exp(ln_m)
    g = np.exp(ln_g)
    d = np.exp(ln_d)
    # x is the major axis when the x curvature is the smaller one (A <= B)
    x_major = lnr >= 0
    fx = np.where(x_major, 1.0, g)
    fy = np.where(x_major, g, 1.0)
    return Ac + Bc, Estar, mH, d, fx, fy, clamped


def _patch(S, Estar, mH, d, fx, fy, clamped, N):
    """HertzPatch from the geometry and the normal force N >= 0."""
    Q = np.cbrt(3.0 * N / (4.0 * Estar * S))
    a = mH * fx * Q
    b = mH * fy * Q
    delta = d * S * Q * Q
    C_H = 4.0 * Estar / (3.0 * d**1.5 * np.sqrt(S))
    area = np.pi * a * b
    with np.errstate(invalid="ignore", divide="ignore"):
        p0 = np.where(area > 0, 1.5 * N / np.where(area > 0, area, 1.0), 0.0)
    stiffness = 1.5 * C_H * np.sqrt(delta)
    shape = np.broadcast_shapes(a.shape, clamped.shape, C_H.shape)

    def bc(v):
        return np.broadcast_to(v, shape).copy()

    return HertzPatch(
        a=bc(a),
        b=bc(b),
        delta=bc(delta),
        p0=bc(p0),
        C_H=bc(C_H),
        stiffness=bc(stiffness),
        ellipticity=bc(fx / fy),
        clamped=bc(clamped),
    )


def _check_force(N):
    N = np.asarray(N, dtype=float)
    if np.any(~np.isfinite(N)) or np.any(N < 0):
        raise ContactError("normal force N must be finite and >= 0 (no tension in Hertz contact)")
    return N


@njit(cache=True)
def _fast_kernel(A, B, Estar, N, table_h, table_c, u_max, a, b, delta, p0, C_H, stiffness,
                 ellipticity, clamped):
    """:func:`hertz_fast` per patch in one pass (no array temporaries).

    The same operations in the same order as :func:`_geometry` (``fast=True``)
    and :func:`_patch`, so that the results equal theirs (checked in
    tests/contact/test_hertz.py).  ``Estar`` and ``N`` have one entry or one
    per patch; every other array has one per patch.
    """
    n_seg = table_c.shape[0]
    inv_h = 1.0 / table_h
    one_e = Estar.size == 1
    one_n = N.size == 1
    for k in range(A.size):
        Ak = A[k]
        Bk = B[k]
        floor = max(CURVATURE_FLOOR, max(Ak, Bk) / MAX_CURVATURE_RATIO)
        Ac = max(Ak, floor)
        Bc = max(Bk, floor)
        clamped[k] = (Ac != Ak) or (Bc != Bk)
        lnr = np.log(Bc) - np.log(Ac)
        u = min(abs(lnr), u_max)
        s = u * inv_h
        i = min(int(s), n_seg - 1)
        x = (s - i) * table_h
        ln_m = ((table_c[i, 0, 0] * x + table_c[i, 1, 0]) * x + table_c[i, 2, 0]) * x \
            + table_c[i, 3, 0]
        ln_g = ((table_c[i, 0, 1] * x + table_c[i, 1, 1]) * x + table_c[i, 2, 1]) * x \
            + table_c[i, 3, 1]
        ln_d = ((table_c[i, 0, 2] * x + table_c[i, 1, 2]) * x + table_c[i, 2, 2]) * x \
            + table_c[i, 3, 2]
        mH = np.exp(ln_m)
        g = np.exp(ln_g)
        d = np.exp(ln_d)
        if lnr >= 0:
            fx = 1.0
            fy = g
        else:
            fx = g
            fy = 1.0
        S = Ac + Bc
        es = Estar[0] if one_e else Estar[k]
        Nk = N[0] if one_n else N[k]
        Q = np.cbrt(3.0 * Nk / (4.0 * es * S))
        ak = mH * fx * Q
        bk = mH * fy * Q
        dk = d * S * Q * Q
        ch = 4.0 * es / (3.0 * d**1.5 * np.sqrt(S))
        area = np.pi * ak * bk
        a[k] = ak
        b[k] = bk
        delta[k] = dk
        p0[k] = 1.5 * Nk / area if area > 0 else 0.0
        C_H[k] = ch
        stiffness[k] = 1.5 * ch * np.sqrt(dk)
        ellipticity[k] = fx / fy


def _flat(v, shape, *, single=False):
    """``v`` as a 1-D array of one entry per element of ``shape`` (a copy only
    where broadcasting needs one), or with ``single`` of one entry if ``v``
    holds a single value."""
    if single and v.size == 1:
        return v.reshape(1)
    return np.ascontiguousarray(np.broadcast_to(v, shape)).reshape(-1)


def hertz_exact(A, B, N, E=STEEL_E, nu=STEEL_NU):
    """Hertz contact ellipses with exact elliptic integrals.

    Parameters
    ----------
    A, B : array_like [1/m]
        Half sums of principal curvatures in x (rolling) and y (lateral),
        convex positive; broadcastable.  See the module docstring for the clamp.
    N : array_like [N]
        Normal force, >= 0.
    E : float or array_like [Pa]
        Young's modulus of both bodies (use :func:`youngs_modulus` from G).
    nu : float or array_like [-]
        Poisson's ratio of both bodies.

    Returns
    -------
    HertzPatch
        Arrays of the broadcast shape.  N = 0 gives a = b = delta = p0 = 0.

    Raises
    ------
    ContactError
        NaN/inf inputs, N < 0, E <= 0 or nu outside (-1, 0.5].
    """
    N = _check_force(N)
    geom = _geometry(A, B, E, nu, fast=False)
    return _patch(*geom, N)


def hertz_fast(A, B, N, E=STEEL_E, nu=STEEL_NU):
    """Hertz contact ellipses from a precomputed table (for time stepping).

    Same parameters, result and errors as :func:`hertz_exact`.  The elliptic
    integral functions are read from a cubic spline over ``|ln(B/A)|`` with
    1025 nodes up to ``MAX_CURVATURE_RATIO``.  Maximum relative error in a, b,
    delta and p0 against :func:`hertz_exact` for ``B/A`` in 1e-3 .. 1e3: below
    1e-9 (measured about 3e-11), asserted in tests/contact/test_hertz.py.
    """
    N = _check_force(N)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ContactError("curvature sums A, B must be finite (got NaN or inf)")
    E = np.asarray(E, dtype=float)
    nu = np.asarray(nu, dtype=float)
    _check_material(E, nu)
    Estar = E / (2.0 * (1.0 - nu * nu))
    shape = np.broadcast_shapes(A.shape, B.shape, N.shape, Estar.shape)
    # one fused pass over the patches: the numpy path (_geometry, _patch) made
    # some 40 temporaries per patch array and was memory bound
    out = [np.empty(shape) for _ in range(7)]
    clamped = np.empty(shape, dtype=bool)
    _fast_kernel(_flat(A, shape), _flat(B, shape), _flat(Estar, shape, single=True),
                 _flat(N, shape, single=True),
                 _TABLE_H, _TABLE_C, _U_MAX, *(v.reshape(-1) for v in out),
                 clamped.reshape(-1))
    a, b, delta, p0, C_H, stiffness, ellipticity = out
    return HertzPatch(a=a, b=b, delta=delta, p0=p0, C_H=C_H, stiffness=stiffness,
                      ellipticity=ellipticity, clamped=clamped)


def hertz_constant(A, B, E=STEEL_E, nu=STEEL_NU, *, fast=False):
    """Hertz constant ``C_H`` [N/m^1.5] with ``N = C_H delta**1.5``.

    Depends on geometry and material only, so that an elastic contact solver
    can turn a penetration into a force before N is known.

    Parameters
    ----------
    A, B : array_like [1/m]
        Half curvature sums (see :func:`hertz_exact`).
    E, nu : float or array_like [Pa], [-]
        Material.
    fast : bool
        Use the table (see :func:`hertz_fast`) instead of the exact solve.

    Returns
    -------
    C_H : numpy.ndarray [N/m^1.5]
    """
    S, Estar, _mH, d, _fx, _fy, _clamped = _geometry(A, B, E, nu, fast=fast)
    return 4.0 * Estar / (3.0 * d**1.5 * np.sqrt(S))


def hertz_from_approach(A, B, delta, E=STEEL_E, nu=STEEL_NU, *, fast=False):
    """Hertz contact ellipses from the approach (penetration) delta.

    Parameters
    ----------
    A, B : array_like [1/m]
        Half curvature sums (see :func:`hertz_exact`).
    delta : array_like [m]
        Approach of the bodies.  ``delta <= 0`` means no contact and gives
        N = 0 (a = b = p0 = 0), not an error, so that separated wheels can be
        passed through unchanged.
    E, nu : float or array_like [Pa], [-]
        Material.
    fast : bool
        Use the table (see :func:`hertz_fast`).

    Returns
    -------
    HertzPatch
        ``N = C_H delta**1.5`` is ``(2/3) pi a b p0``.
    """
    delta = np.asarray(delta, dtype=float)
    if np.any(~np.isfinite(delta)):
        raise ContactError("approach delta must be finite (got NaN or inf)")
    S, Estar, mH, d, fx, fy, clamped = _geometry(A, B, E, nu, fast=fast)
    C_H = 4.0 * Estar / (3.0 * d**1.5 * np.sqrt(S))
    N = C_H * np.maximum(delta, 0.0) ** 1.5
    return _patch(S, Estar, mH, d, fx, fy, clamped, N)
