"""The faster rigid-contact path of the table build (issue 12, goal 3) against the
reference path, bit for bit (tolerance 0).

* ``_min_gap_no_yaw`` computes each wheel circle's lateral position and lowest point
  once per position for all rail parts; ``_min_gap_no_yaw_ref``
  (tests/contact/rigid_reference.py) is the former kernel that computed them again
  for every part.  The deepest gap and its lever must be
  the same bits.
* ``_min_gap_pruned`` (what ``min_vertical_gap`` uses) visits only the blocks of
  wheel circles whose lower bound can reach the deepest gap: the bits of
  ``_min_gap_no_yaw`` at every block size.
* ``rigid_roll`` is the roll of ``solve_rigid`` without the contact candidates (a
  table build task's warm-up section needs only its roll).
* The gap-field kernel visits only the wheel circles over the rail grid (bisection
  on the circles' increasing positions): the same bits as visiting every circle
  (the kernel with its bisection switched off).
* ``_local_minima_kernel`` (one pass per row) gives the indices of the former
  two-pass kernel (``_local_minima_ref``); the table build's gap fields find the
  same minima in their kernel and give, where asked, the ``Y`` a stored field holds.

Sections of the 1:9 R190 diverging route where the contact changes fastest: plain
track ahead of the turnout, the switch toe and the first metre of the switch rail
(stock and switch rail on one side), the crossing throat, the nose tip and just
behind it (wing and nose rail), rolls over the whole bracket.  Units: m, rad; y + left.
"""

from __future__ import annotations

import numpy as np
import pytest

import simcore.contact.geometry as G
import simcore.contact.track_tables as tt
from simcore.contact.geometry import (_circle_blocks, _min_gap_no_yaw, _min_gap_pruned,
                                      _packed_ranges, _packed_surfaces, rigid_roll,
                                      side_geometry, side_params, solve_rigid)
from simcore.contact.wheelset import Wheelset, make_wheel
from simcore.profiles.catalogue import get_profile
from tests.contact.rigid_reference import (_local_minima_ref, _min_gap_no_yaw_ref,
                                          _refined_minima_ref)

#: Lateral grid [m]: the [VAMPIRE-Turnout] pass's +-21.5 mm, coarser.
SHIFTS = np.linspace(-0.0215, 0.0215, 87)


@pytest.fixture(scope="module")
def route_and_wheelset():
    from simcore.turnout.catalogue import TurnoutChoice

    route = TurnoutChoice(catalogue="vampire_1_9_r190", route="diverging").build()
    w = make_wheel(get_profile("S1002"), 0.46)
    return route, Wheelset(w, w)


def _positions(route):
    kp = route.key_points
    toe, nose = kp["switch_toe"], kp["nose_tip"]
    return [20.0, toe - 0.05, toe + 0.05, toe + 0.3, toe + 1.0, nose - 0.3, nose - 0.05,
            nose + 0.02, nose + 0.3]


