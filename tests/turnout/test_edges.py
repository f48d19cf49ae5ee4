"""Rail edges as rails are made: bounded convex curvature, movable-nose heights,
worn-nose continuity (issue 8, item 1).

Reference values are geometric, not fitted: the head's smallest radius (the
13 mm gauge corner of 60E1/CN60/49E1 [EN13674]); the nose-top fillet of
0.8 x 13 mm; the movable-nose rule (level, with zero slope, by 30 mm width).
"""

from __future__ import annotations

import numpy as np
import pytest

from simcore.profiles.profile import Profile
from simcore.profiles.surface import make_surface
from simcore.turnout.catalogue import get_turnout
from simcore.turnout.design import DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION, TurnoutDesign
from simcore.turnout.sections import (
    MAX_FILLET_LOWERING,
    NOSE_CORNER_RADIUS,
    NOSE_CROWN_HALF_SPAN,
    SURFACE_STEP,
    head,
    nose_crown,
    nose_outline,
    nose_ridge_fillet,
    placed_points,
    upper_envelope,
)

from .conftest import turnout

#: Sharpest convex radius allowed on a running surface a wheel reaches [m]
#: (the bound the contact tables apply, RAIL_CONVEX_CURVATURE_MAX): the
#: spline through a fillet's tangent points overshoots 1/R by up to ~40 %, and
#: a switch rail's top ends where it is cut along the stock rail's gauge face
#: (an edge inside the union of the two, about 6 mm by the spline's end).
R_BOUND = 0.005
#: Surface slopes up to this are running surface (contact angle < 72 deg; the
#: S1002 flange flank is 70 deg); steeper points are flanks a wheel only meets
#: at its flange, where the head's own 13 mm corner is the limit.
SLOPE_MAX = 3.0
#: Deeper than this below the top-of-rail plane no wheel reaches (the S1002
#: flange is 28 mm high) [m]: the flank bottoms' spline ends are left out.
Z_REACH = 0.025


def _convex_max(part) -> float:
    s = part.surface
    k = s.curvature
    ok = np.isfinite(k) & (np.abs(s.dz) <= SLOPE_MAX) & (s.z >= -Z_REACH)
    return float(np.max(k[ok])) if ok.any() else 0.0


@pytest.mark.parametrize("rail", ["60E1", "CN60", "49E1"])
def test_nose_ridge_is_rounded_to_a_real_radius(rail):
    h = head(rail)
    assert h.min_radius == pytest.approx(0.013)
    for w in (0.012, 0.016, 0.020, 0.025, 0.030, 0.040, 0.050, 0.060):
        sharp = nose_outline(h, w, 1.0, top_radius=1e-6)
        y, z = nose_outline(h, w, 1.0)
        k = np.nanmax(make_surface(Profile("rail", y, z), step=SURFACE_STEP).curvature)
        fil = nose_ridge_fillet(h, w + 2.0 * h.gauge_y)
        assert fil is not None
        crown = nose_crown(h, w + 2.0 * h.gauge_y)
        # the fillet or the planed crown removes material only (within 1 um where
        # the crown's corner meets the mirrored flank, sampled on its own grid)
        assert np.all(z <= sharp[1] + 1e-6)
        if crown is None:
            r = fil[3]
            # the fillet lowers the top by at most MAX_FILLET_LOWERING
            assert sharp[1].max() - z.max() <= MAX_FILLET_LOWERING + 1e-6
            assert r >= 0.8 * h.min_radius - 1e-9
        else:
            # narrow noses (below the knee, 27-30 mm): a planed crown whose part is
            # raised so that its top lies top_lowering (the tangent at the knee, at
            # most MAX_FILLET_LOWERING) below the two heads' ridge; its sharpest
            # radius is the corners'
            assert w < 0.030
            # (the sharp ridge sampled on the 0.025 mm grid: within 10 um)
            assert sharp[1].max() - z.max() == pytest.approx(crown.planing, abs=1e-5)
            assert sharp[1].max() - (z.max() + crown.raise_) == pytest.approx(
                crown.top_lowering, abs=1e-5)
            assert 0.0 < crown.top_lowering <= MAX_FILLET_LOWERING
            assert crown.R == pytest.approx(0.8 * h.min_radius)
            r = crown.r_k
            assert r >= min(NOSE_CORNER_RADIUS, 0.5 * w - NOSE_CROWN_HALF_SPAN) - 1e-7
        # curvature within 50 % of 1/r (the spline at the tangent points), or the
        # head's own 13 mm corner
        assert k <= max(1.5 / r, 1.1 / h.min_radius)


