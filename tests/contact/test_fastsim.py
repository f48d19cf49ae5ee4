"""Tests of simcore.contact.fastsim (Kalker's FASTSIM)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simcore.contact.fastsim import FastsimResult, fastsim, fastsim_strips, flexibilities
from simcore.contact.kalker import kalker_coefficients, linear_creep_forces
from simcore.errors import ContactError

G, NU, N, MU = 8.0e10, 0.28, 5.0e4, 0.3
SHAPES = [(3e-3, 9e-3), (5e-3, 5e-3), (8e-3, 2.5e-3)]


def _fastsim_ratios(a, b):
    """Full-adhesion FASTSIM / linear-theory spin moment ratios (continuum).

    Integrating the FASTSIM tractions tau = -(rigid slip / L) (a_j - x) over
    the ellipse with L1, L2, L3 of the module docstring:
    Mz(phi) ratio = 32 C23 b^1.5 / (15 pi C33 a^1.5),
    Mz(eta) ratio = (3 pi / 32) sqrt(a/b) C22 / C23.
    """
    _C11, C22, C23, C33 = kalker_coefficients(a, b, NU)
    r_phi = 32 * C23 * b**1.5 / (15 * np.pi * C33 * a**1.5)
    r_eta = 3 * np.pi / 32 * np.sqrt(a / b) * C22 / C23
    return r_phi, r_eta


@pytest.mark.parametrize("a, b", SHAPES)
@pytest.mark.parametrize("n, tol_force, tol_moment", [(10, 0.01, 0.03), (40, 0.002, 0.002)])
def test_small_creepage_matches_linear_theory(a, b, n, tol_force, tol_moment):
    # Tolerances: 10 x 10 grid discretisation measured 0.5 % (forces), 0.85 %
    # (Mz from eta) and 2.5 % (Mz from phi); it falls as 1/n^2.
    r_phi, r_eta = _fastsim_ratios(a, b)
    xi = eta = 1e-7
    phi = 1e-5
    res = fastsim(a, b, N, xi, 0.0, 0.0, MU, G, NU, nx=n, ny=n)
    lin = linear_creep_forces(a, b, xi, 0.0, 0.0, G, NU)
    assert res.Fx[0] == pytest.approx(lin[0], rel=tol_force)
    assert abs(res.Fy[0]) < 1e-9 * abs(lin[0]) and abs(res.Mz[0]) < 1e-9 * abs(lin[0]) * a
    res = fastsim(a, b, N, 0.0, eta, 0.0, MU, G, NU, nx=n, ny=n)
    lin = linear_creep_forces(a, b, 0.0, eta, 0.0, G, NU)
    assert res.Fy[0] == pytest.approx(lin[1], rel=tol_force)
    assert res.Mz[0] == pytest.approx(lin[2] * r_eta, rel=tol_moment)
    res = fastsim(a, b, N, 0.0, 0.0, phi, MU, G, NU, nx=n, ny=n)
    lin = linear_creep_forces(a, b, 0.0, 0.0, phi, G, NU)
    assert res.Fy[0] == pytest.approx(lin[1], rel=tol_force)
    assert res.Mz[0] == pytest.approx(lin[2] * r_phi, rel=tol_moment)


@pytest.mark.parametrize("a, b", SHAPES)
@pytest.mark.parametrize("creep", [(0.1, 0.0), (0.0, 0.1), (0.07, -0.07), (-0.1, 0.0)])
def test_saturates_at_mu_n(a, b, creep):
    res = fastsim(a, b, N, creep[0], creep[1], 0.0, MU, G, NU)
    assert np.hypot(res.Fx[0], res.Fy[0]) == pytest.approx(MU * N, rel=0.01)
    # the force opposes the creepage
    assert res.Fx[0] * creep[0] <= 0 and res.Fy[0] * creep[1] <= 0


def test_force_never_exceeds_mu_n():
    xi = np.linspace(-0.02, 0.02, 41)
    res = fastsim(5e-3, 4e-3, N, xi, 0.5 * xi, 2.0, MU, G, NU)
    assert np.all(np.hypot(res.Fx, res.Fy) <= MU * N * (1 + 1e-12))


def test_zero_creepage_gives_zero_force_and_no_slip():
    res = fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, distribution=True)
    assert res.Fx[0] == 0.0 and res.Fy[0] == 0.0 and res.Mz[0] == 0.0
    assert not res.slip.any()
    assert np.all(res.px == 0.0) and np.all(res.sx == 0.0)


@settings(max_examples=40, deadline=None)
@given(
    a=st.floats(2e-3, 8e-3),
    b=st.floats(2e-3, 8e-3),
    xi=st.floats(-1e-2, 1e-2),
    eta=st.floats(-1e-2, 1e-2),
    phi=st.floats(-1.0, 1.0),
)
def test_antisymmetry(a, b, xi, eta, phi):
    plus = fastsim(a, b, N, xi, eta, phi, MU, G, NU)
    minus = fastsim(a, b, N, -xi, -eta, -phi, MU, G, NU)
    scale = MU * N
    assert minus.Fx[0] == pytest.approx(-plus.Fx[0], abs=1e-9 * scale)
    assert minus.Fy[0] == pytest.approx(-plus.Fy[0], abs=1e-9 * scale)
    assert minus.Mz[0] == pytest.approx(-plus.Mz[0], abs=1e-9 * scale * a)


def test_cell_sums_equal_returned_forces():
    rng = np.random.default_rng(1)
    P = 50
    a = rng.uniform(2e-3, 8e-3, P)
    b = rng.uniform(2e-3, 8e-3, P)
    Np = rng.uniform(5e3, 1e5, P)
    res = fastsim(
        a,
        b,
        Np,
        rng.uniform(-1e-2, 1e-2, P),
        rng.uniform(-1e-2, 1e-2, P),
        rng.uniform(-1, 1, P),
        MU,
        G,
        NU,
        distribution=True,
    )
    area = res.dx[:, :, None] * res.dy[:, None, None]
    np.testing.assert_allclose((res.px * area).sum(axis=(1, 2)), res.Fx, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose((res.py * area).sum(axis=(1, 2)), res.Fy, rtol=1e-12, atol=1e-9)
    mz = ((res.x * res.py - res.y[:, :, None] * res.px) * area).sum(axis=(1, 2))
    np.testing.assert_allclose(mz, res.Mz, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose((res.p * area).sum(axis=(1, 2)), Np, rtol=1e-12)


def test_distribution_layout():
    a = np.array([6e-3, 3e-3])
    b = np.array([4e-3, 7e-3])
    nx, ny = 12, 7
    res = fastsim(a, b, N, 5e-3, -3e-3, 0.8, MU, G, NU, nx=nx, ny=ny, distribution=True)
    assert isinstance(res, FastsimResult)
    for name in ("x", "p", "px", "py", "sx", "sy", "slip"):
        assert getattr(res, name).shape == (2, ny, nx), name
    assert res.y.shape == (2, ny) and res.dx.shape == (2, ny) and res.dy.shape == (2,)
    assert res.slip.dtype == bool
    np.testing.assert_allclose(res.dy, 2 * b / ny)
    aj = a[:, None] * np.sqrt(1 - (res.y / b[:, None]) ** 2)
    np.testing.assert_allclose(res.dx, 2 * aj / nx)
    # leading edge at +a_j: first cell centre half a cell inside, then decreasing x
    np.testing.assert_allclose(res.x[:, :, 0], aj - res.dx / 2)
    assert np.all(np.diff(res.x, axis=2) < 0)
    np.testing.assert_allclose(np.abs(res.y).max(axis=1), b * (1 - 1 / ny))
    # pressure: Hertz ellipse shape, scaled so that sum p dA = N
    shape = np.sqrt(
        1 - (res.x / a[:, None, None]) ** 2 - (res.y[:, :, None] / b[:, None, None]) ** 2
    )
    ratio = res.p / shape
    np.testing.assert_allclose(ratio, np.broadcast_to(ratio[:, :1, :1], ratio.shape), rtol=1e-9)


def test_slip_cells_are_coulomb_consistent():
    res = fastsim(5e-3, 4e-3, N, 2e-3, 1e-3, 0.5, MU, G, NU, distribution=True)
    slip, stick = res.slip[0], ~res.slip[0]
    assert slip.any() and stick.any()
    tau = np.hypot(res.px[0], res.py[0])
    np.testing.assert_allclose(tau[slip], MU * res.p[0][slip], rtol=1e-12)
    assert np.all(tau[stick] <= MU * res.p[0][stick] * (1 + 1e-12))
    assert np.all(res.sx[0][stick] == 0.0) and np.all(res.sy[0][stick] == 0.0)
    s = np.hypot(res.sx[0], res.sy[0])[slip]
    assert np.all(s > 0)
    # slip anti-parallel to the traction on the wheel (friction opposes sliding)
    dot = (res.sx[0] * res.px[0] + res.sy[0] * res.py[0])[slip]
    np.testing.assert_allclose(dot, -s * tau[slip], rtol=1e-9)


def test_full_sliding_slip_equals_rigid_creepage():
    # pure xi = 0.1: slip = xi - L1 d(mu p)/dx; the elastic part is bounded by
    # L1 mu p0 / a (about 3e-3 here, i.e. 3 % of xi)
    a, b, xi = 5e-3, 4e-3, 0.1
    res = fastsim(a, b, N, xi, 0.0, 0.0, MU, G, NU, distribution=True)
    assert res.slip.all()
    assert np.abs(res.sy).max() == 0.0
    C11 = kalker_coefficients(a, b, NU)[0]
    elastic = 8 * a / (3 * C11 * G) * MU * res.p.max() / a
    assert elastic < 0.05 * xi
    assert abs(np.mean(res.sx) - xi) <= elastic


def test_inactive_patches_give_zeros_without_nan():
    a = np.array([5e-3, 0.0, 5e-3, 5e-3])
    b = np.array([4e-3, 4e-3, 0.0, 4e-3])
    Np = np.array([N, N, N, 0.0])
    res = fastsim(a, b, Np, 1e-3, 1e-3, 0.3, MU, G, NU, distribution=True)
    assert res.Fx[0] != 0.0
    for name in ("Fx", "Fy", "Mz"):
        assert np.all(getattr(res, name)[1:] == 0.0)
    for name in ("x", "y", "dx", "dy", "p", "px", "py", "sx", "sy"):
        values = getattr(res, name)
        assert np.all(np.isfinite(values)), name
        assert np.all(values[1:] == 0.0), name
    assert not res.slip[1:].any()


def test_zero_friction_gives_zero_force():
    res = fastsim(5e-3, 4e-3, N, 1e-3, 0.0, 0.0, 0.0, G, NU)
    assert res.Fx[0] == 0.0


def test_broadcasting_flattens_to_patches():
    res = fastsim(5e-3, 4e-3, N, np.array([[1e-4, 2e-4], [3e-4, 4e-4]]), 0.0, 0.0, MU, G, NU)
    assert res.Fx.shape == (4,)
    assert np.all(np.diff(-res.Fx) > 0)


def test_bad_inputs_raise():
    with pytest.raises(ContactError):
        fastsim(5e-3, 4e-3, N, np.nan, 0.0, 0.0, MU, G, NU)
    with pytest.raises(ContactError):
        fastsim(-5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU)
    with pytest.raises(ContactError):
        fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, -0.1, G, NU)
    with pytest.raises(ContactError):
        fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, 0.0, NU)
    with pytest.raises(ContactError):
        fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, nx=0)
    with pytest.raises(ContactError):
        fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, ny=2.5)


# --- flexibility choice (Vollebregt & Voltr 2023 blending) -------------------

# CONTACT's FASTSIM example (E.A.H. Vollebregt, CONTACT, examples/fastsim.inp and
# fastsim.ref_out, rev. 2427): a = 8 mm, b = 4 mm, FN = 82 kN, G = 82 GPa, nu = 0.28,
# mu = 0.3, xi = 0, eta = -6.25e-4, phi = 6.25e-4 /mm.
EX = {"a": 8e-3, "b": 4e-3, "N": 82.0e3, "xi": 0.0, "eta": -6.25e-4, "phi": 0.625, "mu": 0.3,
      "G": 82.0e9, "nu": 0.28}
#: printed "SIMPLIFIED THEORY MATERIAL CONSTANTS" FLX1..3 [mm^3/N] of cases 2-6
EX_FLX_MM = (0.4914e-4, 0.5122e-4, 0.4095e-4)
#: case 3 (FASTSIM, elliptic traction bound, 40 x 40 elements): FY / (FSTAT FN)
EX_FASTSIM_FY = -0.6008
#: case 4 (the same on 200 x 200 elements): FY / (FSTAT FN), MZ [N mm]
EX_FASTSIM_FINE = (-0.5948, -4.529e4)
#: case 1 (CONTACT's exact half-space solution): FY / (FSTAT FN), MZ [N mm]
EX_EXACT = (-0.6074, -4.821e4)


def _example(n, flexibility="blended"):
    e = EX
    return fastsim(e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], e["mu"], e["G"], e["nu"],
                   nx=n, ny=n, flexibility=flexibility)


def test_blended_flexibilities_reproduce_contacts_example():
    e = EX
    L = flexibilities(e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], e["mu"], e["G"], e["nu"])
    # mm^3/N = 1e-9 m / (1e6 Pa) ... = 1e-9 m^3/N
    np.testing.assert_allclose(np.array(L, float) * 1e9, EX_FLX_MM, rtol=1e-3)
    K = flexibilities(e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], e["mu"], e["G"], e["nu"],
                      flexibility="kalker")
    # Kalker's fixed values differ from the printed (blended) ones by 1.7 % (L1)
    assert abs(K[0] * 1e9 / EX_FLX_MM[0] - 1) > 0.01


def test_contacts_fastsim_example_on_25_by_25():
    res = _example(25)
    fy = res.Fy[0] / (EX["mu"] * EX["N"])
    # measured: -0.5956, 0.87 % from CONTACT's 40 x 40 FASTSIM, 0.13 % from its 200 x 200
    assert fy == pytest.approx(EX_FASTSIM_FY, rel=0.01)
    assert fy == pytest.approx(EX_FASTSIM_FINE[0], rel=0.005)
    assert res.Fx[0] == pytest.approx(0.0, abs=1e-9 * EX["N"])
    # spin moment [N mm]: -4.440e4, 2.0 % from CONTACT's converged FASTSIM; FASTSIM's
    # spin moment stays 7.9 % below the exact -4.821e4 (see docs/contact-case.md)
    mz = res.Mz[0] * 1e3
    assert mz == pytest.approx(EX_FASTSIM_FINE[1], rel=0.03)
    assert mz == pytest.approx(EX_EXACT[1], rel=0.10)


def _angle_deg(u, v):
    return np.degrees(np.abs(np.arctan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])))


@settings(max_examples=60, deadline=None)
@given(
    aob=st.floats(0.2, 5.0),
    direction=st.floats(0.0, 2 * np.pi),
    size=st.floats(0.05, 0.3),
)
def test_full_sliding_traction_along_the_slip_direction(aob, direction, size):
    c = 5e-3
    a, b = c * np.sqrt(aob), c / np.sqrt(aob)
    xi, eta = size * np.cos(direction), size * np.sin(direction)
    res = fastsim(a, b, N, xi, eta, 0.0, MU, G, NU, nx=15, ny=15, distribution=True)
    assert res.slip.all()
    assert _angle_deg((res.Fx[0], res.Fy[0]), (-xi, -eta)) < 0.5
    # every cell, too
    cells = np.stack([res.px[0].ravel(), res.py[0].ravel()])
    assert np.max(_angle_deg(cells, np.array([[-xi], [-eta]]))) < 0.5


def test_kalker_flexibilities_violate_coulomb_direction_when_sliding():
    # the defect the blending removes: xi = eta = 0.2 on a circle gives Fx/Fy = C11/C22
    a = b = 5e-3
    old = fastsim(a, b, N, 0.2, 0.2, 0.0, MU, G, NU, flexibility="kalker")
    new = fastsim(a, b, N, 0.2, 0.2, 0.0, MU, G, NU)
    C11, C22 = kalker_coefficients(a, b, NU)[:2]
    assert old.Fx[0] / old.Fy[0] == pytest.approx(C11 / C22, rel=0.01)
    assert _angle_deg((old.Fx[0], old.Fy[0]), (-1, -1)) > 2.0
    assert new.Fx[0] / new.Fy[0] == pytest.approx(1.0, rel=1e-9)


def test_blending_keeps_linear_theory_at_small_creepage():
    a, b = 6e-3, 4e-3
    L_b = flexibilities(a, b, N, 1e-6, 1e-6, 1e-4, MU, G, NU)
    L_k = flexibilities(a, b, N, 1e-6, 1e-6, 1e-4, MU, G, NU, flexibility="kalker")
    np.testing.assert_allclose(L_b, L_k, rtol=1e-3)
    # zero creepage: no blending and no division by zero
    np.testing.assert_allclose(flexibilities(a, b, N, 0.0, 0.0, 0.0, MU, G, NU), L_k)


def test_unknown_flexibility_is_an_error():
    with pytest.raises(ContactError, match="flexibility"):
        fastsim(5e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, flexibility="one")


# --- FASTSIM on non-Hertzian strips -------------------------------------------

def _ellipse_strips(a, b, Np, ny):
    """The strips fastsim() uses for a Hertz ellipse, as fastsim_strips input."""
    eta = -1.0 + (2.0 * np.arange(ny) + 1.0) / ny
    y = b * eta
    aj = a * np.sqrt(1 - eta**2)
    dy = 2 * b / ny
    # q_j = p0 sqrt(1 - y^2/b^2) with the continuum p0 = 3 N / (2 pi a b)
    q = 3 * Np / (2 * np.pi * a * b) * np.sqrt(1 - eta**2)
    return y[None], dy, aj[None], q[None]


def test_strips_of_an_ellipse_give_fastsims_hertz_result():
    a, b, Np = 6e-3, 4e-3, 5e4
    y, dy, aj, q = _ellipse_strips(a, b, Np, 30)
    # the strip form scales its cells to the strip integrals, so N differs from Np by the
    # strip quadrature only; compare per unit normal force
    Ns = 0.5 * np.pi * np.sum(q * aj) * dy
    for creep in [(1e-4, 0, 0), (0, 2e-3, 0.3), (3e-3, -1e-3, 1.0)]:
        ref = fastsim(a, b, Ns, *creep, MU, G, NU, nx=30, ny=30)
        got = fastsim_strips(y, dy, aj, q, a, b, *creep, MU, G, NU, nx=30)
        np.testing.assert_allclose([got.Fx[0], got.Fy[0]], [ref.Fx[0], ref.Fy[0]],
                                   rtol=2e-3, atol=1e-6 * MU * Ns)
        assert got.Mz[0] == pytest.approx(ref.Mz[0], rel=5e-3, abs=1e-9 * MU * Ns * a)


def test_strip_x_offset_acts_as_lateral_creepage_under_spin():
    # rigid slip of a strip at x = x0 + x' under spin: the y increment
    # eta / L2 + phi (x0 + x') / L3 is that of eta' = eta + phi x0 L2 / L3 at x0 = 0
    # (fixed flexibilities, so that they do not change with eta)
    a, b, Np = 5e-3, 5e-3, 3e4
    y, dy, aj, q = _ellipse_strips(a, b, Np, 20)
    x0, phi, eta = 1.5e-3, 0.4, 1e-4
    kw = {"nx": 20, "flexibility": "kalker"}
    shifted = fastsim_strips(y, dy, aj, q, a, b, 0.0, eta, phi, MU, G, NU,
                             x_centre=np.full_like(aj, x0), **kw)
    _L1, L2, L3 = flexibilities(a, b, Np, 0.0, eta, phi, MU, G, NU, flexibility="kalker")
    same = fastsim_strips(y, dy, aj, q, a, b, 0.0, eta + phi * x0 * L2 / L3, phi, MU, G, NU, **kw)
    assert shifted.Fx[0] == pytest.approx(same.Fx[0], rel=1e-9, abs=1e-9)
    assert shifted.Fy[0] == pytest.approx(same.Fy[0], rel=1e-9)
    # the moment about the reference gains x0 times the lateral force
    assert shifted.Mz[0] == pytest.approx(same.Mz[0] + x0 * same.Fy[0], rel=1e-9)
    d = fastsim_strips(y, dy, aj, q, a, b, 0.0, eta, phi, MU, G, NU,
                       x_centre=np.full_like(aj, x0), distribution=True, **kw)
    np.testing.assert_allclose(d.x[0, :, 0], aj[0] * (1 - 1 / 20) + x0)


def test_strips_reject_bad_shapes_and_values():
    y, dy, aj, q = _ellipse_strips(5e-3, 4e-3, N, 10)
    with pytest.raises(ContactError):
        fastsim_strips(y, dy, aj[:, :5], q, 5e-3, 4e-3, 0, 0, 0, MU, G, NU)
    with pytest.raises(ContactError):
        fastsim_strips(y, dy, -aj, q, 5e-3, 4e-3, 0, 0, 0, MU, G, NU)


def test_contacts_example_spin_moment_is_converged_below_exact():
    """The spin-moment deficit is FASTSIM's (single L3), not the grid's: 25 x 25 and
    200 x 200 agree within 0.5 %, both 7-8 % below CONTACT's exact moment."""
    m25, m200 = (_example(n).Mz[0] * 1e3 for n in (25, 200))
    assert m25 == pytest.approx(m200, rel=0.005)
    assert -0.09 < m200 / EX_EXACT[1] - 1 < -0.06



