"""Tests of simcore.turnout.slices: CONTACT slice files, the slice list format,
interpolation between slices, modifications and bad inputs.

Reference values (UK crossing 56E1-R245-1:9.25 of the S&C benchmark
[Vollebregt2023], C, measured from its slice files: `uk_crossing.slcs` from
the CONTACT distribution [CONTACT2025], `testbank/profiles/`): actual nose
tip about 0.13 m past the theoretical crossing point with 11..15 mm width at
14 mm depth; nose top 12.2 mm below the top-of-rail plane at the tip; wing
raised 3.35 mm between u = 0.01 and
0.62 m; nose-wing flangeway 41.3 mm; check-rail flangeway 41.0 mm over
|u| <= 0.6 m and 66 mm at the ends; check gauge about 1394 mm; 148 crossing
slices (the header of ``uk_crossing.slcs``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from simcore.turnout.errors import TurnoutError
from simcore.turnout.interpolate import arc_length
from simcore.turnout.sections import part_gauge_point, placed_points, running_surface_gaps
from simcore.turnout.slices import (
    _SetGeometry,
    read_section_positions,
    read_slcs,
    read_slice_list,
    write_slice_list,
)


def level_crossings(part, level=-0.014):
    """Side-frame Y where a part's placed outline crosses Z = level."""
    Y, Z = placed_points(part)
    out = []
    for i in range(len(Y) - 1):
        if (Z[i] - level) * (Z[i + 1] - level) < 0:
            t = (level - Z[i]) / (Z[i + 1] - Z[i])
            out.append(Y[i] + t * (Y[i + 1] - Y[i]))
    return np.array(out)


@pytest.fixture(scope="module")
def uk(build, sc_dir):
    return build("uk_56e1_r245_1_9_25").route("through")


def at_u(route, u):
    return route.section(u + 75.0)


def test_uk_loads_all_slices(build, sc_dir):
    t = build("uk_56e1_r245_1_9_25")
    sec = t.model.sections
    crossing = sec.sides["right"].sets[0]
    assert len(crossing.slices) == 148
    assert crossing.slices[0].s == -75.0 and crossing.slices[-1].s == 50.0
    assert len(sec.sides["left"].sets[1].slices) == 31       # check rail
    assert len(sec.sides["left"].sets[0].slices) == 6        # opposite stock rail
    assert t.route().length == pytest.approx(125.0)


def test_uk_nose_tip_width_and_height(uk):
    tip = uk.key_points["nose_tip"] - 75.0
    assert 0.11 <= tip <= 0.15
    tr = at_u(uk, 0.134)
    nose = next(p for p in tr.right.parts if p.name == "nose")
    y = level_crossings(nose)
    width = y.max() - y.min()
    assert 0.011 <= width <= 0.015
    # nose top 12.2 mm down at the actual tip (not "below the wing":
    # the slices put it 12.2 mm below the top-of-rail plane, the raised wing 3.35 mm up)
    ztop = {p.name: placed_points(p)[1].max() for p in tr.right.parts}
    assert ztop["nose"] == pytest.approx(-0.0122, abs=0.0003)
    assert ztop["wing"] == pytest.approx(0.00335, abs=0.0001)
    # then rising about 1:66 for widths 19..42 mm (u = 0.2 .. 0.4 m)
    z2, z4 = (max(placed_points(p)[1].max() for p in at_u(uk, u).right.parts
                  if p.name == "nose") for u in (0.2, 0.4))
    assert 0.2 / (z4 - z2) == pytest.approx(66.0, rel=0.15)
    # the nose's running edge is on the gauge line 14 mm below the top of rail
    tr = at_u(uk, 0.3)
    nose = next(p for p in tr.right.parts if p.name == "nose")
    assert level_crossings(nose).min() == pytest.approx(0.7175, abs=2e-4)