@pytest.mark.parametrize("entry,route", [
    ("vampire_1_9_r190", "through"), ("vampire_1_9_r190", "diverging"),
    ("uic60_760_1_15", "through"), ("cn60_350_1_12", "diverging"),
    ("cn_no12_movable", "through"), ("lrt_crossover_9_r180", "crossover"),
])
def test_convex_curvature_bounded_on_every_section(entry, route):
    """Every vertical part of every section through switch and crossing: no convex
    radius below R_BOUND on its running surface (before: 0.03..0.3 mm at the nose)."""
    r = turnout(entry).route(route)
    kp = r.key_points
    pts = []
    for k, v in kp.items():
        if k.startswith("nose_tip"):
            pts += list(np.arange(v - 0.1, v + 0.8, 0.03))
        if k.startswith("switch_toe"):
            pts += list(np.arange(v - 0.2, v + 4.0, 0.4))
    worst = (0.0, None)
    for s in pts:
        tr = r.section(float(s))
        for side in (tr.left, tr.right):
            for p in side.parts:
                if p.search != "vertical":
                    continue
                k = _convex_max(p)
                if p.name == "nose" and p.profile.meta.get("nose_width", 1.0) < 0.025:
                    # narrow nose top: smaller fillet, and lowered out of reach
                    assert k <= 1.4 / 0.002
                    assert placed_points(p)[1].max() <= -0.0015
                    continue
                if k > worst[0]:
                    worst = (k, (round(float(s), 3), p.name))
    assert worst[0] <= 1.0 / R_BOUND, worst


def test_movable_nose_has_its_own_height_profile():
    fixed = TurnoutDesign(lead_radius=350.0, crossing_ratio=12.0)
    movable = TurnoutDesign(lead_radius=350.0, crossing_ratio=12.0, crossing_type="movable")
    assert movable.nose_height_table == list(DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION)
    assert fixed.nose_height_table != movable.nose_height_table
    t = np.array(DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION)
    # 1 mm at the tip, decaying monotonically and smoothly to 0 at 80 mm
    assert t[1, 0] == pytest.approx(0.012) and t[1, 1] == pytest.approx(0.001)
    assert t[-1, 0] == pytest.approx(0.080) and t[-1, 1] == pytest.approx(0.0, abs=1e-12)
    slopes = np.diff(t[1:, 1]) / np.diff(t[1:, 0])
    assert np.all(slopes < 0) and np.all(np.diff(slopes) > 0)   # convex: no crest
    # the catalogue's No. 12 movable nose uses it: at nose tip + 0.5 m (54 mm wide)
    # it is within 0.1 mm of the running level (the fixed-nose shape had 0.92 mm there)
    r = turnout("cn_no12_movable").route("through")
    tip = r.key_points["nose_tip"]
    nose = next(p for p in r.section(tip + 0.5).right.parts if p.name == "nose")
    assert nose.profile.meta["height_reduction"] < 1e-4


def _wheel_path(r, a, b, wheelset, step):
    from simcore.contact.geometry import solve_rigid

    ss = np.arange(a, b, step)
    z = np.array([solve_rigid(wheelset, r.section(float(s)), [0.0],
                              check_clearance=False).zc[0] for s in ss])
    return ss, z


def test_movable_nose_wheel_path_has_no_drop_to_fly_off(wheelset):
    """A centred wheelset's rigid height over the movable nose: at 200 km/h a wheel
    pressed down by its static load (about 6 g on its unsprung mass) must be able to
    follow every downward bend of its path.  Downward curvature x V^2 below 6 g
    (before: a 0.19 mm step at the tip, 1500 m/s^2, and a 0.78 mm fall onto the nose
    at tip + 0.42 m; now 32 m/s^2)."""
    r = turnout("cn_no12_movable").route("through")
    tip = r.key_points["nose_tip"]
    ss, z = _wheel_path(r, tip - 0.1, tip + 0.9, wheelset, 0.02)
    k = -(z[2:] - 2 * z[1:-1] + z[:-2]) / 0.02 ** 2       # downward bend > 0
    V = 200 / 3.6
    assert np.max(k) * V * V < 6 * 9.81, (np.max(k) * V * V, ss[1 + np.argmax(k)] - tip)


