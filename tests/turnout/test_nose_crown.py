"""The planed crown of narrow fixed noses (sections.nose_crown; issue 8, item 1).

Reference values, not fitted: the crown of the one real nose at hand, the UK 56E1
1:9.25 crossing of the S&C benchmark slices (`uk_crossing.slcs` [CONTACT2025], its
`Crossing_*.txt` slices, read here from ../shared/reference; skipped without them),
measured the same way as the model's (a circle through the outline within +-1.5 mm
of the apex); the nose width is the distance between the two flanks 14 mm below
the top-of-rail plane.  The tolerance is stated in the test: the model's crown is
one radius (10.4 mm) where the UK nose's grows from 9.7 to 22.5 mm between 15 and
22 mm of width, so the model may be up to 2.2 times sharper there, and not blunter
than 1.2 times (before this change the two-head fillet was 2.4-3.1 times sharper:
3.4-8.5 mm).
"""

from __future__ import annotations

import numpy as np
import pytest

from simcore.contact.geometry import solve_rigid
from simcore.contact.wheelset import Wheelset, make_wheel
from simcore.profiles.catalogue import get_profile
from simcore.turnout.sections import placed_points

from .conftest import need_sc, turnout

#: +-half-width [m] of the outline around the apex that the crown circle is fitted to
FIT_HALF = 1.5e-3
#: Model crown radius / UK crown radius allowed at the same width (see the docstring)
RATIO_BAND = (0.45, 1.2)


def _circle_radius(y, z) -> float:
    A = np.c_[y, z, np.ones_like(y)]
    d, e, f = np.linalg.lstsq(A, -(y ** 2 + z ** 2), rcond=None)[0]
    return float(np.sqrt(d * d / 4 + e * e / 4 - f))


def _crown(y, z) -> tuple[float, float]:
    """(apex height, crown radius) of an outline resampled every 0.05 mm of arc [m]."""
    t = np.r_[0.0, np.cumsum(np.hypot(np.diff(y), np.diff(z)))]
    tt = np.arange(0.0, t[-1], 0.05e-3)
    yd, zd = np.interp(tt, t, y), np.interp(tt, t, z)
    i = int(np.argmax(zd))
    k = np.abs(yd - yd[i]) <= FIT_HALF
    return float(zd[i]), _circle_radius(yd[k], zd[k])


def _uk_nose_crowns():
    """(width, crown radius) [m] of the UK nose at each slice where it is 14.5-22 mm
    wide: the nose is the slice outline before the flangeway's bottom."""
    from simcore.turnout.slices import read_slcs

    ss = read_slcs(need_sc() / "uk_crossing.slcs")
    out = []
    for sl in ss.slices:
        y, z = sl.profile.y, sl.profile.z
        ib = int(np.argmin(np.where(y < 0.03, z, 0.0)))
        if ib < 5:
            continue
        yn, zn = y[:ib], z[:ib]
        top, r = _crown(yn, zn)
        if top < -0.012:
            continue
        ia = int(np.argmax(zn))
        left, right = yn[:ia][zn[:ia] < -0.014], yn[ia:][zn[ia:] < -0.014]
        if len(left) == 0 or len(right) == 0:
            continue
        w = float(right[0] - left[-1])
        if 0.0145 <= w <= 0.022:
            out.append((w, r))
    return out


def _model_nose(route, s):
    sec = route.section(float(s))
    for side in (sec.left, sec.right):
        for p in side.parts:
            if p.name == "nose":
                return p
    return None


def _model_crown_at_width(route, tip, width):
    """(crown radius [m], nose part) of the model's nose where it is ``width`` wide
    (bisection on s past the tip)."""
    a, b = tip, tip + 0.5
    for _ in range(40):
        m = 0.5 * (a + b)
        p = _model_nose(route, m)
        if p is None or p.profile.meta["nose_width"] < width:
            a = m
        else:
            b = m
    p = _model_nose(route, b)
    y, z = placed_points(p)
    return _crown(y, z)[1], p