def test_uk_flangeways_and_check_gauge(uk):
    for u in (0.2, 0.3, 0.45, 0.6):
        tr = at_u(uk, u)
        nose = next(p for p in tr.right.parts if p.name == "nose")
        wing = next(p for p in tr.right.parts if p.name == "wing")
        fw = level_crossings(wing).min() - level_crossings(nose).max()
        assert fw == pytest.approx(0.0413, abs=0.0005)
        assert placed_points(wing)[1].max() == pytest.approx(0.00335, abs=1e-4)
    for u in (-0.6, -0.3, 0.0, 0.3, 0.6):
        tr = at_u(uk, u)
        check = next(p for p in tr.left.parts if p.name == "check")
        assert check.search == "lateral"
        rail = next(p for p in tr.left.parts if p.name == "rail")
        fw = part_gauge_point(rail) - level_crossings(check).max()
        assert fw == pytest.approx(0.0410, abs=0.0002)
        if u >= 0.2:
            nose = next(p for p in tr.right.parts if p.name == "nose")
            check_gauge = level_crossings(nose).min() + level_crossings(check).max()
            assert check_gauge == pytest.approx(1.394, abs=0.0005)
    for u in (-2.897, 2.793):
        tr = at_u(uk, u)
        check = next(p for p in tr.left.parts if p.name == "check")
        rail = next(p for p in tr.left.parts if p.name == "rail")
        assert part_gauge_point(rail) - level_crossings(check).max() == pytest.approx(
            0.066, abs=0.001)
    assert not [p for p in at_u(uk, -3.5).left.parts if p.name == "check"]


def test_uk_running_surface(uk, wheelset):
    from simcore.contact.geometry import min_vertical_gap, side_geometry

    ys = np.linspace(-0.005, 0.005, 5)
    plain = {}
    tr0 = at_u(uk, -50.0)
    for side in ("left", "right"):
        sg = side_geometry(wheelset, tr0, side)
        plain[side] = min_vertical_gap(sg, ys if side == "left" else -ys, 0 * ys, 0 * ys)[0]
    for u in np.concatenate([np.linspace(-1.0, 2.5, 36), [-70.0, -0.47, 10.0, 49.0]]):
        tr = at_u(uk, u)
        half = 0.5 * tr.gauge
        for side in ("left", "right"):
            sg = side_geometry(wheelset, tr, side)
            h = min_vertical_gap(sg, ys if side == "left" else -ys, 0 * ys, 0 * ys)[0]
            assert np.all(np.isfinite(h))
            assert np.max(h - plain[side]) < 0.004, (u, side)
            parts = [p for p in tr.side(side).parts if p.search == "vertical"]
            for a, b in running_surface_gaps(tr.side(side), half + 0.003, half + 0.150):
                if a > half + 0.060:
                    continue
                assert any(abs(float(p.surface.y[np.isfinite(p.surface.z)][0]) - b) < 0.5e-3
                           for p in parts), (u, side, a, b)
                assert b - a < 0.075


def test_uk_worn_nose_options(build, sc_dir):
    nominal = build("uk_56e1_r245_1_9_25").route()
    worn = build("uk_56e1_r245_1_9_25", "worn_nose").route()
    assert worn.key_points["nose_tip"] == pytest.approx(nominal.key_points["nose_tip"] + 0.1)
    s = 75.4
    zn = max(placed_points(p)[1].max() for p in nominal.section(s).right.parts
             if p.name == "nose")
    zw = max(placed_points(p)[1].max() for p in worn.section(s).right.parts if p.name == "nose")
    assert zn - zw > 0.0025
    # wing rail not moved ([Doulgerakis2013]: only the nose profiles are delayed)
    wn = next(p for p in nominal.section(s).right.parts if p.name == "wing")
    ww = next(p for p in worn.section(s).right.parts if p.name == "wing")
    assert np.array_equal(wn.surface.z, ww.surface.z, equal_nan=True)


def test_contact_features_align(sc_dir):
    ss = read_slcs(sc_dir / "cross+wing.slcs")
    assert len(ss.slices) == 21 and ss.slices[1].s == pytest.approx(0.020)
    g = _SetGeometry(ss)
    shapes, _ = g.at(0.010)
    pts = np.concatenate([np.column_stack([y, z]) for _, y, z in shapes])
    for k in (3, 4, 7):
        ends = []
        for sl in ss.slices[:2]:
            s = arc_length(sl.profile.y, sl.profile.z)
            f = sl.features[k]
            ends.append([np.interp(f, s, sl.profile.y), np.interp(f, s, sl.profile.z)])
        mid = 0.5 * (np.array(ends[0]) + np.array(ends[1]))
        assert np.min(np.hypot(*(pts - mid).T)) < 1e-9, k