def test_min_gap_kernel_gives_the_reference_kernels_bits(route_and_wheelset):
    route, ws = route_and_wheelset
    rng = np.random.default_rng(12)
    for s in _positions(route):
        track = route.section(s)
        for side in ("left", "right"):
            sg = side_geometry(ws, track, side)
            packed = _packed_surfaces(sg)
            assert packed[0].size >= 1
            # the table's shifts at rolls over the whole Newton bracket (+-0.08 rad)
            y = np.repeat(SHIFTS, 5)
            phi = rng.uniform(-0.08, 0.08, y.size)
            ys, ph, _ = side_params(side, y, phi, np.zeros_like(y))
            ys, ph = np.ascontiguousarray(ys), np.ascontiguousarray(ph)
            h, d = np.empty(y.size), np.empty(y.size)
            h0, d0 = np.empty(y.size), np.empty(y.size)
            _min_gap_no_yaw(ys, ph, sg.circles.A, sg.circles.r, *packed, h, d)
            _min_gap_no_yaw_ref(ys, ph, sg.circles.A, sg.circles.r, *packed, h0, d0)
            assert np.isfinite(h0).mean() > 0.5      # mostly over a rail: a real test
            np.testing.assert_array_equal(h, h0, err_msg=f"s={s} {side}")
            np.testing.assert_array_equal(d, d0, err_msg=f"s={s} {side}")
            # the pruned kernel min_vertical_gap uses, at several block sizes
            for block in (G.MIN_GAP_BLOCK, 5, 64):
                hp, dp = np.empty(y.size), np.empty(y.size)
                _min_gap_pruned(ys, ph, sg.circles.A, sg.circles.r, *packed,
                                *_packed_ranges(sg), block, _circle_blocks(sg.circles, block),
                                hp, dp)
                np.testing.assert_array_equal(hp, h0, err_msg=f"s={s} {side} {block}")
                np.testing.assert_array_equal(dp, d0, err_msg=f"s={s} {side} {block}")
            # and on the rolls of the Newton's last steps (small, near the rigid roll)
            ph2 = np.ascontiguousarray(side_params(side, y, rng.uniform(-4e-3, 4e-3, y.size),
                                                   np.zeros_like(y))[1])
            h2, d2 = np.empty(y.size), np.empty(y.size)
            _min_gap_no_yaw(ys, ph2, sg.circles.A, sg.circles.r, *packed, h0, d0)
            h2, d2 = G.min_vertical_gap(sg, ys, ph2, np.zeros_like(ys))
            np.testing.assert_array_equal(h2, h0, err_msg=f"s={s} {side} small roll")
            np.testing.assert_array_equal(d2, d0, err_msg=f"s={s} {side} small roll")


def test_rigid_roll_is_the_roll_of_solve_rigid(route_and_wheelset):
    route, ws = route_and_wheelset
    last = None
    for s in _positions(route):
        track = route.section(s)
        sol = solve_rigid(ws, track, SHIFTS, check_clearance=False, roll_guess=last)
        roll = rigid_roll(ws, track, SHIFTS, roll_guess=last)
        np.testing.assert_array_equal(roll, sol.roll, err_msg=f"s={s}")
        last = sol.roll


def test_a_task_warmed_by_the_roll_alone_builds_the_same_section(route_and_wheelset):
    """A build task's first section after a section another task builds starts from
    that section's roll, now solved by rigid_roll: the same table as when the
    previous section was built in full first."""
    route, ws = route_and_wheelset
    toe = route.key_points["switch_toe"]
    sections = [(s, route.section(s)) for s in (toe + 0.3, toe + 0.6)]
    job = (ws, [t for _, t in sections], 0.0215, 87, 2.1e11, 0.28)
    warm = tt._build_chunk([1], 0, None, job)
    both = tt._build_chunk([0, 1], None, None, job)
    assert len(warm) == 1 and len(both) == 2
    for a, b in zip(warm[0], both[1]):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def _assert_same_minima(g, K=3, window=5e-3):
    g = np.ascontiguousarray(g)
    got = G._refined_minima(g, K, window, G.MERGE_RIDGE, G._local_minima(g, K, window))
    ref = _refined_minima_ref(np.ascontiguousarray(g), K, window)
    for name, a, b in zip(("idx", "t", "gap", "ridge"), got, ref):
        np.testing.assert_array_equal(a, b, err_msg=name)
    return ref[0]


def test_compiled_minima_give_the_array_forms_bits_on_the_route(route_and_wheelset,
                                                                monkeypatch):
    """The gap fields solve_rigid extracts its candidates from, vertical and lateral
    (check rail), at every test section."""
    route, ws = route_and_wheelset
    real = G.extract_candidates
    seen = []

    def spy(field, *a, **kw):
        seen.append(field.gap)
        return real(field, *a, **kw)

    monkeypatch.setattr(G, "extract_candidates", spy)
    for s in _positions(route):
        solve_rigid(ws, route.section(s), SHIFTS, check_clearance=False)
    assert len(seen) > 2 * len(_positions(route))   # two sides, switch and crossing parts
    n_minima = sum(int((_assert_same_minima(g) >= 0).sum()) for g in seen)
    assert n_minima > 2 * SHIFTS.size * len(_positions(route))