@pytest.mark.xfail(strict=True, reason="issue 9 target not reached: FASTSIM's spin moment on "
                   "CONTACT's example is 7.9 % below the exact one (single L3, "
                   "docs/contact-case.md, FASTSIM)")
def test_contacts_example_spin_moment_target():
    assert _example(25).Mz[0] * 1e3 == pytest.approx(EX_EXACT[1], rel=0.03)


def _march_arrays(v, L, c, aj, y, dy, amp, active, nx, template, xc=None):
    """The array form of FASTSIM's march (one numpy operation per cell over all
    strips) that the numba kernel replaced: the reference of the test below.
    Returns Fx, Fy, Mz and the unmasked cell fields px, py, sx, sy, slip."""
    L1, L2, L3 = L
    _eta_t, xi_t, _strip, cell, step, x_mean = template
    dxj = (2.0 / nx) * aj
    bound_strip = v["mu"][:, None] * amp
    xi_c, eta_c, phi_c = v["xi"][:, None], v["eta"][:, None], v["phi"][:, None]
    kx = (xi_c / L1[:, None] - phi_c * y / L3[:, None]) * dxj
    ky0 = (eta_c / L2[:, None]) * dxj
    if xc is not None:
        ky0 = ky0 + (phi_c * xc / L3[:, None]) * dxj
    ky1 = (phi_c / L3[:, None]) * aj * dxj
    w_sum = np.abs(v["xi"]) + np.abs(v["eta"]) + c * np.abs(v["phi"])
    Ls = np.where(w_sum > 0, (np.abs(v["xi"]) * L1 + np.abs(v["eta"]) * L2
                              + c * np.abs(v["phi"]) * L3) / np.where(w_sum > 0, w_sum, 1.0), L1)
    with np.errstate(divide="ignore", invalid="ignore"):
        Ls_dx = np.where(dxj > 0, Ls[:, None] / np.where(dxj > 0, dxj, 1.0), 0.0)
    tx, ty = np.zeros_like(aj), np.zeros_like(aj)
    sum_tx, sum_ty, sum_xty = np.zeros_like(aj), np.zeros_like(aj), np.zeros_like(aj)
    fields = {k: [] for k in ("px", "py", "sx", "sy", "slip")}
    for i in range(nx):
        tx = tx - step[i] * kx if i == 0 else tx - kx
        tmp = (x_mean[i] * ky1 + ky0) * step[i] if i == 0 else x_mean[i] * ky1 + ky0
        ty = ty - tmp
        mag = np.sqrt(tx * tx + ty * ty) + 1e-30
        scale = np.minimum(bound_strip * cell[i] / mag, 1.0)
        factor = (scale - 1.0) * Ls_dx / step[i]
        fields["sx"].append(factor * tx)
        fields["sy"].append(factor * ty)
        fields["slip"].append(scale < 1.0)
        tx, ty = tx * scale, ty * scale
        sum_tx, sum_ty, sum_xty = sum_tx + tx, sum_ty + ty, sum_xty + xi_t[i] * ty
        fields["px"].append(tx)
        fields["py"].append(ty)
    wdx = dxj * dy[:, None]
    Fx = np.sum(sum_tx * wdx, axis=1)
    Fy = np.sum(sum_ty * wdx, axis=1)
    Mz = np.sum((aj * sum_xty - y * sum_tx) * wdx, axis=1)
    if xc is not None:
        Mz += np.sum(xc * sum_ty * wdx, axis=1)
    Fx, Fy, Mz = (np.where(active, f, 0.0) for f in (Fx, Fy, Mz))
    return Fx, Fy, Mz, {k: np.stack(f, axis=-1) for k, f in fields.items()}