def test_interrupted_parts(sc_dir):
    ss = read_slcs(sc_dir / "uk_interrupt_v2.slcs")
    g = _SetGeometry(ss)
    before, _ = g.at(0.10)
    after, _ = g.at(0.12)
    assert len(before) == 1 and len(after) == 2
    # the wing keeps its identity (track id = first CONTACT feature part it holds)
    assert before[0][0] in [a[0] for a in after]


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_slice_list_round_trip(build, tmp_path, fmt):
    r = build("vampire_1_9_r190").route("through")
    kp = r.key_points
    pos = [0.0, kp["switch_toe"] + 2.0, kp["knuckle"] + 0.1, kp["nose_tip"] + 0.2,
           kp["crossing_end"] + 1.0, r.length]
    path = write_slice_list(r, pos, tmp_path / f"slices.{fmt}")
    sec = read_slice_list(path)
    assert sec.length == pytest.approx(r.length)
    for s in pos:
        a = r.section(s)
        left, right = sec.base_section(s)
        for side, parts in (("left", left), ("right", right)):
            orig = a.side(side).parts
            assert sorted(p.name for p in orig) == sorted(p.name for p in parts)
            for po in orig:
                # same name, search and stiffness, and the same surface (the reader drops
                # repeated points, so the outlines agree up to duplicates)
                match = [p for p in parts if p.name == po.name and p.search == po.search
                         and p.surface.y0 == pytest.approx(po.surface.y0, abs=1e-9)
                         and p.surface.n == po.surface.n
                         and np.allclose(p.surface.z, po.surface.z, atol=1e-9,
                                         equal_nan=True)]
                assert match, (s, side, po.name)
                assert match[0].support_stiffness_factor == po.support_stiffness_factor


def _write_prof(path, y0=0.0):
    from simcore.profiles.formats import write_profile
    from simcore.turnout.sections import head

    h = head("60E1")
    write_profile(h.profile.with_points(h.profile.y - h.gauge_y + y0, h.profile.z), path)


def _slcs(tmp_path, body, nslc=2, feat="0 0 0"):
    (tmp_path / "p").mkdir(exist_ok=True)
    for i in range(3):
        _write_prof(tmp_path / "p" / f"r{i}.csv")
    text = f"% test\n 0.0  1000.0  U_OFFSET U_SCALE\n {nslc}  NSLC\n {feat}  NFEAT\n 1 U_INTPOL\n" \
        + body
    f = tmp_path / "t.slcs"
    f.write_text(text)
    return f


def test_bad_slice_files(tmp_path):
    orient = {"vertical": "up", "lateral": "field", "origin": "keep"}
    ok = _slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/r1.csv'\n")
    assert len(read_slcs(ok, orientation=orient).slices) == 2
    with pytest.raises(TurnoutError, match="does not exist") as e:
        read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/missing.csv'\n"), orientation=orient)
    assert e.value.line == 7
    with pytest.raises(TurnoutError, match="increase") as e:
        read_slcs(_slcs(tmp_path, " 1.0 'p/r0.csv'\n 0.5 'p/r1.csv'\n"), orientation=orient)
    assert e.value.line == 7
    with pytest.raises(TurnoutError, match="ends before"):
        read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n", nslc=3), orientation=orient)
    with pytest.raises(TurnoutError, match="cannot read slice 2") as e:
        read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n abc 'p/r1.csv'\n"), orientation=orient)
    assert e.value.line == 7
    with pytest.raises(TurnoutError, match="NFEAT") as e:
        read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n", nslc=1, feat="x 0 0"), orientation=orient)
    assert e.value.line == 4
    with pytest.raises(TurnoutError, match="unexpected line"):
        read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/r1.csv'\n 2.0 'p/r2.csv'\n"),
                  orientation=orient)
    with pytest.raises(TurnoutError, match="not found"):
        read_slcs(tmp_path / "nothere.slcs")


