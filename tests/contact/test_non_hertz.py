"""Tests of simcore.contact.non_hertz (Kik-Piotrowski non-Hertzian patches).

Reference values are analytic: the x-integral of a semi-elliptic strip
(numerical quadrature), the displacement at the centre of a Hertz pressure
(``delta = p0 b K(e) / E*``, Johnson 1985 §3.5), the Hertz solution for a
quadratic gap, and symmetry.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.special import ellipk

from simcore.constants import STEEL_E, STEEL_NU
from simcore.contact.hertz import hertz_from_approach
from simcore.contact.non_hertz import (
    KP_EPSILON,
    GapProfile,
    area_matched_epsilon,
    kik_piotrowski,
    stiffness_law,
    strip_influence,
    strip_integral,
)
from simcore.errors import ContactError

E, NU = STEEL_E, STEEL_NU
A_WHEEL = 1 / (2 * 0.46)  # half the rolling-direction curvature of a 0.46 m wheel [1/m]


def quadratic_profile(A, B, half=20e-3, J=4001, offset=0.0):
    """Gap ``B (S - offset)^2`` on a flat rail, wheel curvature ``2 A`` along x."""
    S = np.linspace(-half, half, J)
    g = B * (S - offset) ** 2
    zeros = np.zeros((1, J))
    return GapProfile(S, g[None], zeros, S[None], g[None], zeros.copy(), np.full((1, J), A))


@pytest.mark.parametrize("L, d", [(2e-3, 0.5e-3), (1e-3, 3e-3), (5e-3, 1e-5)])
def test_strip_integral_matches_quadrature(L, d):
    num = quad(lambda x: np.sqrt(L * L - x * x) / np.hypot(x, d), -L, L, limit=200)[0]
    assert strip_integral(L, d) == pytest.approx(num, rel=1e-9)


@pytest.mark.parametrize("a, b", [(1.0, 1.0), (1.0, 3.0), (3.0, 1.0), (8.0, 0.4)])
def test_centre_displacement_of_hertz_pressure(a, b):
    # p = (p0/a) sqrt(L(s)^2 - x^2): int int p/r dA = a * pi * b_min K(e) * (p0/a)
    M = 60
    ds = 2 * b / M
    s = -b + ds * (np.arange(M) + 0.5)
    L = a * np.sqrt(1 - (s / b) ** 2)
    bm, am = min(a, b), max(a, b)
    exact = a * np.pi * bm * ellipk(1 - (bm / am) ** 2)
    # measured: 0.01 % (circle) .. 0.06 % (a/b = 20) with 60 strips
    assert strip_influence(s - ds / 2, s + ds / 2, L, 0.0).sum() == pytest.approx(exact, rel=1e-3)


@pytest.mark.parametrize("R_y, tol", [(0.46, 0.005), (0.3, 0.01), (2.0, 0.04), (0.08, 0.04)])
def test_quadratic_gap_reproduces_hertz(R_y, tol):
    B = 1 / (2 * R_y)
    delta = 2e-5
    h = hertz_from_approach(A_WHEEL, B, delta, E, NU)
    prof = quadratic_profile(A_WHEEL, B, half=3 * np.sqrt(delta / B))
    eps = area_matched_epsilon(A_WHEEL, B, E, NU)
    kp = kik_piotrowski(prof, [[prof.S.size // 2]], delta, E, NU, eps=eps, n_strips=60)
    assert kp.N[0, 0] == pytest.approx(float(h.C_H * delta**1.5), rel=tol)
    assert kp.p_max[0, 0] == pytest.approx(float(h.p0), rel=tol)
    assert kp.area[0, 0] == pytest.approx(float(np.pi * h.a * h.b), rel=0.005)
    # symmetric gap: the load centre is the deepest point
    assert kp.S[0, 0] == pytest.approx(0.0, abs=1e-3 * float(h.b))


def test_constant_epsilon_is_piotrowski_kiks():
    # with eps = 0.55 a circle's region is sqrt(0.55 / 0.5) times Hertz's in each direction
    delta = 2e-5
    h = hertz_from_approach(A_WHEEL, A_WHEEL, delta, E, NU)
    prof = quadratic_profile(A_WHEEL, A_WHEEL, half=3 * np.sqrt(delta / A_WHEEL))
    kp = kik_piotrowski(prof, [[prof.S.size // 2]], delta, E, NU, n_strips=60)
    assert kp.area[0, 0] == pytest.approx(float(np.pi * h.a * h.b) * KP_EPSILON / 0.5, rel=0.005)


def test_area_matched_epsilon_values():
    eps = area_matched_epsilon(A_WHEEL, np.array([A_WHEEL, A_WHEEL / 10, 1e-9]), E, NU)
    assert eps[0] == pytest.approx(0.5, abs=2e-3)     # circle: the Hertz region at delta/2
    assert 0.4 < eps[1] < 0.5
    assert eps[2] == KP_EPSILON                        # not Hertzian: the constant


def test_quadratic_gap_stiffness_exponent_is_hertz():
    B = 1 / (2 * 0.3)
    prof = quadratic_profile(A_WHEEL, B)
    j0 = prof.S.size // 2
    _C, n = stiffness_law(lambda d: kik_piotrowski(prof, [[j0]], d, E, NU).N[0, 0], 1e-5, 4e-5)
    assert n == pytest.approx(1.5, abs=2e-3)


def test_flat_gap_is_wide_and_soft():
    # a gap flat within 0.1 um over 6 mm (the S1002 / 60E1 1:40 centred case): the region
    # is wider than the Hertz ellipse of the curvature at the deepest point and N grows
    # more slowly than delta^1.5
    S = np.linspace(-15e-3, 15e-3, 3001)
    B = 1 / (2 * 0.3)
    g = np.where(np.abs(S) < 3e-3, 1e-7 * (S / 3e-3) ** 2, B * (np.abs(S) - 3e-3) ** 2 + 1e-7)
    zeros = np.zeros((1, S.size))
    prof = GapProfile(S, g[None], zeros, S[None], g[None], zeros.copy(), np.full((1, S.size), A_WHEEL))
    j0 = S.size // 2
    kp = kik_piotrowski(prof, [[j0]], 2e-5, E, NU)
    assert kp.extent[0, 0, 1] - kp.extent[0, 0, 0] > 6e-3
    _C, n = stiffness_law(lambda d: kik_piotrowski(prof, [[j0]], d, E, NU).N[0, 0], 1e-5, 4e-5)
    assert 1.0 < n < 1.45


def test_second_lobe_joins_the_patch_once_inside_the_virtual_penetration():
    # two basins 8 mm apart, the second 10 um shallower; the region is where the
    # virtual penetration is positive, in one or more lobes (Piotrowski & Kik 2008)
    S = np.linspace(-20e-3, 20e-3, 4001)
    B = 1 / (2 * 0.3)
    g = np.minimum(B * (S + 4e-3) ** 2, B * (S - 4e-3) ** 2 + 10e-6)
    zeros = np.zeros((1, S.size))
    prof = GapProfile(S, g[None], zeros, S[None], g[None], zeros.copy(), np.full((1, S.size), A_WHEEL))
    j0 = int(np.argmin(g))
    eps = KP_EPSILON
    # virtual penetration 8 um < 10 um: only the deeper basin, centred on it
    one = kik_piotrowski(prof, [[j0]], 8e-6 / eps, E, NU, eps=eps)
    assert one.S[0, 0] == pytest.approx(-4e-3, abs=0.05e-3)
    # 20 um: both lobes, the load centre moves toward the second but stays nearer the first
    two = kik_piotrowski(prof, [[j0]], 20e-6 / eps, E, NU, eps=eps)
    assert -4e-3 + 0.5e-3 < two.S[0, 0] < 0.0
    assert two.extent[0, 0, 1] - two.extent[0, 0, 0] > 8e-3


def test_two_seeds_share_the_profile_by_watershed():
    S = np.linspace(-20e-3, 20e-3, 4001)
    B = 1 / (2 * 0.3)
    g = np.minimum(B * (S + 6e-3) ** 2, B * (S - 6e-3) ** 2)
    zeros = np.zeros((1, S.size))
    prof = GapProfile(S, g[None], zeros, S[None], g[None], zeros.copy(), np.full((1, S.size), A_WHEEL))
    seeds = [[int(np.argmin(np.abs(S + 6e-3))), int(np.argmin(np.abs(S - 6e-3)))]]
    kp = kik_piotrowski(prof, seeds, 1e-4, E, NU)  # regions would overlap without the ridge
    assert kp.active.all()
    assert kp.N[0, 0] == pytest.approx(kp.N[0, 1], rel=1e-3)
    assert kp.S[0, 0] < -3e-3 and kp.S[0, 1] > 3e-3
    # each region stops at the ridge (S = 0)
    assert kp.S[0, 0] + kp.extent[0, 0, 1] <= 1e-4
    assert kp.S[0, 1] + kp.extent[0, 1, 0] >= -1e-4


@settings(max_examples=25, deadline=None)
@given(R_y=st.floats(0.05, 2.0), delta=st.floats(5e-6, 5e-5), offset=st.floats(-3e-3, 3e-3))
def test_patch_invariants(R_y, delta, offset):
    B = 1 / (2 * R_y)
    prof = quadratic_profile(A_WHEEL, B, offset=offset)
    j0 = int(np.argmin(prof.gap[0]))
    kp = kik_piotrowski(prof, [[j0]], delta, E, NU)
    assert kp.N[0, 0] > 0 and np.isfinite(kp.p_max[0, 0])
    # pressure integrates to N over the strips
    strips = 0.5 * np.pi * np.sum(kp.q[0, 0] * kp.x_l[0, 0]) * kp.ds[0, 0]
    assert strips == pytest.approx(kp.N[0, 0], rel=1e-9)
    assert kp.S[0, 0] == pytest.approx(offset, abs=0.02e-3 + 0.01 * kp.b_eq[0, 0])
    assert kp.extent[0, 0, 0] < 0 < kp.extent[0, 0, 1]


def test_no_penetration_no_patch():
    prof = quadratic_profile(A_WHEEL, 1.0)
    kp = kik_piotrowski(prof, [[prof.S.size // 2, -1]], -1e-6, E, NU)
    assert not kp.active.any() and np.all(kp.N == 0.0)
    assert np.all(np.isnan(kp.p_max))


def test_bad_inputs_raise():
    prof = quadratic_profile(A_WHEEL, 1.0)
    with pytest.raises(ContactError):
        kik_piotrowski(prof, [[10]], np.nan, E, NU)
    with pytest.raises(ContactError):
        kik_piotrowski(prof, [[10]], 1e-5, -E, NU)
    with pytest.raises(ContactError):
        kik_piotrowski(prof, [[10]], 1e-5, E, NU, eps=1.5)


# --- CONTACT's contact reference point (reference_points) -------------------


def _two_lobe_profile(s1, s2, depth2=0.0, k=20.0, n=2001):
    """Gap of two parabolic valleys at S = s1, s2 [m] (the second ``depth2`` higher)."""
    from types import SimpleNamespace

    from simcore.contact.non_hertz import GapProfile

    S = np.linspace(-0.03, 0.03, n)
    gap = np.minimum(k * (S - s1) ** 2, k * (S - s2) ** 2 + depth2)
    one = np.ones((1, n))
    prof = GapProfile(S=S, gap=gap[None, :], X=0 * one, Y=(0.75 + S)[None, :], Z=0 * one,
                      slope=0 * one, A=one * 0.5 / 0.46)
    j1 = int(np.argmin(np.abs(S - s1)))
    cand = SimpleNamespace(valid=np.array([[True]]), lateral=np.array([[False]]),
                           part=np.array([[0]]), circle=np.array([[j1]]))
    return prof, cand


def test_reference_point_of_a_symmetric_valley_is_its_deepest_point():
    from simcore.contact.non_hertz import reference_points

    prof, cand = _two_lobe_profile(0.004, 0.004)
    ref = reference_points(cand, [prof], np.array([[True]]), [1e-4])
    assert ref.Y[0, 0] == pytest.approx(0.754, abs=1e-7)
    assert ref.group[0, 0] == 0


def test_reference_point_combines_regions_closer_than_contacts_separation():
    from simcore.contact.non_hertz import REF_DIST_SEP, reference_points

    D = 1e-4  # each valley's region is 2 sqrt(D / k) = 4.5 mm wide
    # valleys 9 mm apart: regions 4.5 mm apart (< 8 mm): one CONTACT patch, midway
    prof, cand = _two_lobe_profile(-0.0045, 0.0045)
    ref = reference_points(cand, [prof], np.array([[True]]), [D])
    assert ref.Y[0, 0] == pytest.approx(0.75, abs=1e-6)
    # the second lobe counts although no candidate of this product sits in it; a
    # shallower lobe pulls the point less (weight ~ pen^2.5)
    prof, cand = _two_lobe_profile(-0.0045, 0.0045, depth2=0.5e-4)
    ref2 = reference_points(cand, [prof], np.array([[True]]), [D])
    assert 0.75 - 0.0045 < ref2.Y[0, 0] < 0.75 - 0.0045 + 0.0045 * 0.3
    # valleys 20 mm apart: regions 15.5 mm apart (> 8 mm): separate, at its own valley
    prof, cand = _two_lobe_profile(-0.010, 0.010)
    ref3 = reference_points(cand, [prof], np.array([[True]]), [D])
    assert 2 * np.sqrt(D / 20.0) + REF_DIST_SEP < 0.020
    assert ref3.Y[0, 0] == pytest.approx(0.74, abs=1e-6)
    # no interpenetration at the patch: no reference point
    ref4 = reference_points(cand, [prof], np.array([[True]]), [-1e-5])
    assert np.isnan(ref4.Y[0, 0]) and ref4.group[0, 0] == -1