@pytest.mark.parametrize("entry,route_name,tip_key", [
    ("vampire_1_9_r190", "diverging", "nose_tip"),          # 60E1 (container wagon)
    ("lrt_crossover_9_r180", "crossover", "nose_tip_1"),    # 49E1 (light rail)
])
def test_narrow_nose_crown_against_the_uk_nose(entry, route_name, tip_key):
    uk = _uk_nose_crowns()
    assert len(uk) >= 10          # the UK slices every 5 mm over 15-22 mm of width
    r = turnout(entry).route(route_name)
    tip = r.key_points[tip_key]
    ratios = []
    for w, r_uk in uk:
        r_model, part = _model_crown_at_width(r, tip, w)
        assert part.profile.meta["nose_width"] == pytest.approx(w, abs=2e-4)
        ratios.append(r_model / r_uk)
        assert RATIO_BAND[0] <= r_model / r_uk <= RATIO_BAND[1], (w, r_model, r_uk)
        # the crown arc itself: 0.8 x the 13 mm gauge corner, within the fit's spread
        assert r_model == pytest.approx(0.0104, rel=0.05)
    # over 15-17 mm, where the UK crown is 9.7-12.4 mm, the model is within 20 %
    near = [q for (w, _), q in zip(uk, ratios) if w <= 0.0172]
    assert near and all(0.8 <= q <= 1.2 for q in near), near


@pytest.mark.parametrize("entry,route_name,tip_key", [
    ("vampire_1_9_r190", "diverging", "nose_tip"),
    ("lrt_crossover_9_r180", "crossover", "nose_tip_1"),
    ("uic60_760_1_15", "through", "nose_tip"),
])
def test_nose_is_continuous_along_s(entry, route_name, tip_key):
    """From the tip to 0.35 m past it every 2 mm: the crown's shape within +-4 mm of
    the apex (below the apex) changes by less than 0.05 mm between neighbouring
    sections (0.04 mm at the 12 mm tip, where the corners grow with the width), and
    the top's slope along the route changes by less than 2 mrad from one section to
    the next: no kink (the cap on the fillet lowering gave 13.3 mrad at tip + 0.096 m
    on the #9 crossover's 49E1 nose, the height table's knots 7 mrad; the smooth bend
    of the narrow two-head top gives about 1 mrad per 2 mm at 18-20 mm width)."""
    r = turnout(entry).route(route_name)
    tip = r.key_points[tip_key]
    ss = np.arange(tip + 0.002, tip + 0.35, 0.002)
    tops, prev = [], None
    for s in ss:
        p = _model_nose(r, s)
        assert p is not None
        y, z = placed_points(p)
        i = int(np.argmax(z))
        u = np.linspace(-0.004, 0.004, 81)
        zu = np.interp(y[i] + u, y, z) - z[i]     # the crown's shape below its apex
        if prev is not None:
            assert np.max(np.abs(zu - prev)) <= 0.05e-3, (float(s - tip),
                                                          float(np.max(np.abs(zu - prev))))
        prev = zu
        tops.append(float(z[i]))
    tops = np.array(tops)
    slope = np.gradient(tops, ss)
    d = np.abs(np.diff(slope))          # from one section to the next, 2 mm
    assert np.max(d) <= 2e-3, (float(ss[np.argmax(d)] - tip), float(np.max(d)))


def test_light_rail_wheel_path_has_no_convex_kink_on_the_nose():
    """The light-rail vehicle's wheel (S1002, 0.33 m) centred over the #9
    crossover's first nose: once it is on the nose (tip + 0.1 .. 0.4 m), its rigid
    height bends downward over any 0.03 m by no more than the measured UK crossing's
    path does (4.8 mrad, the largest convex bend of its band -4..+4 mm, C:
    ``benchmarks/crossing_transfer.py measure uk_56e1_r245_1_9_25 through nose_tip
    0.46``).  Before the planed crown, 8.6 mrad at tip + 0.115 m (the fillet cap letting
    go): at 30-50 km/h a 0.03 m bend of 8.6 mrad is a downward curvature V^2 kappa of
    20-55 m/s^2, which the empty car's wheels could not follow (wheel lift and landing
    impacts at tip + 0.11-0.18 m in every run of the light-rail crossover study).  With
    the derived transfer (wing raise and nose height in the entry, hand-over at tip +
    0.125 m) the wing's release lies in this window: 3.95 mrad at tip + 0.14 m (C), where
    the bound was 3 mrad for the wheel already on the nose."""
    wheel = make_wheel(get_profile("S1002"), 0.33)
    ws = Wheelset(wheel, wheel)
    r = turnout("lrt_crossover_9_r180").route("crossover")
    tip = r.key_points["nose_tip_1"]
    ss = np.arange(tip + 0.06, tip + 0.40, 0.005)
    z = np.array([solve_rigid(ws, r.section(float(s)), [0.0], check_clearance=False).zc[0]
                  for s in ss])
    sl = np.gradient(z, ss)
    d = sl[6:] - sl[:-6]
    i = int(np.argmin(d))
    assert d[i] >= -4.8e-3, (float(ss[i + 3] - tip), float(d[i]))