def test_profiles_that_miss_the_track(tmp_path):
    from simcore.turnout.slices import SlicedSections, SlicedSide

    orient = {"vertical": "up", "lateral": "field", "origin": "keep"}
    ss = read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/r1.csv'\n"), orientation=orient)
    SlicedSections(SlicedSide((ss,)), SlicedSide((ss,)))  # fine
    with pytest.raises(TurnoutError, match="does not overlap the track"):
        SlicedSections(SlicedSide((ss,), lateral_offset=2.0), SlicedSide((ss,)))
    with pytest.raises(TurnoutError, match="upside down"):
        down = read_slcs(_slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/r1.csv'\n"),
                         orientation={"vertical": "down", "lateral": "field", "origin": "keep"})
        SlicedSections(SlicedSide((down,)), SlicedSide((ss,)))


def test_bad_slice_lists(tmp_path):
    _write_prof(tmp_path / "a.csv")
    good = "side,part,s,profile\nleft,rail,0.0,a.csv\nright,rail,0.0,a.csv\n" \
           "left,rail,5.0,a.csv\nright,rail,5.0,a.csv\n"
    (tmp_path / "ok.csv").write_text(good)
    assert read_slice_list(tmp_path / "ok.csv").length == pytest.approx(5.0)
    cases = {
        "side,part,s\nleft,rail,0\n": "header needs",
        "side,part,s,profile\nup,rail,0,a.csv\n": "side must be",
        "side,part,s,profile\nleft,rail,zero,a.csv\n": "s must be a number",
        "side,part,s,profile\nleft,rail,0,a.csv\nleft,rail,0,a.csv\nright,rail,0,a.csv\n":
            "same position",
        "side,part,s,profile\nleft,rail,0,b.csv\nright,rail,0,a.csv\n": "does not exist",
        "side,part,s,profile\nleft,rail,0,a.csv\n": "no right-side",
        "side,part,s,profile\nleft,rail,0,a.csv,extra\n": "columns",
    }
    for k, (text, msg) in enumerate(cases.items()):
        f = tmp_path / f"bad{k}.csv"
        f.write_text(text)
        with pytest.raises(TurnoutError, match=msg):
            read_slice_list(f)
    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"format": "nope", "slices": []}))
    with pytest.raises(TurnoutError, match="format"):
        read_slice_list(f)
    f.write_text("{not json")
    with pytest.raises(TurnoutError, match="JSON") as e:
        read_slice_list(f)
    assert e.value.line == 1


def test_section_position_reader(sc_dir, tmp_path):
    ss = read_section_positions(sc_dir / "uk_crossing" / "SectionPositionCheckRail_Thr.txt",
                                name="check", search="lateral")
    assert len(ss.slices) == 31 and ss.slices[0].s == pytest.approx(-2.897)
    bad = tmp_path / "SectionPositionX.txt"
    bad.write_text("1 0.0\n2 oops\n")
    with pytest.raises(TurnoutError) as e:
        read_section_positions(bad)
    assert e.value.line == 2


CONTACT_SLICE_FILES = ["cross+wing.slcs", "cross+wing_extd.slcs", "cross_nose.slcs",
                       "uk_crossing.slcs", "uk_interrupt_v2.slcs", "wing_rail.slcs"]


@pytest.mark.parametrize("name", CONTACT_SLICE_FILES)
def test_every_contact_example_slice_file_is_accepted(sc_dir, name):
    from simcore.turnout.slices import SlicedSections, SlicedSide

    ss = read_slcs(sc_dir / name)
    assert ss.interpolation == "spline"  # all six say U_INTPOL = 1
    sec = SlicedSections(SlicedSide((ss,)), SlicedSide((ss,)))
    mid = 0.5 * sec.length
    left, _right = sec._build_section(mid)
    assert left


def _cubic_slices(tmp_path, positions, lift):
    """Slices of a 60E1 head lifted by lift(s) [m] (z up)."""
    from simcore.profiles.formats import write_profile
    from simcore.turnout.sections import head

    h = head("60E1")
    (tmp_path / "c").mkdir(exist_ok=True)
    body = ""
    for i, s in enumerate(positions):
        write_profile(h.profile.with_points(h.profile.y - h.gauge_y, h.profile.z + lift(s)),
                      tmp_path / "c" / f"s{i}.csv")
        body += f" {s * 1e3:.6f} 'c/s{i}.csv'\n"
    text = (f"% cubic lift\n 0.0 1.0 U_OFFSET U_SCALE\n {len(positions)} NSLC\n 0 0 0 NFEAT\n"
            f" 1 U_INTPOL\n{body}")
    f = tmp_path / "cubic.slcs"
    f.write_text(text)
    return f


