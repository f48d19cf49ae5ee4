"""Contact tables over lateral shift (simcore.contact.tables)."""

import numpy as np
import pytest

from simcore.contact.geometry import solve_rigid
from simcore.contact.tables import JUMP_TOLERANCE, build_contact_table
from simcore.errors import ContactError


@pytest.fixture(scope="module")
def table(s1002_60e1_140):
    ws, tr = s1002_60e1_140
    return build_contact_table(ws, tr, y_max=0.0095, n_y=381)


def test_lookup_at_grid_points_equals_direct_solution(table, s1002_60e1_140):
    ws, tr = s1002_60e1_140
    y = table.y[::19]
    zc, roll, _, _, left, right = table.lookup(y)
    direct = solve_rigid(ws, tr, y)
    np.testing.assert_allclose(zc, direct.zc, atol=1e-12)
    np.testing.assert_allclose(roll, direct.roll, atol=1e-12)
    for tab, dc in ((left, direct.left), (right, direct.right)):
        g_tab = np.min(np.where(tab.valid, tab.gap, np.inf), axis=1)
        g_dir = np.min(np.where(dc.valid, dc.gap, np.inf), axis=1)
        np.testing.assert_allclose(g_tab, g_dir, atol=1e-12)
        # same set of contact positions on the wheel (continued candidates,
        # marked by ridge 0, are extra in the table)
        for p in range(y.size):
            a = np.sort(tab.y_wheel[p][tab.valid[p] & (tab.ridge[p] != 0)])
            b = np.sort(dc.y_wheel[p][dc.valid[p]])
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_slots_track_contacts(table):
    """A slot keeps one physical contact: its wheel position never jumps by
    more than the tracking tolerance between neighbouring valid rows."""
    for c in (table.left, table.right):
        for k in range(c.valid.shape[1]):
            both = c.valid[:-1, k] & c.valid[1:, k]
            dS = np.abs(np.diff(c.y_wheel[:, k]))[both]
            assert np.all(dS <= JUMP_TOLERANCE)


def test_continuity_except_at_genuine_jumps(table, s1002_60e1_140):
    """Between grid points the interpolated touching contact varies smoothly.
    Where it jumps, the exact geometry jumps too: solving directly on a fine
    grid inside that table cell, the contact position leaps by more than a
    millimetre within one fine step (0.1 um of lateral shift)."""
    ws, tr = s1002_60e1_140
    yq = np.linspace(table.y[0], table.y[-1], 3001)
    zc, roll, _, _, left, right = table.lookup(yq)
    assert np.all(np.isfinite(zc)) and np.all(np.isfinite(roll))
    assert np.max(np.abs(np.diff(zc))) < 2e-4  # no jump in wheelset height
    n_jumps = 0
    dy = table.y[1] - table.y[0]
    for side, c in (("left", left), ("right", right)):
        k = np.argmin(np.where(c.valid, c.gap, np.inf), axis=1)
        S = c.y_wheel[np.arange(yq.size), k]
        assert np.all(np.isfinite(S))
        for j in np.flatnonzero(np.abs(np.diff(S)) > 1e-3):
            n_jumps += 1
            i = int(np.floor((yq[j] - table.y[0]) / dy + 1e-9))
            fine = np.linspace(table.y[i], table.y[i + 1], 501)
            sol = solve_rigid(ws, tr, fine)
            t = touching_S(sol.side(side))
            assert np.max(np.abs(np.diff(t))) > 1e-3
    assert n_jumps >= 4  # tread, flange root and flange flank jumps are there


def touching_S(c):
    k = np.argmin(np.where(c.valid & ~c.lateral, c.gap, np.inf), axis=1)
    return c.y_wheel[np.arange(k.size), k]


def test_jumps_are_bridged_by_continued_candidates(table):
    """Across the flange-flank jump (6.25..6.30 mm) the new contact is already in
    the table before the jump, with a gap falling to zero, so the elastic
    approach loads it gradually."""
    yq = np.linspace(0.0062, 0.0063, 21)
    _, _, _, _, left, _ = table.lookup(yq)
    flank = left.valid & (left.y_wheel < -0.0375)
    g = np.where(flank, left.gap, np.inf).min(axis=1)
    assert np.isfinite(g).all()          # the flank candidate exists throughout
    assert np.all(np.diff(g) <= 1e-12)   # and closes monotonically
    assert g[0] > 1e-4 and g[-1] < 1e-6


def test_lookup_outside_table_is_an_error(table):
    with pytest.raises(ContactError, match="outside the contact table"):
        table.lookup(np.array([0.02]))


def test_yaw_table(s1002_60e1_140):
    ws, tr = s1002_60e1_140
    tab = build_contact_table(ws, tr, y_max=0.004, n_y=41, yaw=np.linspace(-0.01, 0.01, 5))
    zc, roll, _, _, left, _ = tab.lookup(np.array([0.001]), yaw=np.array([0.005]))
    direct = solve_rigid(ws, tr, np.array([0.001]), np.array([0.005]))
    assert zc[0] == pytest.approx(direct.zc[0], abs=1e-9)
    assert roll[0] == pytest.approx(direct.roll[0], abs=1e-9)
