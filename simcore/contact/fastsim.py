"""FASTSIM: Kalker's simplified theory of rolling contact, vectorised over patches.

Theory: Kalker (1982), "A fast algorithm for the simplified theory of rolling
contact", Vehicle System Dynamics 11; Kalker (1990), *Three-dimensional
elastic bodies in rolling contact*, ch. 3.  Conventions (frame, creepages,
forces on the wheel) are those of :mod:`simcore.contact.kalker`.

Flexibilities
-------------
The surface displacement difference is ``u = L tau`` (tau the traction on the
wheel [Pa]).  Kalker's three flexibilities (also CONTACT's ``simpflex``)::

    L1 = 8 a / (3 C11 G),   L2 = 8 a / (3 C22 G),   L3 = pi a sqrt(a/b) / (4 C23 G)

make Fx(xi), Fy(eta) and Fy(phi) equal Kalker's linear theory in full
adhesion.  Kept fixed at all creepages they make the traction of a sliding
patch follow ``(xi / L1, eta / L2)`` instead of the slip direction ``(xi,
eta)``: Coulomb's law is violated by several degrees in direction.
Two choices (option ``flexibility``):

``"blended"`` (default)
    Vollebregt & Voltr (2023), "Improved accuracy for FASTSIM using one or
    three flexibility values", Vehicle System Dynamics 61(1) 309-317, as used
    by CONTACT (Vollebregt, user guide, "Flexibilities of the simplified
    theory", M = 3).  A single combined flexibility::

        L_c = (xi^2 + eta^2 + (phi f)^2) / (xi^2 / L1 + eta^2 / L2 + (phi f)^2 / L3),
        f = 3 pi a / 32

    is blended in as the creepage grows relative to its saturation scale::

        xi_c = mu N / (c^2 G C11),  eta_c = mu N / (c^2 G C22),  phi_c = mu N / (c^3 G C23)
        r = sqrt((xi^2 + eta^2 + phi^2) / (xi_c^2 + eta_c^2 + phi_c^2)),  w = min(1, r / 3)
        L_k <- (1 - w) L_k + w L_c,  k = 1, 2, 3

    with ``c = sqrt(a b)``.  The sums in ``r`` mix the dimensionless
    creepages with the spin; as in the paper's implementation (CONTACT works
    in mm) ``phi`` and ``phi_c`` enter ``r`` in 1/mm.  Small creepages keep
    Kalker's three values (linear theory exact); from ``r >= 3`` (full
    sliding) one flexibility is used and the traction of every sliding cell
    lies along its rigid slip.  Checked against CONTACT's FASTSIM example
    (examples/fastsim.inp / fastsim.ref_out: a = 8 mm, b = 4 mm, FN = 82 kN,
    eta = -6.25e-4, phi = 6.25e-4 /mm, mu = 0.3): the blended flexibilities
    reproduce the printed FLX1..3 = 4.914e-5, 5.122e-5, 4.095e-5 mm^3/N.
``"kalker"``
    Kalker's fixed L1, L2, L3 (Kalker 1982): for reproducing results of codes
    and published studies that use the original FASTSIM, e.g. the
    GENSYS/KTH wear model of Jendel (2002) behind the UIC60-1:15 seed study.

Pressure and grid
-----------------
* Hertz patches (:func:`fastsim`): the ellipse ``p = p0 sqrt(1 - (x/a)**2 -
  (y/b)**2)`` sampled at cell centres and scaled so that the cell sum equals
  N exactly (Kalker's original FASTSIM uses a parabolic pressure; the
  elliptic one is the one CONTACT advises and the one the wear laws need).
  ``ny`` strips of width ``dy = 2 b / ny``; strip j at y_j has half-length
  ``a_j = a sqrt(1 - (y_j/b)**2)``.
* Non-Hertzian patches (:func:`fastsim_strips`): any strips ``(y_j, dy,
  a_j)`` with the strip pressure ``p_j(x) = q_j sqrt(1 - (x/a_j)**2)`` (the
  Kik-Piotrowski form, :mod:`simcore.contact.non_hertz`), flexibilities from
  an equivalent ellipse ``(a_eq, b_eq)``.
* Every strip has ``nx`` cells of length ``dx_j = 2 a_j / nx``, cell i centred
  at ``x = a_j (1 - (2 i + 1) / nx)`` (i = 0 at the leading edge ``x = +a_j``
  where material enters the patch unstressed).  Coulomb bound ``|tau| <= mu p``.
* March from the leading edge toward the trailing edge (one step per cell,
  vectorised over patches and strips): the adhesion increment is the exact
  integral of the rigid slip over the step (half a cell to the first centre,
  one cell after that)::

      tau_x,trial = tau_x,prev - (xi / L1 - phi y / L3) * step
      tau_y,trial = tau_y,prev - (eta / L2 + phi x_mean / L3) * step

  (x_mean the mean x over the step, which makes full adhesion exact at the
  cell centres) then ``tau = tau_trial * min(1, mu p / |tau_trial|)``.
* Spin moment: with Kalker's flexibilities, full adhesion gives
  ``Mz(phi) / Mz_lin(phi) = 32 C23 b**1.5 / (15 pi C33 a**1.5)`` and
  ``Mz(eta) / Mz_lin(eta) = (3 pi / 32) sqrt(a/b) C22 / C23`` (0.84 and 0.74
  for a circle at nu = 0.25; derived from the FASTSIM tractions and checked in
  the tests).  This, not the grid, is why FASTSIM's spin moment stays below
  the exact one in partial slip: on CONTACT's FASTSIM example (a = 8 mm,
  b = 4 mm, eta = -6.25e-4, phi = 0.625 /m, mu = 0.3, FN = 82 kN) the moment is
  -4.440e4 N mm on 25 x 25 cells and -4.451e4 on 200 x 200 (converged, 7.7 %
  below CONTACT's exact -4.821e4; CONTACT's own FASTSIM: -4.529e4 on 200 x 200).
  A single L3 cannot match both C23 (Fy from spin) and C33 (Mz from spin).
  Scaling FASTSIM's adhesion-zone moment to Kalker's linear theory (exact at
  full adhesion and full sliding) is not determined by the theory in partial
  slip: scaling the strips' leading adhesion zones gives +4.0 %, all adhering
  cells +1.2 %, the elastic increments of every adhesion run +12 % (25 x 25);
  a separate moment run with L2, L3 fitted to Kalker's moment gives +14.5 %;
  and the first variant moves the Manchester A-2.2 moments of one wheel toward
  CONTACT's and of the other away; none is used (docs/contact-case.md).
* Local slip (sliding velocity / V) of the wheel relative to the rail in a
  sliding cell: ``s = L_s (tau - tau_trial) / step``, anti-parallel to tau;
  zero in adhesion.  ``L_s = (|xi| L1 + |eta| L2 + c |phi| L3) / (|xi| + |eta|
  + c |phi|)`` (with the blended L_k; a single weighted flexibility keeps the
  slip direction Coulomb-consistent; exact for pure xi or pure eta and in
  full sliding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from simcore.contact.kalker import kalker_coefficients
from simcore.errors import ContactError

_TINY_TRACTION = 1e-30  # [Pa], keeps mu p / |tau| finite when both are zero
_CHUNK = 4096  # patches per vectorised block

#: Flexibility choices of :func:`fastsim` (module docstring).
FLEXIBILITY_METHODS = ("blended", "kalker")
#: Blending weight reaches 1 at this ratio of creepage to its saturation scale
#: (Vollebregt & Voltr 2023).
BLEND_FULL_RATIO = 3.0
#: Length unit of the spin creepage in the blending ratio [m] (1 mm, the unit
#: of Vollebregt & Voltr's implementation in CONTACT).
BLEND_SPIN_LENGTH = 1e-3


@dataclass(frozen=True)
class FastsimResult:
    """Result of :func:`fastsim` or :func:`fastsim_strips` for P patches.

    Attributes
    ----------
    Fx, Fy : numpy.ndarray, shape (P,) [N]
        Creep forces on the wheel (contact frame of :mod:`simcore.contact.kalker`).
    Mz : numpy.ndarray, shape (P,) [N m]
        Spin moment on the wheel about the contact normal.
    x : numpy.ndarray, shape (P, ny, nx) [m] or None
        Cell-centre longitudinal coordinate; leading edge at ``x = +a_j``.
    y : numpy.ndarray, shape (P, ny) [m] or None
        Strip-centre lateral coordinate.
    dx : numpy.ndarray, shape (P, ny) [m] or None
        Cell length in each strip, ``2 a_j / nx``.
    dy : numpy.ndarray, shape (P,) [m] or None
        Strip width.
    p : numpy.ndarray, shape (P, ny, nx) [Pa] or None
        Normal pressure.
    px, py : numpy.ndarray, shape (P, ny, nx) [Pa] or None
        Tangential tractions on the wheel.
    sx, sy : numpy.ndarray, shape (P, ny, nx) [-] or None
        Local slip of the wheel relative to the rail, sliding velocity / V;
        zero in adhesion cells.  Sliding velocity [m/s] = V * hypot(sx, sy).
    slip : numpy.ndarray of bool, shape (P, ny, nx) or None
        True where the cell slides.

    The distribution fields are None unless ``distribution=True``.  Patches
    with a, b or N equal to zero have zero forces, zero geometry and no slip.
    """

    Fx: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    dx: np.ndarray | None = None
    dy: np.ndarray | None = None
    p: np.ndarray | None = None
    px: np.ndarray | None = None
    py: np.ndarray | None = None
    sx: np.ndarray | None = None
    sy: np.ndarray | None = None
    slip: np.ndarray | None = None


def _as_patches(**arrays):
    """Broadcast the named inputs together and flatten them to (P,)."""
    values = {k: np.asarray(v, dtype=float) for k, v in arrays.items()}
    for k, v in values.items():
        if not np.all(np.isfinite(v)):
            raise ContactError(f"FASTSIM input {k} must be finite (got NaN or inf)")
    shape = np.broadcast_shapes(*(v.shape for v in values.values()))
    return {k: np.broadcast_to(v, shape).ravel() for k, v in values.items()}


def _check_method(flexibility):
    if flexibility not in FLEXIBILITY_METHODS:
        raise ContactError(f"unknown FASTSIM flexibility {flexibility!r}; valid: "
                           f"{', '.join(FLEXIBILITY_METHODS)}")


def flexibilities(a, b, N, xi, eta, phi, mu, G, nu, flexibility="blended"):
    """FASTSIM flexibilities L1, L2, L3 [m^3/N] of elliptic patches.

    Parameters
    ----------
    a, b : array_like [m]
        Semi-axes along x (rolling) and y (lateral), > 0.
    N : array_like [N]
        Normal force, >= 0.
    xi, eta : array_like [-]
        Longitudinal and lateral creepage.
    phi : array_like [1/m]
        Spin creepage.
    mu : array_like [-]
        Coefficient of friction.
    G : float or array_like [Pa]
        Shear modulus.
    nu : float or array_like [-]
        Poisson's ratio.
    flexibility : {"blended", "kalker"}
        Vollebregt & Voltr (2023) blending, or Kalker's fixed three values
        (module docstring).

    Returns
    -------
    L1, L2, L3 : numpy.ndarray [m^3/N]
        Broadcast shape of the inputs.
    """
    _check_method(flexibility)
    a, b, N, xi, eta, phi, mu, G = (np.asarray(v, dtype=float)
                                    for v in (a, b, N, xi, eta, phi, mu, G))
    C11, C22, C23, _C33 = kalker_coefficients(a, b, nu)
    L1 = 8.0 * a / (3.0 * C11 * G)
    L2 = 8.0 * a / (3.0 * C22 * G)
    L3 = np.pi * a * np.sqrt(a / b) / (4.0 * C23 * G)
    if flexibility == "kalker":
        return L1, L2, L3
    fs = phi * (3.0 * np.pi * a / 32.0)
    num = xi * xi + eta * eta + fs * fs
    den = xi * xi / L1 + eta * eta / L2 + fs * fs / L3
    with np.errstate(divide="ignore", invalid="ignore"):
        Lc = np.where(den > 0, num / np.where(den > 0, den, 1.0), L1)
    c2 = a * b
    mN = mu * N
    ch_xi = mN / (c2 * G * C11)
    ch_eta = mN / (c2 * G * C22)
    ch_phi = mN / (c2 * np.sqrt(c2) * G * C23) * BLEND_SPIN_LENGTH
    ph = phi * BLEND_SPIN_LENGTH
    ch2 = ch_xi * ch_xi + ch_eta * ch_eta + ch_phi * ch_phi
    cr2 = xi * xi + eta * eta + ph * ph
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(ch2 > 0, np.sqrt(cr2 / np.where(ch2 > 0, ch2, 1.0)), np.inf)
    w = np.where(cr2 > 0, np.clip(ratio / BLEND_FULL_RATIO, 0.0, 1.0), 0.0)
    return tuple((1.0 - w) * L + w * Lc for L in (L1, L2, L3))


def _grid_template(nx: int, ny: int):
    """Dimensionless strip and cell positions of the grid."""
    eta = -1.0 + (2.0 * np.arange(ny) + 1.0) / ny  # y_j / b
    xi = 1.0 - (2.0 * np.arange(nx) + 1.0) / nx  # x_i / a_j, leading edge first
    strip = np.sqrt(1.0 - eta * eta)  # a_j / a
    cell = np.sqrt(1.0 - xi * xi)  # pressure shape along a strip
    step = np.ones(nx)  # step length / dx
    step[0] = 0.5
    x_mean = xi + 1.0 / nx  # mean x / a_j over the step ending at cell i
    x_mean[0] = 1.0 - 0.5 / nx
    return eta, xi, strip, cell, step, x_mean


def _check_grid(nx, ny):
    if int(nx) != nx or int(ny) != ny or nx < 1 or ny < 1:
        raise ContactError("FASTSIM grid sizes nx, ny must be integers >= 1")
    return int(nx), int(ny)


def _check_physics(v):
    for k in ("a", "b", "N", "mu"):
        if np.any(v[k] < 0):
            raise ContactError(f"FASTSIM input {k} must be >= 0")
    if np.any(v["G"] <= 0):
        raise ContactError("shear modulus G must be positive")


def _new_fields(P, ny, nx):
    return {
        "x": np.empty((P, ny, nx)),
        "y": np.empty((P, ny)),
        "dx": np.empty((P, ny)),
        "dy": np.empty(P),
        "p": np.empty((P, ny, nx)),
        "px": np.empty((P, ny, nx)),
        "py": np.empty((P, ny, nx)),
        "sx": np.empty((P, ny, nx)),
        "sy": np.empty((P, ny, nx)),
        "slip": np.empty((P, ny, nx), dtype=bool),
    }


def fastsim(a, b, N, xi, eta, phi, mu, G, nu, nx=10, ny=10, distribution=False,
            flexibility="blended"):
    """Creep forces by Kalker's FASTSIM on an nx x ny grid per Hertz patch.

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
        Cells per strip and number of strips (default 10 x 10).
    distribution : bool
        Also return the per-cell fields (see :class:`FastsimResult`).
    flexibility : {"blended", "kalker"}
        Choice of flexibilities (module docstring); default the blending of
        Vollebregt & Voltr (2023).

    Returns
    -------
    FastsimResult
        All inputs are broadcast together and flattened to P patches.

    Raises
    ------
    ContactError
        Non-finite inputs, negative a, b, N or mu, G <= 0, nu outside
        [0, 0.5], nx, ny < 1, or an unknown flexibility.
    """
    nx, ny = _check_grid(nx, ny)
    _check_method(flexibility)
    v = _as_patches(a=a, b=b, N=N, xi=xi, eta=eta, phi=phi, mu=mu, G=G, nu=nu)
    _check_physics(v)
    nu_in = np.asarray(nu, dtype=float)
    scalar_nu = float(nu_in) if nu_in.ndim == 0 else None
    P = v["a"].size
    template = _grid_template(nx, ny)
    eta_t, _xi_t, strip, cell, _step, _x_mean = template
    shape_sum = float(np.sum(strip * strip) * np.sum(cell))
    Fx, Fy, Mz = np.empty(P), np.empty(P), np.empty(P)
    fields = _new_fields(P, ny, nx) if distribution else None
    # Chunks keep the (chunk, ny) temporaries in cache; numpy is vectorised
    # inside each chunk (the loop is over chunks, never over single patches).
    for s in range(0, P, _CHUNK):
        e = min(P, s + _CHUNK)
        c = {k: val[s:e] for k, val in v.items()}
        active = (c["a"] > 0) & (c["b"] > 0) & (c["N"] > 0)
        a_ = np.where(active, c["a"], 1.0)  # safe dummy geometry for inactive patches
        b_ = np.where(active, c["b"], 1.0)
        N_ = np.where(active, c["N"], 0.0)
        nu_ = scalar_nu if scalar_nu is not None else c["nu"]
        L = flexibilities(a_, b_, N_, c["xi"], c["eta"], c["phi"], c["mu"], c["G"], nu_,
                          flexibility)
        aj = a_[:, None] * strip  # (C, ny) strip half-lengths
        y = b_[:, None] * eta_t  # (C, ny)
        dy = (2.0 / ny) * b_  # (C,)
        p0n = N_ * (nx * ny) / (4.0 * a_ * b_ * shape_sum)  # pressure scale, sum p dA = N
        amp = p0n[:, None] * strip  # strip pressure amplitude [Pa]
        out = None if fields is None else {k: val[s:e] for k, val in fields.items()}
        Fx[s:e], Fy[s:e], Mz[s:e] = _march(c, L, np.sqrt(a_ * b_), aj, y, dy, amp, active,
                                           nx, template, out)
    if fields is None:
        return FastsimResult(Fx=Fx, Fy=Fy, Mz=Mz)
    return FastsimResult(Fx=Fx, Fy=Fy, Mz=Mz, **fields)


def fastsim_strips(y, dy, half_length, amplitude, a_eq, b_eq, xi, eta, phi, mu, G, nu,
                   nx=10, distribution=False, flexibility="blended", x_centre=None):
    """FASTSIM on the strips of non-Hertzian patches.

    Each patch is a set of ``ny`` strips (lateral position ``y_j``, common
    width ``dy``) of half-lengths ``a_j`` centred at ``x = 0``, with the strip
    pressure ``p_j(x) = q_j sqrt(1 - (x / a_j)**2)`` (Kik & Piotrowski 2008).
    The flexibilities come from the equivalent ellipse ``(a_eq, b_eq)`` with
    the patch's normal force (Vollebregt, CONTACT user guide: non-Hertzian
    patches use an equivalent ellipse).

    Parameters
    ----------
    y : array_like, shape (P, ny) [m]
        Strip centres, lateral coordinate from the patch's reference point
        (the origin of the spin rotation).
    dy : array_like, shape (P,) [m]
        Strip width.
    half_length : array_like, shape (P, ny) [m]
        Strip half-lengths ``a_j >= 0`` (0: no contact in that strip).
    amplitude : array_like, shape (P, ny) [Pa]
        Strip pressure amplitude ``q_j`` (the pressure on the strip's centre line).
    a_eq, b_eq : array_like, shape (P,) [m]
        Equivalent ellipse for the flexibilities.
    xi, eta, phi, mu, G, nu : array_like, shape (P,) or scalars
        As :func:`fastsim`.
    nx : int
        Cells per strip.
    distribution : bool
        Also return the per-cell fields; the pressure is the cell-centre value
        (the normal force of the cells is then the discrete sum, within the
        grid error of the patch's N).
    flexibility : {"blended", "kalker"}
    x_centre : array_like, shape (P, ny) [m], optional
        Longitudinal position of each strip's centre from the reference point
        (the contact locus of a yawed wheel moves along the patch); default 0.

    Returns
    -------
    FastsimResult
        ``x`` of the distribution includes ``x_centre``.
    """
    nx, _ = _check_grid(nx, 1)
    _check_method(flexibility)
    y = np.atleast_2d(np.asarray(y, float))
    aj = np.atleast_2d(np.asarray(half_length, float))
    q = np.atleast_2d(np.asarray(amplitude, float))
    P, ny = aj.shape
    xc = np.zeros_like(aj) if x_centre is None else np.atleast_2d(np.asarray(x_centre, float))
    if y.shape != aj.shape or q.shape != aj.shape or xc.shape != aj.shape:
        raise ContactError("FASTSIM strips: y, half_length and amplitude must have one shape")
    for name, arr in (("y", y), ("half_length", aj), ("amplitude", q), ("x_centre", xc)):
        if not np.all(np.isfinite(arr)):
            raise ContactError(f"FASTSIM strips input {name} must be finite")
    if np.any(aj < 0) or np.any(q < 0):
        raise ContactError("FASTSIM strips: half_length and amplitude must be >= 0")
    dy = np.broadcast_to(np.asarray(dy, float), (P,))
    # area of each strip's pressure: (pi/2) q a_j dy; the FASTSIM cells are
    # scaled so that their sum reproduces it exactly
    N = np.sum(0.5 * np.pi * q * aj, axis=1) * dy
    v = _as_patches(a=np.broadcast_to(a_eq, (P,)), b=np.broadcast_to(b_eq, (P,)), N=N,
                    xi=np.broadcast_to(xi, (P,)), eta=np.broadcast_to(eta, (P,)),
                    phi=np.broadcast_to(phi, (P,)), mu=np.broadcast_to(mu, (P,)),
                    G=np.broadcast_to(G, (P,)), nu=np.broadcast_to(nu, (P,)))
    _check_physics(v)
    template = _grid_template(nx, 1)
    cell = template[3]
    active = (v["a"] > 0) & (v["b"] > 0) & (v["N"] > 0) & (dy > 0)
    a_ = np.where(active, v["a"], 1.0)
    b_ = np.where(active, v["b"], 1.0)
    L = flexibilities(a_, b_, np.where(active, v["N"], 0.0), v["xi"], v["eta"], v["phi"],
                      v["mu"], v["G"], v["nu"], flexibility)
    amp = q * (0.5 * np.pi * nx / (2.0 * float(np.sum(cell))))
    fields = _new_fields(P, ny, nx) if distribution else None
    Fx, Fy, Mz = _march(v, L, np.sqrt(a_ * b_), aj, y, dy, amp, active, nx, template, fields,
                        xc=xc)
    if fields is None:
        return FastsimResult(Fx=Fx, Fy=Fy, Mz=Mz)
    return FastsimResult(Fx=Fx, Fy=Fy, Mz=Mz, **fields)


def _march(v, L, c, aj, y, dy, amp, active, nx, template, out, xc=None):
    """FASTSIM for a block of patches on given strips; fills ``out`` if given.

    ``aj``, ``y``, ``amp``: (C, ny) strip half-lengths, centres and pressure
    amplitudes (cell i of strip j has pressure ``amp_j * cell_i``); ``dy``
    (C,) strip widths; ``L`` the flexibilities (C,) each; ``c`` the
    flexibility-weighting length of the local slip; ``xc`` (C, ny) optional
    strip-centre x offsets (the spin's rigid slip ``phi x`` grows with them).
    """
    L1, L2, L3 = L
    _eta_t, xi_t, _strip, cell, step, x_mean = template
    dxj = (2.0 / nx) * aj
    distribution = out is not None
    if distribution:
        w_sum = np.abs(v["xi"]) + np.abs(v["eta"]) + c * np.abs(v["phi"])
        Ls = np.where(
            w_sum > 0,
            (np.abs(v["xi"]) * L1 + np.abs(v["eta"]) * L2 + c * np.abs(v["phi"]) * L3)
            / np.where(w_sum > 0, w_sum, 1.0),
            L1,
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            Ls_dx = np.where(dxj > 0, Ls[:, None] / np.where(dxj > 0, dxj, 1.0), 0.0)
        px, py, sx, sy, slip = (out[k] for k in ("px", "py", "sx", "sy", "slip"))
    else:
        Ls_dx = np.empty((0, 0))
        px = py = sx = sy = np.empty((0, 0, 0))
        slip = np.empty((0, 0, 0), dtype=bool)
    n = aj.shape[0]
    Fx, Fy, Mz = np.empty(n), np.empty(n), np.empty(n)
    per_patch = [np.ascontiguousarray(np.broadcast_to(v[k], (n,)))
                 for k in ("xi", "eta", "phi", "mu")]
    _march_kernel(*per_patch, *(np.ascontiguousarray(w) for w in L),
                  np.ascontiguousarray(aj), np.ascontiguousarray(y),
                  np.ascontiguousarray(np.broadcast_to(dy, (n,))), np.ascontiguousarray(amp),
                  np.empty((0, 0)) if xc is None else np.ascontiguousarray(xc), xc is not None,
                  np.ascontiguousarray(active), cell, step, x_mean, xi_t, Ls_dx, distribution,
                  Fx, Fy, Mz, px, py, sx, sy, slip)
    if distribution:
        keep = active.astype(float)
        out["x"][...] = (aj * keep[:, None])[:, :, None] * xi_t
        if xc is not None:
            out["x"][...] += (xc * keep[:, None])[:, :, None]
        out["y"][...] = y * keep[:, None]
        out["dx"][...] = dxj * keep[:, None]
        out["dy"][...] = dy * keep
        out["p"][...] = (amp * keep[:, None])[:, :, None] * cell
        mask3 = keep[:, None, None]
        for name in ("px", "py", "sx", "sy"):
            out[name] *= mask3
        out["slip"] &= active[:, None, None]
    return Fx, Fy, Mz


@njit(cache=True)
def _pairwise_sum(a):
    """Sum of ``a`` (1-D) in the order of numpy's pairwise summation, so that a
    kernel's strip sums equal the ``np.sum(..., axis=1)`` they replaced."""
    n = a.size
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    if n <= 128:
        r0, r1, r2, r3 = a[0], a[1], a[2], a[3]
        r4, r5, r6, r7 = a[4], a[5], a[6], a[7]
        i = 8
        while i < n - (n % 8):
            r0 += a[i]
            r1 += a[i + 1]
            r2 += a[i + 2]
            r3 += a[i + 3]
            r4 += a[i + 4]
            r5 += a[i + 5]
            r6 += a[i + 6]
            r7 += a[i + 7]
            i += 8
        res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
        while i < n:
            res += a[i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise_sum(a[:n2]) + _pairwise_sum(a[n2:])


@njit(cache=True)
def _march_kernel(xi, eta, phi, mu, L1, L2, L3, aj, y, dy, amp, xc, has_xc, active, cell, step,
                  x_mean, xi_t, Ls_dx, distribution, Fx, Fy, Mz, px, py, sx, sy, slip):
    """The march of :func:`_march` for every patch: forces ``Fx``, ``Fy``,
    ``Mz`` (C,) and, with ``distribution``, the cell fields (C, ny, nx) of the
    tractions, slips and slip flags (not yet masked by the patch's activity).

    The same operations in the same order as the array form it replaced (one
    numpy operation per cell over all strips, memory bound; its sums over the
    strips in numpy's pairwise order), so the results are unchanged (tested
    against the array form in tests/contact/test_fastsim.py).
    """
    n, ny = aj.shape
    nx = cell.size
    inv = 2.0 / nx
    # the strips of a patch advance together, cell by cell: their chains of
    # square root and division are independent, so the CPU overlaps them
    # (strip by strip, the march was bound by that chain's latency)
    tx = np.empty(ny)
    ty = np.empty(ny)
    kx = np.empty(ny)
    ky0 = np.empty(ny)
    ky1 = np.empty(ny)
    bound = np.empty(ny)
    sum_tx = np.empty(ny)
    sum_ty = np.empty(ny)
    sum_xty = np.empty(ny)  # sum of (x / a_j) * ty
    row = np.empty(ny)
    for p in range(n):
        xi_p, eta_p, phi_p = xi[p], eta[p], phi[p]
        for j in range(ny):
            dxj = inv * aj[p, j]
            bound[j] = mu[p] * amp[p, j]
            kx[j] = (xi_p / L1[p] - phi_p * y[p, j] / L3[p]) * dxj  # rigid increment, x
            k0 = (eta_p / L2[p]) * dxj
            if has_xc:
                k0 = k0 + (phi_p * xc[p, j] / L3[p]) * dxj
            ky0[j] = k0
            ky1[j] = (phi_p / L3[p]) * aj[p, j] * dxj
            tx[j] = 0.0
            ty[j] = 0.0
            sum_tx[j] = 0.0
            sum_ty[j] = 0.0
            sum_xty[j] = 0.0
        for i in range(nx):
            st = step[i]
            xm = x_mean[i]
            ce = cell[i]
            xt = xi_t[i]
            for j in range(ny):
                if i == 0:
                    txj = tx[j] - st * kx[j]
                    tmp = (xm * ky1[j] + ky0[j]) * st
                else:  # step 1: no multiplication by the step
                    txj = tx[j] - kx[j]
                    tmp = xm * ky1[j] + ky0[j]
                tyj = ty[j] - tmp
                mag = np.sqrt(txj * txj + tyj * tyj) + _TINY_TRACTION
                scale = min(bound[j] * ce / mag, 1.0)
                if distribution:
                    # slip = L_s (tau - tau_trial) / step, with tau = scale * tau_trial
                    factor = (scale - 1.0) * Ls_dx[p, j] / st
                    sx[p, j, i] = factor * txj
                    sy[p, j, i] = factor * tyj
                    slip[p, j, i] = scale < 1.0
                txj *= scale
                tyj *= scale
                tx[j] = txj
                ty[j] = tyj
                sum_tx[j] += txj
                sum_ty[j] += tyj
                sum_xty[j] += xt * tyj
                if distribution:
                    px[p, j, i] = txj
                    py[p, j, i] = tyj
        if not active[p]:
            Fx[p] = 0.0
            Fy[p] = 0.0
            Mz[p] = 0.0
            continue
        dyp = dy[p]
        for j in range(ny):
            row[j] = sum_tx[j] * (inv * aj[p, j] * dyp)
        Fx[p] = _pairwise_sum(row)
        for j in range(ny):
            row[j] = sum_ty[j] * (inv * aj[p, j] * dyp)
        Fy[p] = _pairwise_sum(row)
        for j in range(ny):
            row[j] = (aj[p, j] * sum_xty[j] - y[p, j] * sum_tx[j]) * (inv * aj[p, j] * dyp)
        mz = _pairwise_sum(row)
        if has_xc:
            for j in range(ny):
                row[j] = xc[p, j] * sum_ty[j] * (inv * aj[p, j] * dyp)
            mz += _pairwise_sum(row)
        Mz[p] = mz
