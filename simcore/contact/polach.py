"""Polach's creep force model with spin and slip-velocity dependent friction.

Sources: [Polach1999] (spin, FORTRAN listing); [Polach2005] (kA, kS, falling
friction).  Conventions (frame, creepages, forces on the wheel)
are those of :mod:`simcore.contact.kalker`; Polach's longitudinal creepage
``s_x``, lateral ``s_y`` and spin ``psi`` are ``xi``, ``eta`` and ``phi`` here.

Model, per patch (Q = N the wheel load)::

    mu      = mu0 [(1 - A) exp(-B w) + A],   w = V s_C        (slip velocity)
    s_yC    = s_y + psi a  if |s_y + psi a| > |s_y|  else  s_y
    s_C     = sqrt(s_x^2 + s_yC^2),  s = sqrt(s_x^2 + s_y^2)
    c_jj    = sqrt((C11 s_x / s)^2 + (C22 s_y / s)^2)
    eps     = pi G a b c_jj s_C / (4 Q mu)
    F       = (2 Q mu / pi) [kA eps / (1 + (kA eps)^2) + atan(kS eps)]
    K_M     = 1 + 6.3 (1 - exp(-a/b))
    eps_M   = 8 b sqrt(a b) G C23 |s_yC| / (3 K_M Q mu)
    delta   = (eps_M^2 - 1) / (eps_M^2 + 1)
    F_yS    = (9/16) a Q mu K_M [eps_M (-delta^3/3 + delta^2/2 - 1/6) + (1/3)(1 - delta^2)^1.5]
    Fx      = -F s_x / s_C
    Fy      = -F s_y / s_C - F_yS psi / s_C

Notes on choices
----------------
* The condition on ``s_yC``: one reading of [Polach2005] and one public port read
  "when |s_y + psi a| <= |s_y|", another public port and Polach (1999) text use
  the spin-corrected value when it *increases* the lateral creepage.  The
  "<=" reading makes the lateral force of pure spin vanish, which contradicts
  linear theory (Fy = -G (ab)^1.5 C23 phi); this module uses ">" and its
  tests check the pure-spin linear limit.
* The spin term ``eps_M`` uses |s_yC| as published, so the small-spin lateral
  force equals linear theory only when s_x = 0.
* ``F`` is evaluated as ``G a b c_jj s_C f(eps)`` with
  ``f = [kA / (1 + (kA eps)^2) + kS atan(kS eps) / (kS eps)] / 2``, which is
  algebraically identical and has no 0/0 at zero creepage.  At small creepage
  ``f -> (kA + kS) / 2``: with kA = kS = 1 the linear theory is recovered
  for pure longitudinal or pure lateral creepage (under combined creepage
  c_jj mixes C11 and C22, as Polach intends).
* Polach gives no spin moment.  ``Mz`` is Kalker's linear spin moment scaled by
  the ratio of the Polach resultant |(Fx, Fy)| to the linear-theory resultant
  (1 at vanishing creepage).  This saturates Mz with the forces but goes to
  zero for large pure spin together with Polach's F_yS; treat Mz as indicative.
* Friction falls with the slip velocity ``w = V s_C`` [m/s] (Polach 2005).
  With ``A = 1`` (default) friction is constant ``mu0``.

Parameter sets ([Polach2005], Table 1): :data:`POLACH_DRY`
and :data:`POLACH_WET`, usable as ``polach(..., **POLACH_DRY)``.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
from numba import njit

from simcore.contact.kalker import CreepResult, kalker_coefficients
from simcore.errors import ContactError

#: Dry rail (Polach 2005): kA, kS [-], mu0 [-], A [-], B [s/m].
POLACH_DRY = MappingProxyType({"kA": 1.00, "kS": 0.40, "mu0": 0.55, "A": 0.40, "B": 0.60})
#: Wet rail (Polach 2005).
POLACH_WET = MappingProxyType({"kA": 0.30, "kS": 0.10, "mu0": 0.30, "A": 0.40, "B": 0.20})


def friction_coefficient(mu0, w, A=1.0, B=0.0):
    """Friction falling with slip velocity (Polach 2005).

    Parameters
    ----------
    mu0 : array_like [-]
        Maximum (static) friction coefficient.
    w : array_like [m/s]
        Magnitude of the slip velocity.
    A : array_like [-]
        Ratio of the friction at infinite slip velocity to mu0 (1 = constant).
    B : array_like [s/m]
        Exponential rate of the decrease.

    Returns
    -------
    mu : numpy.ndarray [-]
        ``mu0 [(1 - A) exp(-B w) + A]``.
    """
    w = np.asarray(w, dtype=float)
    return np.asarray(mu0, dtype=float) * ((1.0 - A) * np.exp(-np.asarray(B) * w) + A)


def _check_parameters(mu0, kA, kS, A, B, V):
    checks = (
        ("mu0", mu0, lambda x: x > 0, "> 0"),
        ("kA", kA, lambda x: x > 0, "> 0"),
        ("kS", kS, lambda x: x > 0, "> 0"),
        ("A", A, lambda x: x > 0, "> 0"),
        ("B", B, lambda x: x >= 0, ">= 0 [s/m]"),
        ("V", V, lambda x: x >= 0, ">= 0 [m/s]"),
    )
    for name, value, ok, rule in checks:
        arr = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(arr)) or not np.all(ok(arr)):
            raise ContactError(f"Polach parameter {name} must be finite and {rule}")


def polach(a, b, N, xi, eta, phi, V, mu0, G, nu, kA=1.0, kS=1.0, A=1.0, B=0.0):
    """Creep forces by Polach's method (see the module docstring).

    Parameters
    ----------
    a, b : array_like [m]
        Contact semi-axes along x (rolling) and y (lateral), >= 0.
    N : array_like [N]
        Normal force Q, >= 0.  Patches with a, b or N zero give zero forces.
    xi, eta : array_like [-]
        Longitudinal and lateral creepage.
    phi : array_like [1/m]
        Spin creepage.
    V : array_like [m/s]
        Rolling speed (for the slip velocity of the falling friction), >= 0.
    mu0 : array_like [-]
        Maximum friction coefficient.
    G : float or array_like [Pa]
        Shear modulus.
    nu : float or array_like [-]
        Poisson's ratio (0 .. 0.5).
    kA, kS : array_like [-]
        Reduction factors in the areas of adhesion and slip (1 = Kalker).
    A : array_like [-]
        mu_infinity / mu0 (1 = constant friction).
    B : array_like [s/m]
        Rate of friction decrease with slip velocity.

    Returns
    -------
    CreepResult
        Fx, Fy [N], Mz [N m] of the broadcast shape; ``distribution`` is None.

    Raises
    ------
    ContactError
        Invalid geometry, creepage or model parameters.
    """
    shape, inputs, coefficients, params = _inputs(a, b, N, xi, eta, phi, V, mu0, G, nu, kA, kS,
                                                  A, B)
    # one fused pass over the patches; the array form (_polach_arrays, the
    # reference it is tested against) made some 80 temporaries per patch array
    out = [np.empty(shape) for _ in range(3)]
    _polach_kernel(*(v.reshape(-1) for v in inputs),
                   *(np.ascontiguousarray(c).reshape(-1) for c in coefficients),
                   *(_flat(np.asarray(v, dtype=float), shape) for v in params),
                   *(v.reshape(-1) for v in out))
    return CreepResult(Fx=out[0], Fy=out[1], Mz=out[2])


def _polach_reference(a, b, N, xi, eta, phi, V, mu0, G, nu, kA=1.0, kS=1.0, A=1.0, B=0.0):
    """:func:`polach` by whole-array numpy operations (the reference of the
    fused kernel in the tests)."""
    _shape, inputs, coefficients, params = _inputs(a, b, N, xi, eta, phi, V, mu0, G, nu, kA, kS,
                                                   A, B)
    Fx, Fy, Mz = _polach_arrays(*inputs, *coefficients, *params)
    return CreepResult(Fx=Fx, Fy=Fy, Mz=Mz)


def _inputs(a, b, N, xi, eta, phi, V, mu0, G, nu, kA, kS, A, B):
    """Checked and broadcast inputs: shape, (active, a, b, Q, s_x, s_y, psi)
    with safe dummies where inactive, Kalker's (C11, C22, C23, C33) and the
    parameters (V, mu0, G, kA, kS, A, B)."""
    _check_parameters(mu0, kA, kS, A, B, V)
    G = np.asarray(G, dtype=float)
    if np.any(~np.isfinite(G)) or np.any(G <= 0):
        raise ContactError("shear modulus G must be positive and finite")
    a, b, N, sx, sy, psi = (np.asarray(v, dtype=float) for v in (a, b, N, xi, eta, phi))
    for name, arr in (("a", a), ("b", b), ("N", N), ("xi", sx), ("eta", sy), ("phi", psi)):
        if not np.all(np.isfinite(arr)):
            raise ContactError(f"Polach input {name} must be finite (got NaN or inf)")
    if np.any(a < 0) or np.any(b < 0) or np.any(N < 0):
        raise ContactError("Polach inputs a, b, N must be >= 0")
    shape = np.broadcast_shapes(
        a.shape,
        b.shape,
        N.shape,
        sx.shape,
        sy.shape,
        psi.shape,
        np.shape(V),
        np.shape(mu0),
        G.shape,
        np.shape(nu),
        np.shape(kA),
        np.shape(kS),
        np.shape(A),
        np.shape(B),
    )
    a, b, N, sx, sy, psi = (np.broadcast_to(v, shape) for v in (a, b, N, sx, sy, psi))
    active = (a > 0) & (b > 0) & (N > 0)
    a_ = np.where(active, a, 1.0)
    b_ = np.where(active, b, 1.0)
    Q = np.where(active, N, 1.0)

    C11, C22, C23, C33 = kalker_coefficients(a_, b_, nu)
    return (shape, (active, a_, b_, Q, sx, sy, psi), (C11, C22, C23, C33),
            (V, mu0, G, kA, kS, A, B))


def _flat(v, shape):
    """One entry if ``v`` is a single value, else one per element of ``shape``."""
    if v.size == 1:
        return v.reshape(1)
    return np.ascontiguousarray(np.broadcast_to(v, shape)).reshape(-1)


@njit(cache=True)
def _polach_kernel(active, a, b, Q, sx, sy, psi, C11, C22, C23, C33, V, mu0, G, kA, kS,
                   A, B, Fx_out, Fy_out, Mz_out):
    """:func:`_polach_arrays` per patch in one pass: the same operations in the
    same order.  The parameters V .. B have one entry or one per patch."""
    one_v, one_mu, one_g = V.size == 1, mu0.size == 1, G.size == 1
    one_ka, one_ks, one_a, one_b = kA.size == 1, kS.size == 1, A.size == 1, B.size == 1
    for k in range(a.size):
        if not active[k]:
            Fx_out[k] = 0.0
            Fy_out[k] = 0.0
            Mz_out[k] = 0.0
            continue
        Vk = V[0] if one_v else V[k]
        mu0k = mu0[0] if one_mu else mu0[k]
        Gk = G[0] if one_g else G[k]
        kAk = kA[0] if one_ka else kA[k]
        kSk = kS[0] if one_ks else kS[k]
        Ak = A[0] if one_a else A[k]
        Bk = B[0] if one_b else B[k]
        a_, b_, Qk, x, y, p = a[k], b[k], Q[k], sx[k], sy[k], psi[k]
        c11, c22, c23, c33 = C11[k], C22[k], C23[k], C33[k]
        ab = a_ * b_
        sab = np.sqrt(ab)
        sy_spin = y + p * a_
        syC = sy_spin if abs(sy_spin) > abs(y) else y
        sC = np.hypot(x, syC)
        s = np.hypot(x, y)
        sC_safe = sC if sC > 0 else 1.0
        cjj = np.hypot(c11 * x, c22 * y) / s if s > 0 else 0.0
        mu = mu0k * ((1.0 - Ak) * np.exp(-Bk * (Vk * sC)) + Ak)
        eps = np.pi * Gk * ab * cjj * sC / (4.0 * Qk * mu)
        kS_eps = kSk * eps
        atanc = np.arctan(kS_eps) / kS_eps if kS_eps > 0 else 1.0
        kA_eps = kAk * eps
        f = 0.5 * (kAk / (1.0 + kA_eps * kA_eps) + kSk * atanc)
        lin = Gk * ab * cjj * f
        Fx = -lin * x
        Fy = -lin * y
        KM = 1.0 + 6.3 * (1.0 - np.exp(-a_ / b_))
        epsM = 8.0 * b_ * sab * Gk * c23 * abs(syC) / (3.0 * KM * Qk * mu)
        d = 2.0 / (epsM * epsM + 1.0)
        h = epsM * d * d * (d / 3.0 - 0.5) + (d * (2.0 - d)) ** 1.5 / 3.0
        FyS = (9.0 / 16.0) * a_ * Qk * mu * KM * h
        Fy = Fy - FyS * p / sC_safe
        Fx_lin = -Gk * ab * c11 * x
        Fy_lin = -Gk * ab * (c22 * y + sab * c23 * p)
        Mz_lin = Gk * ab * sab * (c23 * y - sab * c33 * p)
        F_lin = np.hypot(Fx_lin, Fy_lin)
        ratio = np.hypot(Fx, Fy) / F_lin if F_lin > 0 else 1.0
        Fx_out[k] = Fx
        Fy_out[k] = Fy
        Mz_out[k] = Mz_lin * ratio


def _polach_arrays(active, a_, b_, Q, sx, sy, psi, C11, C22, C23, C33, V, mu0, G, kA, kS, A,
                   B):
    """The array form of the model (module docstring): (Fx, Fy, Mz)."""
    ab = a_ * b_
    sab = np.sqrt(ab)

    # spin-corrected lateral creepage (see module docstring for the condition)
    sy_spin = sy + psi * a_
    syC = np.where(np.abs(sy_spin) > np.abs(sy), sy_spin, sy)
    sC = np.hypot(sx, syC)
    s = np.hypot(sx, sy)
    s_safe = np.where(s > 0, s, 1.0)
    sC_safe = np.where(sC > 0, sC, 1.0)
    cjj = np.where(s > 0, np.hypot(C11 * sx, C22 * sy) / s_safe, 0.0)

    mu = friction_coefficient(mu0, np.asarray(V, dtype=float) * sC, A, B)
    eps = np.pi * G * ab * cjj * sC / (4.0 * Q * mu)
    kS_eps = kS * eps
    atanc = np.where(kS_eps > 0, np.arctan(kS_eps) / np.where(kS_eps > 0, kS_eps, 1.0), 1.0)
    f = 0.5 * (kA / (1.0 + (kA * eps) ** 2) + kS * atanc)
    lin = G * ab * cjj * f  # F / s_C
    Fx = -lin * sx
    Fy = -lin * sy

    KM = 1.0 + 6.3 * (1.0 - np.exp(-a_ / b_))
    epsM = 8.0 * b_ * sab * G * C23 * np.abs(syC) / (3.0 * KM * Q * mu)
    # delta written through d = 1 - delta = 2 / (eps_M^2 + 1): no cancellation
    d = 2.0 / (epsM * epsM + 1.0)
    h = epsM * d * d * (d / 3.0 - 0.5) + (d * (2.0 - d)) ** 1.5 / 3.0
    FyS = (9.0 / 16.0) * a_ * Q * mu * KM * h
    Fy = Fy - FyS * psi / sC_safe

    # spin moment: linear theory scaled by |F_polach| / |F_linear| (see docstring)
    Fx_lin = -G * ab * C11 * sx
    Fy_lin = -G * ab * (C22 * sy + sab * C23 * psi)
    Mz_lin = G * ab * sab * (C23 * sy - sab * C33 * psi)
    F_lin = np.hypot(Fx_lin, Fy_lin)
    ratio = np.where(F_lin > 0, np.hypot(Fx, Fy) / np.where(F_lin > 0, F_lin, 1.0), 1.0)
    Mz = Mz_lin * ratio

    zero = ~active
    return tuple(np.where(zero, 0.0, v) for v in (Fx, Fy, Mz))
