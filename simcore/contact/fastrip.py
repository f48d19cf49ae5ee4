"""FaStrip-type tangential solution: Kalker's strip theory, solved per strip.

An alternative to FASTSIM behind the same interface (:class:`FastsimResult`),
selected with the creep-law option ``tangential: "fastrip"``.

Sources
-------
* [Sichani2016] M. Sh. Sichani, R. Enblom, M. Berg (2016), "An alternative to
  FASTSIM for tangential solution of the wheel-rail contact", Vehicle System
  Dynamics 54(6): strip theory (each strip along the rolling
  direction solved as a two-dimensional rolling contact), amended so that it
  holds for any ellipse, combined with a numerical treatment of spin.
* [Kalker1967] J.J. Kalker, strip theory of rolling contact (thesis, Delft
  1967; Kalker 1990, *Three-dimensional elastic bodies in rolling contact*):
  each strip of half-length ``a_j`` behaves like a 2-D half-plane contact.
* CONTACT's user guide ("Flexibilities of the simplified theory", M = 5)
  describes its FaStrip as the combination of the simplified theory with
  strip theory.

What is implemented here (and what is not): the paper's own equations were
not available to this implementation; the method below follows the published
*construction* (strip theory per strip, linear theory matched for any ellipse,
spin handled numerically in the strips) and is validated against Kalker's
linear theory and CONTACT's exact solution, not against the paper's tables.

Theory
------
Frame, creepages and forces ON THE WHEEL as :mod:`simcore.contact.kalker`.
Strip ``j`` at ``y_j`` (width ``dy = 2 b / ny``) has half-length ``a_j = a
sqrt(1 - (y_j/b)**2)`` and elliptic pressure (cell sum scaled to N, as
FASTSIM).  Along a strip the 2-D half-plane relation between the traction
``tau`` [Pa] and the surface displacement difference ``u`` is::

    u_k(x) = -(lambda_k / pi) * integral tau_k(s) ln|x - s| ds,   k = x, y

and the local slip (sliding velocity / V) of steady rolling, material
entering at the leading edge ``x = +a_j``::

    s_k(x) = w_k(x) - du_k/dx,      w = (xi - kappa33 phi y_j,  eta + kappa23 phi x)

(the rigid slip of :mod:`simcore.contact.kalker`, with the spin terms scaled,
below).  Adhesion: ``s = 0``, ``|tau| <= mu p``; slip: ``tau = -mu p s/|s|``
(Coulomb, the traction opposes the local slip).

Compliances (the amendment "for any ellipse").  For constant creepage the
full-adhesion 2-D solution is ``tau = -(w / lambda) sqrt((a_j - x)/(a_j +
x))``, force per unit width ``-pi a_j w / lambda``; integrated over the
strips ``F = -(pi^2 a b / (2 lambda)) w``.  Choosing::

    lambda_x = pi^2 / (2 G C11),   lambda_y = pi^2 / (2 G C22)

makes Fx(xi) and Fy(eta) equal Kalker's linear theory for every a/b (pure
strip theory, lambda_x = 2 (1 - nu) / G, lambda_y = 2 / G, is the a/b -> 0
limit of these).  Spin: the lateral rigid slip ``phi x`` gives the
elliptic full-adhesion traction ``-(phi a_j / lambda_y) sqrt(1 - x^2/a_j^2)``
(no moment) and ``-phi y`` a strip-wise longitudinal creepage; their linear
Fy(phi) and Mz(phi) equal Kalker's C23 and C33 with::

    kappa23 = (3 pi / 4) (C23 / C22) sqrt(b / a),   kappa33 = 4 C33 a / (C11 b)

The coupling Mz(eta) of the strips is ``-(4 / (3 pi)) G C22 a^2 b eta``,
Kalker's ``G (a b)^1.5 C23 eta`` times ``(4 / (3 pi)) (C22 / C23)
sqrt(a/b)`` (not corrected: the theory has no parameter left for it).

Discretisation and solver
-------------------------
``nx`` cells of length ``h_j = 2 a_j / nx`` per strip, centres as FASTSIM
(i = 0 at the leading edge).  Piecewise-constant tractions; the derivative
is the backward difference toward the leading edge, so with ``F(t) = t ln|t|
- t`` and ``g(m) = F(m + 1/2) - F(m - 1/2)``::

    s_i = w_i + lambda * sum_k B_ik tau_k,   B_ik = -(g(k - i) - g(k - i + 1)) / pi

``B`` is the same dimensionless matrix for every strip (the ``h ln h``
terms cancel).  The difference is centred half a cell upstream of ``x_i``,
so the rigid slip ``phi x`` is taken there too (as FASTSIM's mean x over a
step); without that the linear spin moment carried an error of first order
in the cell size (+18 % at nx = 25).

Coulomb's law is the variational inequality "find tau in the discs ``|tau|
<= mu p`` with ``s(tau) . (tau' - tau) >= 0`` for every tau' in them";
``B + B^T`` is positive definite, so ``s`` is strongly monotone and the
solution unique.  It is solved by Korpelevich's extragradient projection
(:func:`_solve_strips`), vectorised over all strips of all patches, until no
traction changes by more than ``tol`` of the strip's largest traction.
Gauss-Seidel marching from the leading edge diverges here (iteration-matrix
radius > 20 at nx = 10) and an active-set iteration cycled on CONTACT's
example; both were tried and dropped.
Cost: ``nx^2`` per strip and iteration (FASTSIM: ``nx`` per strip, once), some
40-70 iterations: measured 0.7 ms per patch at 10 x 10 and 3.5 ms at 25 x 25
(benchmarks/bench_patch_laws.py, about 120 times FASTSIM on the same grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simcore.contact.fastsim import FastsimResult, _as_patches, _check_grid, _check_physics
from simcore.contact.kalker import kalker_coefficients
from simcore.errors import ContactError

#: Default iteration tolerance, relative to each strip's largest traction.
FASTRIP_TOL = 1e-6
#: Default largest number of extragradient iterations.
FASTRIP_MAX_SWEEPS = 5000
_TINY = 1e-300
_CHUNK_ROWS = 1024  # strips per vectorised block (temporaries: about 10 x rows x nx floats)


@dataclass(frozen=True)
class FastripResult(FastsimResult):
    """A :class:`~simcore.contact.fastsim.FastsimResult` with the solver's diagnostic.

    Attributes
    ----------
    iterations : int
        Extragradient iterations the call used (the largest over its blocks of
        strips); at most ``max_sweeps``.
    """

    iterations: int = 0


def _strip_matrix(nx: int) -> np.ndarray:
    """Dimensionless steady-rolling influence matrix ``B`` (module docstring)."""

    def F(t):
        t = np.asarray(t, float)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(t == 0, 0.0, t * np.log(np.abs(t)) - t)

    def g(m):
        return F(m + 0.5) - F(m - 0.5)

    i = np.arange(nx)[:, None]
    k = np.arange(nx)[None, :]
    return -(g(k - i) - g(k - i + 1)) / np.pi


def _project(tx, ty, g):
    """Traction scaled onto the Coulomb disc ``|tau| <= g`` (cell-wise)."""
    mag = np.sqrt(tx * tx + ty * ty)
    f = np.minimum(1.0, g / np.maximum(mag, _TINY))
    return tx * f, ty * f


def _solve_strips(B, wx, wy, g, lx, ly, tol, max_iter):
    """Extragradient solution of the strips' steady rolling problems.

    ``B`` (nx, nx); ``wx, wy, g`` (M, nx) rigid slip and traction bound;
    ``lx, ly`` (M,) compliances.  Coulomb's law (adhesion ``s = 0`` inside
    the disc, ``tau = -g s/|s|`` on it) is the variational inequality: find
    ``tau`` in the discs with ``s(tau) . (tau' - tau) >= 0`` for all ``tau'``
    in them, ``s = w + lambda B tau``.  ``B + B^T`` is positive definite
    (smallest eigenvalue 0.045 / 0.023 for nx = 25 / 50, norm of B 0.99), so
    ``s`` is strongly monotone and the solution unique; Korpelevich's
    extragradient iteration with step ``rho = 0.9 / (lambda_max |B|)``::

        tau_bar = P(tau - rho s(tau)),   tau <- P(tau - rho s(tau_bar))

    converges to it (P: projection on the discs).  Stops when no traction
    changes by more than ``tol`` times the strip's largest traction.  Returns
    ``tau_x, tau_y`` (M, nx) and the iterations used.
    """
    M, nx = wx.shape
    BT = B.T
    normB = float(np.linalg.norm(B, 2))
    rho = (0.9 / (np.maximum(lx, ly) * normB))[:, None]
    lxc, lyc = lx[:, None], ly[:, None]
    tx = np.zeros((M, nx))
    ty = np.zeros((M, nx))
    it = 0
    for it in range(1, max_iter + 1):
        bx, by = _project(tx - rho * (wx + lxc * (tx @ BT)), ty - rho * (wy + lyc * (ty @ BT)), g)
        nx_, ny_ = _project(tx - rho * (wx + lxc * (bx @ BT)), ty - rho * (wy + lyc * (by @ BT)),
                            g)
        change = np.max(np.abs(nx_ - tx) + np.abs(ny_ - ty), axis=1)
        tx, ty = nx_, ny_
        scale = np.max(np.abs(tx) + np.abs(ty), axis=1)
        if np.all(change <= tol * scale):
            break
    return tx, ty, it


def strip_parameters(a, b, G, nu):
    """Compliances and spin factors of the strips.

    Parameters
    ----------
    a, b : array_like [m]
        Semi-axes, > 0.
    G : array_like [Pa]
        Shear modulus.
    nu : float or array_like [-]
        Poisson's ratio.

    Returns
    -------
    lam_x, lam_y : numpy.ndarray [1/Pa]
        ``pi^2 / (2 G C11)``, ``pi^2 / (2 G C22)``.
    kappa23, kappa33 : numpy.ndarray [-]
        Spin factors making Fy(phi), Mz(phi) equal Kalker's C23, C33.
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    G = np.asarray(G, float)
    C11, C22, C23, C33 = kalker_coefficients(a, b, nu)
    lam_x = np.pi ** 2 / (2.0 * G * C11)
    lam_y = np.pi ** 2 / (2.0 * G * C22)
    kappa23 = 0.75 * np.pi * (C23 / C22) * np.sqrt(b / a)
    kappa33 = 4.0 * C33 * a / (C11 * b)
    return lam_x, lam_y, kappa23, kappa33


def fastrip(a, b, N, xi, eta, phi, mu, G, nu, nx=25, ny=25, distribution=False,
            tol=FASTRIP_TOL, max_sweeps=FASTRIP_MAX_SWEEPS, spin_correction=True):
    """Creep forces by the FaStrip-type strip solution on Hertz patches.

    Parameters
    ----------
    a, b : array_like [m]
        Contact semi-axes along x (rolling) and y (lateral), >= 0.
    N : array_like [N]
        Normal force, >= 0.
    xi, eta : array_like [-]
        Longitudinal and lateral creepage.
    phi : array_like [1/m]
        Spin creepage.
    mu : array_like [-]
        Coefficient of friction, >= 0.
    G : float or array_like [Pa]
        Shear modulus, > 0.
    nu : float or array_like [-]
        Poisson's ratio, 0 .. 0.5.
    nx, ny : int
        Cells per strip and number of strips (default 25 x 25).
    distribution : bool
        Also return the per-cell fields (:class:`FastsimResult`).
    tol : float
        Iteration tolerance relative to each strip's largest traction.
    max_sweeps : int
        Largest number of (extragradient) iterations; the default is far above
        the 40-70 used on CONTACT's example and on random patches.
    spin_correction : bool
        Scale the spin terms by ``kappa23``, ``kappa33`` (linear theory exact
        for spin, module docstring); False gives plain strip theory for spin.

    Returns
    -------
    FastripResult
        Forces on the wheel [N], moment [N m]; fields as FASTSIM's, and the
        iterations used (``iterations``).

    Raises
    ------
    ContactError
        Non-finite or negative inputs as :func:`simcore.contact.fastsim.fastsim`,
        nx, ny < 1, tol <= 0 or max_sweeps < 1.
    """
    nx, ny = _check_grid(nx, ny)
    if not (np.isfinite(tol) and tol > 0):
        raise ContactError("FaStrip tol must be positive and finite")
    if int(max_sweeps) != max_sweeps or max_sweeps < 1:
        raise ContactError("FaStrip max_sweeps must be an integer >= 1")
    v = _as_patches(a=a, b=b, N=N, xi=xi, eta=eta, phi=phi, mu=mu, G=G, nu=nu)
    _check_physics(v)
    P = v["a"].size
    active = (v["a"] > 0) & (v["b"] > 0) & (v["N"] > 0)
    a_ = np.where(active, v["a"], 1.0)
    b_ = np.where(active, v["b"], 1.0)
    N_ = np.where(active, v["N"], 0.0)
    nu_in = np.asarray(nu, dtype=float)
    nu_ = float(nu_in) if nu_in.ndim == 0 else v["nu"]
    lam_x, lam_y, k23, k33 = strip_parameters(a_, b_, v["G"], nu_)
    if not spin_correction:
        k23 = np.ones_like(k23)
        k33 = np.ones_like(k33)

    eta_t = -1.0 + (2.0 * np.arange(ny) + 1.0) / ny  # y_j / b
    xi_t = 1.0 - (2.0 * np.arange(nx) + 1.0) / nx  # x_i / a_j, leading edge first
    strip = np.sqrt(1.0 - eta_t ** 2)
    cell = np.sqrt(1.0 - xi_t ** 2)
    shape_sum = float(np.sum(strip * strip) * np.sum(cell))

    aj = a_[:, None] * strip  # (P, ny)
    y = b_[:, None] * eta_t  # (P, ny)
    dy = (2.0 / ny) * b_
    h = (2.0 / nx) * aj
    x = aj[:, :, None] * xi_t  # (P, ny, nx)
    p0n = N_ * (nx * ny) / (4.0 * a_ * b_ * shape_sum)
    p = (p0n[:, None] * strip)[:, :, None] * cell  # (P, ny, nx)
    bound = v["mu"][:, None, None] * p

    wx = np.broadcast_to((v["xi"][:, None] - k33[:, None] * v["phi"][:, None] * y)[:, :, None],
                         p.shape)
    # the backward difference of u is centred half a cell upstream of x_i; the
    # rigid slip is taken there too (as FASTSIM's mean x over the step)
    x_mid = x + 0.5 * h[:, :, None]
    wy = v["eta"][:, None, None] + (k23 * v["phi"])[:, None, None] * x_mid

    # flatten strips: M = P * ny rows of nx cells
    M = P * ny
    wx = np.ascontiguousarray(wx).reshape(M, nx)
    wy = np.ascontiguousarray(wy).reshape(M, nx)
    g = bound.reshape(M, nx)
    lx = np.repeat(lam_x, ny)
    ly = np.repeat(lam_y, ny)
    B = _strip_matrix(nx)
    tx = np.empty((M, nx))
    ty = np.empty((M, nx))
    iterations = 0
    for s in range(0, M, _CHUNK_ROWS):
        e = min(M, s + _CHUNK_ROWS)
        tx[s:e], ty[s:e], used = _solve_strips(B, wx[s:e], wy[s:e], g[s:e], lx[s:e],
                                               ly[s:e], tol, int(max_sweeps))
        iterations = max(iterations, used)
    tx3 = tx.reshape(P, ny, nx)
    ty3 = ty.reshape(P, ny, nx)
    dA = (h * dy[:, None])[:, :, None]
    Fx = np.sum(tx3 * dA, axis=(1, 2))
    Fy = np.sum(ty3 * dA, axis=(1, 2))
    Mz = np.sum((x * ty3 - y[:, :, None] * tx3) * dA, axis=(1, 2))
    zero = ~active
    Fx[zero] = 0.0
    Fy[zero] = 0.0
    Mz[zero] = 0.0
    if not distribution:
        return FastripResult(Fx=Fx, Fy=Fy, Mz=Mz, iterations=iterations)
    sx = (wx + lx[:, None] * (tx @ B.T)).reshape(P, ny, nx)
    sy = (wy + ly[:, None] * (ty @ B.T)).reshape(P, ny, nx)
    slip = (tx3 ** 2 + ty3 ** 2) >= (bound ** 2) * (1 - 1e-9)
    slip &= bound > 0
    sx = np.where(slip, sx, 0.0)
    sy = np.where(slip, sy, 0.0)
    keep = active.astype(float)
    k3 = keep[:, None, None]
    return FastripResult(Fx=Fx, Fy=Fy, Mz=Mz, x=x * k3, y=y * keep[:, None],
                         dx=h * keep[:, None], dy=dy * keep, p=p * k3, px=tx3 * k3,
                         py=ty3 * k3, sx=sx * k3, sy=sy * k3, slip=slip & active[:, None, None],
                         iterations=iterations)