#: Bounds on the rigid path of a CRH2 wheelset (S1002 stand-in, radius 0.43 m) over the
#: movable nose at 200 km/h, shifted up to 2 mm either way: the dip below the plain-track
#: height [m] and the upward bend V^2 z'' [m/s^2] (the landing on the nose: with about
#: 1 t of unsprung mass per wheel, 100 m/s^2 is about 100 kN above the static load).
#: Before the movable wing raise (y = -2 / 0 / +2 mm): dips 0.340 / 0.328 / 0.326 mm and
#: bends 286 / 347 / 396 m/s^2, the wheel fell on the receding wing and landed on the nose
#: (it lifted at 200 km/h); with it: 0.081 / 0.034 / 0.033 mm and 50 / 68 / 66 m/s^2.
#: At y = -4 mm (toward the nose; the wheel's contact toward its flange root, where an
#: in-phase diameter difference pushes it) the dip is still 0.186 mm
#: (0.402 before), not bounded here.
MOVABLE_DIP_MAX = 0.1e-3
MOVABLE_LANDING_BEND_MAX = 120.0


def _movable_path_figures(r, y, step=0.01):
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), 0.43)
    ws = Wheelset(wheel, wheel)
    tip = r.key_points["nose_tip"]
    ss = np.arange(tip - 0.45, tip + 1.0, step)
    z = np.array([solve_rigid(ws, r.section(float(s)), [y], check_clearance=False).zc[0]
                  for s in ss])
    zs = np.convolve(z, np.ones(3) / 3.0, mode="valid")       # over 0.03 m
    bend = (zs[2:] - 2 * zs[1:-1] + zs[:-2]) / step ** 2 * (200 / 3.6) ** 2
    return float(z[0] - z.min()), float(bend.max()), float(ss[2 + int(np.argmax(bend))] - tip)


@pytest.mark.parametrize("y", [-0.002, 0.0, 0.002])
def test_movable_nose_wheel_path_has_no_dip_or_hard_landing(y):
    """The wing rail beside the movable nose is raised (``wing_raise="movable"``) so that
    the wheel does not fall on the receding wing and land on the nose: the rigid path of a
    wheelset shifted by ``y`` dips less than MOVABLE_DIP_MAX and bends upward by less than
    MOVABLE_LANDING_BEND_MAX at 200 km/h.  The same design without the raise fails both."""
    dip, bend, at = _movable_path_figures(turnout("cn_no12_movable").route("through"), y)
    assert dip < MOVABLE_DIP_MAX and bend < MOVABLE_LANDING_BEND_MAX, (dip, bend, at)
    if y == 0.0:
        old = get_turnout("cn_no12_movable", wing_raise=[]).route("through")
        dip0, bend0, at0 = _movable_path_figures(old, y)
        assert dip0 > 3 * MOVABLE_DIP_MAX and bend0 > MOVABLE_LANDING_BEND_MAX, (dip0, bend0)


def test_movable_wing_raise_is_continuous_and_scaled():
    """The movable wing raise starts at zero where the wing leaves the gauge line (V width
    -12 mm at 1:12: no step at the knuckle), ends at zero, and scales with the ratio."""
    d = TurnoutDesign(lead_radius=350.0, crossing_ratio=12.0, crossing_type="movable",
                      wing_raise="movable")
    t = np.array(d.wing_raise_table())
    assert t[0, 1] == 0.0 and t[-1, 1] == 0.0
    assert np.interp(-0.144, t[:, 0], t[:, 1]) == 0.0
    assert np.max(np.abs(np.diff(t[:, 1]) / np.diff(t[:, 0]))) < 0.01   # below 10 mm/m
    d18 = d.with_overrides(crossing_ratio=18.0)
    t18 = np.array(d18.wing_raise_table())
    assert t18[:, 0] == pytest.approx(t[:, 0] * 1.5)
    assert t18[:, 1] == pytest.approx(t[:, 1])