def test_compiled_minima_give_the_array_forms_bits_on_hard_fields():
    """Fields made to merge: ties, plateaus, minima a ridge below MERGE_RIDGE apart,
    rows without a minimum, inf runs, minima at the ends."""
    rng = np.random.default_rng(7)
    x = np.linspace(-1, 1, 400)
    rows = []
    for _ in range(300):
        g = 1e-3 * np.cos(rng.uniform(2, 40) * x + rng.uniform(0, 6)) + rng.uniform(0, 1e-3) * x**2
        g += rng.choice([0.0, 1e-7, 1e-6], size=x.size) * rng.integers(0, 2, x.size)
        g = np.round(g, rng.integers(5, 9))                      # ties and plateaus
        if rng.uniform() < 0.3:
            a = rng.integers(0, 400)
            g[a:a + rng.integers(1, 80)] = np.inf
        rows.append(g)
    rows.append(np.full(x.size, np.inf))
    rows.append(np.linspace(0, 1e-3, x.size))                  # minimum at the start
    rows.append(np.linspace(1e-3, 0, x.size))                  # and at the end
    g = np.array(rows)
    for K in (1, 2, 3, 5):
        for window in (5e-3, 1e-4):
            _assert_same_minima(g, K, window)
            np.testing.assert_array_equal(G._local_minima(g, K, window),
                                          _local_minima_ref(np.ascontiguousarray(g), K, window))


def test_table_gap_fields_give_the_full_fields_bits(route_and_wheelset):
    """The gap field as the table build computes it (circles over the rail grid only,
    no stored Y, minima found in the kernel) against the field of every circle."""
    route, ws = route_and_wheelset
    rng = np.random.default_rng(3)
    n_rows = 0
    for s in _positions(route):
        track = route.section(s)
        for side in ("left", "right"):
            sg = side_geometry(ws, track, side)
            y = np.repeat(SHIFTS, 3)
            phi = rng.uniform(-0.08, 0.08, y.size)
            zc = rng.uniform(-1e-3, 1e-3, y.size)
            ys, ph, _ = side_params(side, y, phi, np.zeros_like(y))
            ys, ph = np.ascontiguousarray(ys), np.ascontiguousarray(ph)
            c = sg.circles
            for part in sg.parts:
                if part.search != "vertical":
                    continue
                lean = G._vertical_gaps_no_yaw(c, part, ys, zc, ph, keep_Y=False)
                full = G._vertical_gaps_no_yaw(c, part, ys, zc, ph, keep_Y=True)
                # every circle visited: the bisection off (no step bound holds)
                srf = part.surface
                P, J = ys.size, c.A.size
                gap, Y = np.empty((P, J)), np.empty((P, J))
                G._gaps_no_yaw_kernel(ys, zc, ph, c.A, c.r, srf.y0, srf.dy, srf.z, gap, Y,
                                      np.empty(P), np.empty(P), np.full((0, 3), -1),
                                      G.GAP_WINDOW, 1.0, np.inf)
                assert np.isfinite(gap).any()
                n_rows += int(np.isfinite(gap).any(axis=1).sum())
                np.testing.assert_array_equal(lean.gap, gap, err_msg=f"s={s} {side}")
                np.testing.assert_array_equal(full.gap, gap)
                np.testing.assert_array_equal(full.Y, Y)
                rows = np.arange(P)[:, None]
                np.testing.assert_array_equal(lean.Y_at(rows, np.arange(J)[None, :]), Y)
                K, window, idx = lean.minima
                np.testing.assert_array_equal(idx, _local_minima_ref(gap, K, window))
    assert n_rows > 10 * SHIFTS.size      # fields over a rail: a real test