def test_spline_interpolation_follows_a_cubic_height_exactly(tmp_path):
    # about evenly spaced slices: a not-a-knot cubic spline reproduces a cubic, linear does not
    positions = np.array([0.0, 0.1, 0.25, 0.4, 0.5, 0.7])
    lift = lambda s: 2e-3 * (s / 0.7) ** 3 - 1e-3 * (s / 0.7) ** 2
    orient = {"vertical": "up", "lateral": "field", "origin": "keep"}
    ss = read_slcs(_cubic_slices(tmp_path, positions, lift), orientation=orient)
    from dataclasses import replace

    top0 = float(ss.slices[0].profile.z.max() - lift(0.0))
    worst = {}
    for mode in ("spline", "linear"):
        g = _SetGeometry(replace(ss, interpolation=mode))
        errs = []
        for s in (0.05, 0.18, 0.33, 0.45, 0.61):
            (shape,), _ = g.at(s)
            errs.append(abs(float(shape[2].max()) - top0 - lift(s)))
        worst[mode] = max(errs)
    assert worst["spline"] < 1e-8
    assert worst["linear"] > 5e-5  # measured 84 um
    # at a slice the slice itself
    g = _SetGeometry(ss)
    (shape,), _ = g.at(0.25)
    assert float(shape[2].max()) == pytest.approx(top0 + lift(0.25), abs=1e-12)


def test_spline_interpolation_has_no_overshoot_next_to_dense_slices(tmp_path):
    # slices 24 m apart next to slices 0.03 m apart, the height changing only in the dense
    # ones (as in the UK crossing's file): between the sparse slices the rail stays level
    positions = np.array([-48.0, -24.0, 0.0, 0.03, 0.06, 0.1])
    lift = lambda s: 0.0 if s <= 0 else 2e-3 * s / 0.1
    orient = {"vertical": "up", "lateral": "field", "origin": "keep"}
    ss = read_slcs(_cubic_slices(tmp_path, positions, lift), orientation=orient)
    top0 = float(ss.slices[0].profile.z.max())
    g = _SetGeometry(ss)
    for s in np.linspace(-47.0, -0.5, 12):
        (shape,), _ = g.at(float(s))
        assert float(shape[2].max()) == pytest.approx(top0, abs=1e-9)
    for s in (0.01, 0.045, 0.08):
        (shape,), _ = g.at(s)
        assert top0 - 1e-9 <= float(shape[2].max()) <= top0 + 2e-3 + 1e-9


def test_slice_file_interpolation_setting_is_kept(tmp_path):
    orient = {"vertical": "up", "lateral": "field", "origin": "keep"}
    f = _slcs(tmp_path, " 0.0 'p/r0.csv'\n 1.0 'p/r1.csv'\n")
    assert read_slcs(f, orientation=orient).interpolation == "spline"
    f.write_text(f.read_text().replace(" 1 U_INTPOL", " 2 U_INTPOL"))
    assert read_slcs(f, orientation=orient).interpolation == "approximate"


def test_uk_interpolated_tops_do_not_dip_below_both_neighbouring_slices(build, sc_dir):
    # between two measured slices the interpolated part may not invent a hollow: its
    # top at the interval's midpoint stays within 0.05 mm of the lower slice top
    # (measured before a fix: 0.38 mm on the nose, 0.16 and 0.55 mm on the rail)
    t = build("uk_56e1_r245_1_9_25")
    route = t.route("through")
    us = [sl.s for sl in t.model.sections.sides["right"].sets[0].slices]

    def tops(s):
        return {p.name: placed_points(p)[1].max() for p in route.section(s).right.parts}

    dips = []
    for ua, ub in zip(us[:-1], us[1:]):
        a, b = ua + 75.0, ub + 75.0
        ta, tb, tm = tops(a + 1e-6), tops(b - 1e-6), tops(0.5 * (a + b))
        for name, z in tm.items():
            if name in ta and name in tb and min(ta[name], tb[name]) - z > 5e-5:
                dips.append((ua, ub, name, min(ta[name], tb[name]) - z))
    assert dips == []