def test_worn_nose_blends_into_the_leg_rail():
    """The worn nose (2.5 mm lower) meets the through leg rail with no step > 0.1 mm
    (before: the whole 2.5 mm at the crossing end)."""
    r = turnout("uic60_760_1_15", "worn_nose").route("through")
    end = r.key_points["crossing_end"]
    yq = None
    tops = []
    for s in (end - 2e-4, end + 2e-4):
        tr = r.section(s)
        if yq is None:
            leg_y = 0.5 * tr.gauge + 0.030    # on the crown of the leg rail / nose
            yq = np.array([leg_y])
        tops.append(float(upper_envelope(tr.right, yq)[0]))
    assert abs(tops[0] - tops[1]) <= 1e-4, tops
    # still worn where the wheel lands: at least the 2.5 mm lower at nose tip + 0.5 m
    # (more: the worn nose also starts 0.1 m later, so it is narrower there)
    nominal = turnout("uic60_760_1_15").route("through")
    s = nominal.key_points["nose_tip"] + 0.5
    zw = upper_envelope(r.section(s).right, yq)[0]
    zn = upper_envelope(nominal.section(s).right, yq)[0]
    assert 0.0024 <= zn - zw <= 0.0035


@pytest.mark.parametrize("rail", ["60E1", "CN60", "49E1"])
def test_movable_nose_top_rises_smoothly_with_width(rail):
    """A movable nose's top against its width is concave from 14 to 60 mm (its
    slope only falls), with ridge radii of at least 1.8 mm and the full radius from
    30 mm.  So is a fixed nose's placed top (its planed crown, sections.nose_crown)."""
    h = head(rail)
    w = np.arange(0.014, 0.060, 0.0005)
    top = np.array([nose_outline(h, float(x), 1.0, smooth_lowering=True)[1].max() for x in w])
    slope = np.diff(top) / np.diff(w)
    assert np.all(slope > 0)
    assert np.max(np.diff(slope)) <= 1e-3 * slope.max(), (
        float(w[1 + np.argmax(np.diff(slope))]), np.round(slope, 3))
    for x in (0.012, 0.020, 0.030, 0.040):
        r = nose_ridge_fillet(h, x + 2.0 * h.gauge_y, smooth_lowering=True)[3]
        assert r >= (0.8 * h.min_radius - 1e-9 if x >= 0.030 else 0.0018), (x, r)
    # the fixed nose's placed top (its planed crown raised) is as smooth; with the
    # earlier hard cap on its fillet it bent upward where the cap let go (CN60: 0.16 ->
    # 0.26 -> 0.15 mm/mm around 23.5 mm), on main this fails
    fixed = np.array([_placed_top(h, float(x)) for x in w])
    fslope = np.diff(fixed) / np.diff(w)
    assert np.all(fslope > 0)
    assert np.max(np.diff(fslope)) <= 1e-3 * fslope.max(), (
        float(w[1 + np.argmax(np.diff(fslope))]), np.round(fslope, 3))


def _placed_top(h, w: float) -> float:
    """Top of a fixed nose of width ``w`` [m] as placed (outline raised by its crown)."""
    crown = nose_crown(h, w + 2.0 * h.gauge_y)
    return float(nose_outline(h, w, 1.0)[1].max()) + (crown.raise_ if crown else 0.0)


def test_movable_nose_off_centre_wheel_path_has_no_kink(wheelset):
    """The rigid height of a wheelset 4 mm toward the nose's side (right) over the
    first 0.35 m of the No. 12 movable nose, where it lands on the nose 20..25 mm
    wide: its downward bend x V^2 at 200 km/h stays below 400 m/s^2 (with the
    fixed-nose fillet cap: a 6.5 mm/m kink at nose tip + 0.13 m, 1500 m/s^2; now
    about 210; the remaining bend is the transfer from the wing rail, see
    docs/turnout-pass.md)."""
    from simcore.contact.geometry import solve_rigid

    r = turnout("cn_no12_movable").route("through")
    tip = r.key_points["nose_tip"]
    st = 0.01
    ss = np.arange(tip - 0.05, tip + 0.35, st)
    z = np.array([solve_rigid(wheelset, r.section(float(s)), [-0.004],
                              check_clearance=False).zc[0] for s in ss])
    k = -(z[2:] - 2 * z[1:-1] + z[:-2]) / st ** 2
    V = 200 / 3.6
    assert np.max(k) * V * V < 400.0, (np.max(k) * V * V, ss[1 + np.argmax(k)] - tip)