@pytest.mark.parametrize("with_xc", [False, True])
def test_march_kernel_equals_the_array_form(with_xc):
    # bit-identical to the numpy march it replaced, forces and cell fields,
    # with inactive patches, an odd grid and (for strips) x offsets
    from simcore.contact.fastsim import _grid_template, _march, _new_fields

    rng = np.random.default_rng(11)
    P, ny, nx = 300, 7, 9
    v = {k: rng.uniform(-1e-2, 1e-2, P) for k in ("xi", "eta", "phi")}
    v["phi"] *= 100.0
    v["mu"] = np.full(P, 0.3)
    a, b = rng.uniform(1e-3, 8e-3, P), rng.uniform(1e-3, 8e-3, P)
    active = rng.uniform(size=P) > 0.1
    L = flexibilities(a, b, np.where(active, 5e4, 0.0), v["xi"], v["eta"], v["phi"], 0.3, 82e9,
                      0.28)
    aj = rng.uniform(0.0, 6e-3, (P, ny))
    y = np.sort(rng.uniform(-5e-3, 5e-3, (P, ny)), axis=1)
    dy = rng.uniform(5e-4, 1e-3, P)
    amp = rng.uniform(0.0, 1e9, (P, ny))
    xc = rng.uniform(-1e-3, 1e-3, (P, ny)) if with_xc else None
    template = _grid_template(nx, ny)
    out = _new_fields(P, ny, nx)
    got = _march(v, L, np.sqrt(a * b), aj, y, dy, amp, active, nx, template, out, xc=xc)
    ref = _march_arrays(v, L, np.sqrt(a * b), aj, y, dy, amp, active, nx, template, xc=xc)
    for g, r in zip(got, ref[:3]):
        np.testing.assert_array_equal(g, r)
    keep = active[:, None, None]
    for name in ("px", "py", "sx", "sy"):
        np.testing.assert_array_equal(out[name], ref[3][name] * keep)
    np.testing.assert_array_equal(out["slip"], ref[3]["slip"] & keep)
    assert out["slip"].any() and (~out["slip"] & keep).any()  # both regimes reached
    forces_only = _march(v, L, np.sqrt(a * b), aj, y, dy, amp, active, nx, template, None,
                         xc=xc)
    for g, r in zip(forces_only, ref[:3]):
        np.testing.assert_array_equal(g, r)
