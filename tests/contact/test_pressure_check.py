"""Kik-Piotrowski peak pressure of a patch at a given normal force
(simcore.contact.pressure_check), on S1002 / 60E1 plain track."""

import numpy as np
import pytest

from simcore.contact.geometry import side_geometry, solve_rigid
from simcore.contact.hertz import hertz_exact
from simcore.contact.pressure_check import kp_pressure_at_load

E, NU = 2.1e11, 0.28


def _contact(ws, track, y):
    """Geometry, and the touching left-wheel candidate's S, part name and Hertz p0 at 100 kN."""
    geo = (side_geometry(ws, track, "left"), side_geometry(ws, track, "right"))
    c = solve_rigid(ws, track, np.array([y]), geometry=geo, check_clearance=False).side("left")
    k = int(np.flatnonzero(c.valid[0] & ~c.lateral[0] & (c.gap[0] < 1e-6))[0])
    A = 0.5 * c.k_wheel_long[0, k]
    B = 0.5 * (c.k_wheel_lat[0, k] + c.k_rail_lat[0, k])
    p0 = float(hertz_exact(np.array([A]), np.array([B]), np.array([1e5]), E, NU).p0[0])
    return geo, float(c.y_wheel[0, k]), track.side("left").parts[int(c.part[0, k])].name, p0


def _kp(ws, track, y, N, S, part, geo):
    return kp_pressure_at_load(ws, track, "left", y, N, S, part, E=E, nu=NU, geometry=geo)


def test_hertzian_patch_keeps_about_its_hertz_pressure_at_the_same_force(pair_factory):
    # tread contact on the 60E1 R80 arc at 3 mm shift (1:40): a near-quadratic gap
    ws, track = pair_factory(40.0)
    geo, S, part, p0 = _contact(ws, track, 3e-3)
    r = _kp(ws, track, 3e-3, 1e5, S, part, geo)
    assert r["reason"] is None
    assert r["N"] == pytest.approx(1e5, rel=1e-3)
    assert r["p_max"] == pytest.approx(p0, rel=0.06)
    # twice the force: 2^(1/3) = 1.26 the pressure for a Hertzian patch; the real
    # patch widens onto the flatter tread beside it (measured 1.20), never more
    r2 = _kp(ws, track, 3e-3, 2e5, S, part, geo)
    assert r2["N"] == pytest.approx(2e5, rel=1e-3)
    assert 1.1 < r2["p_max"] / r["p_max"] < 1.02 * 2.0 ** (1 / 3)


def test_patch_across_the_gauge_corner_junction_is_well_below_hertz(pair_factory):
    # vertical 60E1 at 4.5 mm: the contact on the R13 gauge corner next to its R80
    # junction; Hertz takes R13 over the whole patch and overstates the pressure
    ws, track = pair_factory(None)
    geo, S, part, p0 = _contact(ws, track, 4.5e-3)
    assert p0 > 3e9
    r = _kp(ws, track, 4.5e-3, 1e5, S, part, geo)
    assert r["N"] == pytest.approx(1e5, rel=1e-3)
    assert r["p_max"] < 0.9 * p0


def test_unmatched_patch_has_no_value_and_says_why(pair_factory):
    ws, track = pair_factory(40.0)
    geo, S, part, _ = _contact(ws, track, 0.0)
    far = _kp(ws, track, 0.0, 1e5, S + 0.02, part, geo)
    assert far["p_max"] is None and "away on the wheel" in far["reason"]
    other = _kp(ws, track, 0.0, 1e5, S, "nose", geo)
    assert other["p_max"] is None and "nose" in other["reason"]
    assert _kp(ws, track, 0.0, 0.0, S, part, geo)["p_max"] is None


def test_second_patch_with_a_rigid_gap_keeps_to_its_own_valley(pair_factory):
    # 1:40 at 4.2 mm: tread contact at S = -15 mm and a second candidate on the
    # gauge corner (S = -27 mm) 0.14 mm above the rail in the rigid state; at 18 kN
    # its patch is the gauge-corner one, not one spread over the tread's valley
    ws, track = pair_factory(40.0)
    geo = (side_geometry(ws, track, "left"), side_geometry(ws, track, "right"))
    c = solve_rigid(ws, track, np.array([4.2e-3]), geometry=geo,
                    check_clearance=False).side("left")
    sel = c.valid[0] & ~c.lateral[0] & (c.gap[0] > 5e-5) & (c.y_wheel[0] < -0.025)
    k = int(np.flatnonzero(sel)[0])
    A = 0.5 * c.k_wheel_long[0, k]
    B = 0.5 * (c.k_wheel_lat[0, k] + c.k_rail_lat[0, k])
    h = hertz_exact(np.array([A]), np.array([B]), np.array([1.8e4]), E, NU)
    part = track.side("left").parts[int(c.part[0, k])].name
    r = _kp(ws, track, 4.2e-3, 1.8e4, float(c.y_wheel[0, k]), part, geo)
    assert r["N"] == pytest.approx(1.8e4, rel=1e-3)
    assert r["b"] < 2e-3                                  # not the tread's 5 mm wide valley
    assert r["p_max"] == pytest.approx(float(h.p0[0]), rel=0.25)