@pytest.mark.parametrize("route", ["diverging", "through"])
def test_wing_raise_has_no_step_at_the_knuckle(route):
    """With the UK crossing's wing raise (1.6 mm from 0.17 m before its knuckle,
    [CONTACT2025] slices) the closure rail and its wing carry the same raise at the
    knuckle: across it the rail top a wheel rides on changes by the same as without
    a raise, within 0.05 mm (before: plus the raise's full 1.6 mm, a step the rigid
    wheel path met at 80-90 mrad); and the raise is there, 1.6 mm, on both sides."""
    from simcore.turnout.catalogue import get_turnout

    side = "left" if route == "diverging" else "right"   # the rail that becomes the wing

    def tops(design):
        r = design.route(route)
        kn = r.key_points["knuckle"]
        out, names = [], []
        for s in (kn - 2e-3, kn + 2e-3):
            tr = r.section(s)
            ts = tr.side(side)
            yq = np.array([0.5 * tr.gauge + 0.020])   # the tread's contact band there
            out.append(float(upper_envelope(ts, yq)[0]))
            names.append(sorted(p.name for p in ts.parts))
        assert "closure" in names[0] and "wing" in names[1], names
        return np.array(out)

    plain = tops(get_turnout("vampire_1_9_r190"))
    raised = tops(get_turnout("vampire_1_9_r190", wing_raise="uk"))
    assert abs((raised[1] - raised[0]) - (plain[1] - plain[0])) < 5e-5, (plain, raised)
    assert np.all((raised - plain >= 0.0015) & (raised - plain <= 0.0017)), raised - plain


#: The straight-segment switch-rail height reduction ``cn_no12_movable`` had before the
#: trace-principle table (top width [m], reduction [m]); kept here as the old geometry the
#: switch-path test must reject.
OLD_NO12_SWITCH_HEIGHT_REDUCTION = [
    (0.0, 0.023), (0.005, 0.014), (0.01, 0.009), (0.02, 0.005), (0.03, 0.0026),
    (0.04, 0.0011), (0.05, 0.0003), (0.06, 0.0)]
#: Upward bend V^2 z'' [m/s^2] at 200 km/h allowed in the rigid wheel path where the
#: straight switch rail takes the wheel over from the curved stock rail (toe + 3 .. + 6.6 m;
#: C: the old corner gives 130..160, the smooth take-over 17..50 over y = -4..+4 mm).
SWITCH_TAKEOVER_BEND_MAX = 80.0


def _switch_path_bend(r, y, step=0.01):
    """Largest upward and downward bend V^2 z'' [m/s^2] at 200 km/h of the rigid path of a
    wheelset (S1002, radius 0.43 m, the CRH2 stand-in) shifted by ``y`` [m], 0.03 m mean,
    over the straight switch rail's take-over (switch toe + 3.0 .. + 6.6 m)."""
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), 0.43)
    ws = Wheelset(wheel, wheel)
    toe = r.key_points["switch_toe"]
    ss = np.arange(toe + 3.0, toe + 6.6, step)
    z = np.array([solve_rigid(ws, r.section(float(s)), [y], check_clearance=False).zc[0]
                  for s in ss])
    zs = np.convolve(z, np.ones(3) / 3.0, mode="valid")
    bend = (zs[2:] - 2 * zs[1:-1] + zs[:-2]) / step ** 2 * (200 / 3.6) ** 2
    return float(bend.max()), float(bend.min())


@pytest.mark.parametrize("y", [-0.004, 0.0, 0.004])
def test_no12_switch_takeover_has_no_corner(y):
    """The straight switch rail of ``cn_no12_movable`` takes the wheel over from the
    receding curved stock rail without a corner in the wheel path (its height reduction is
    derived by benchmarks/switch_height_reduction.py): the rigid path of a wheelset shifted
    by ``y`` bends by less than SWITCH_TAKEOVER_BEND_MAX at 200 km/h, up and down.  The old
    straight-segment table fails the bound (a corner of about 1 mrad at 40 mm top width)."""
    up, down = _switch_path_bend(turnout("cn_no12_movable").route("through"), y)
    assert up < SWITCH_TAKEOVER_BEND_MAX and -down < SWITCH_TAKEOVER_BEND_MAX, (up, down)
    if y == 0.0:
        old = get_turnout("cn_no12_movable",
                          switch_height_reduction=OLD_NO12_SWITCH_HEIGHT_REDUCTION)
        up0, _ = _switch_path_bend(old.route("through"), y)
        assert up0 > SWITCH_TAKEOVER_BEND_MAX, up0


def test_no12_switch_rail_is_below_the_wheel_before_takeover():
    """Before the take-over (top width under 39 mm) a centred wheelset rests on the curved
    stock rail alone: the straight switch rail is lowered below its tread (C, the trace
    principle: the switch rail approaches the wheel tangentially, it does not lift it
    early), and after 45 mm it alone carries the right wheel."""
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), 0.43)
    ws = Wheelset(wheel, wheel)
    r = turnout("cn_no12_movable").route("through")
    toe = r.key_points["switch_toe"]
    seen = set()
    for x in np.arange(0.5, 6.0, 0.25):
        sec = r.section(float(toe + x))
        q = solve_rigid(ws, sec, [0.0], check_clearance=False)
        c = q.right
        touching = [sec.right.parts[int(c.part[0][j])]
                    for j in np.where(c.valid[0] & (np.abs(c.gap[0]) < 1e-6))[0]]
        rails = {p.profile.meta.get("turnout_rail") for p in touching}
        w = max(p.profile.meta.get("switch_width", 0.0) for p in sec.right.parts)
        if w < 0.039:
            assert rails == {"curved_stock"}, (x, w, rails)
        elif w > 0.045:
            assert rails == {"straight_switch"}, (x, w, rails)
        seen |= rails
    assert seen == {"curved_stock", "straight_switch"}


#: Worst |z''| [1/m] allowed in the rigid wheel path over the straight switch rail's
#: take-over (top width 20 .. 85 mm) of the turnouts whose switch rail crosses the band of
#: the shifted wheelsets' stock-rail paths (C: the default straight-segment table gives
#: 0.018..0.043, the band tables 0.004..0.010 over y = -4..+4 mm).
SWITCH_BAND_CURVATURE_MAX = 0.015
#: The entries with a ``band_switch`` variant and the wheel radius [m] it was derived for
#: (benchmarks/switch_height_reduction.py band, see their provenance).
SWITCH_BAND_ENTRIES = {"vampire_1_9_r190": 0.46, "uic60_760_1_15": 0.46,
                       "cn60_350_1_12": 0.43}


def _switch_band_curvature(t, y, radius, step=0.01):
    """Worst |z''| [1/m] of the 0.03 m mean of the rigid path of an S1002 wheelset of
    ``radius`` [m] shifted by ``y`` [m], through route, where the straight switch rail's
    top width is 20 .. 85 mm."""
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), radius)
    ws = Wheelset(wheel, wheel)
    r = t.route("through")
    toe = r.key_points["switch_toe"]
    x = np.arange(0.0, 15.0, step)
    w = np.array([t.model.layout.switch_width("straight", toe + v) for v in x])
    ss = toe + x[(w >= 0.020) & (w <= 0.085)]
    z = np.array([solve_rigid(ws, r.section(float(s)), [y], check_clearance=False).zc[0]
                  for s in ss])
    zs = np.convolve(z, np.ones(3) / 3.0, mode="valid")
    return float(np.max(np.abs(zs[2:] - 2 * zs[1:-1] + zs[:-2])) / step ** 2)


@pytest.mark.slow
@pytest.mark.parametrize("entry", sorted(SWITCH_BAND_ENTRIES))
@pytest.mark.parametrize("y", [-0.004, 0.0, 0.004])
def test_switch_takeover_has_no_corner(entry, y):
    """The straight switch rail of the ``band_switch`` variant of these catalogue
    turnouts takes the wheel over from the receding curved stock rail without a corner in
    the wheel path: the rigid path of a wheelset shifted by ``y`` bends by less than
    SWITCH_BAND_CURVATURE_MAX.  The default straight-segment table (still the entries'
    default) fails the bound (its take-over is a corner)."""
    from simcore.turnout.design import DEFAULT_SWITCH_HEIGHT_REDUCTION

    radius = SWITCH_BAND_ENTRIES[entry]
    t = get_turnout(entry, "band_switch")
    assert ([tuple(p) for p in t.design.switch_height_reduction]
            != [tuple(p) for p in DEFAULT_SWITCH_HEIGHT_REDUCTION])
    c = _switch_band_curvature(t, y, radius)
    assert c < SWITCH_BAND_CURVATURE_MAX, c
    if y == 0.0:
        old = turnout(entry)
        assert ([tuple(p) for p in old.design.switch_height_reduction]
                == [tuple(p) for p in DEFAULT_SWITCH_HEIGHT_REDUCTION])
        c0 = _switch_band_curvature(old, y, radius)
        assert c0 > SWITCH_BAND_CURVATURE_MAX, c0
