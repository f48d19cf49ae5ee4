"""Elastic load sharing between patches (simcore.contact.elastic)."""

import numpy as np
import pytest

from simcore.constants import STEEL_E, STEEL_NU
from simcore.contact.elastic import solve_elastic, solve_wheel
from simcore.contact.geometry import solve_rigid

E, NU = STEEL_E, STEEL_NU


def test_vertical_balance(s1002_60e1_140):
    ws, tr = s1002_60e1_140
    y = np.linspace(-0.007, 0.007, 29)
    sol = solve_rigid(ws, tr, y)
    el = solve_elastic(sol, 1e4, 2.5e4, E, NU)
    for side, Q in (("left", 1e4), ("right", 2.5e4)):
        c = sol.side(side)
        es = el.side(side)
        Fz = np.sum(np.where(es.active, es.N * np.cos(c.contact_angle), 0.0), axis=1)
        np.testing.assert_allclose(Fz, Q, rtol=1e-9)
        assert np.all(es.approach > 0)


def test_hertz_power_law(s1002_60e1_140):
    """One patch: approach grows as Q^(2/3)."""
    ws, tr = s1002_60e1_140
    sol = solve_rigid(ws, tr, np.array([0.002]))
    D1 = solve_wheel(sol.left, np.array([1e4]), E, NU).approach[0]
    D8 = solve_wheel(sol.left, np.array([8e4]), E, NU).approach[0]
    assert D8 / D1 == pytest.approx(4.0, rel=1e-6)


def test_two_point_load_sharing(s1002_60e1_140):
    """Just past the rigid flange-root jump both the tread and the root carry load,
    and the share moves to the root as the shift grows."""
    ws, tr = s1002_60e1_140
    y = np.array([0.00495, 0.00505, 0.0052])
    sol = solve_rigid(ws, tr, y)
    es = solve_wheel(sol.left, np.full(3, 1e4), E, NU)
    c = sol.left
    root = es.active & (c.y_wheel < -0.026)
    tread = es.active & (c.y_wheel > -0.026)
    share = np.sum(np.where(root, es.N, 0), axis=1) / np.sum(es.N, axis=1)
    assert np.any(root[0]) or np.any(root[1])
    assert np.all(np.any(tread, axis=1)[:2])   # two patches on the wheel
    assert np.all(np.diff(share) > 0)


def test_more_load_merges_near_patches(s1002_60e1_140):
    """At y = 0 S1002/60E1 1:40 has a second minimum ~10 um away over a low ridge:
    under load the two interpenetration zones join and count as one patch."""
    ws, tr = s1002_60e1_140
    sol = solve_rigid(ws, tr, np.array([0.0]))
    light = solve_wheel(sol.left, np.array([1.0]), E, NU)
    heavy = solve_wheel(sol.left, np.array([1e5]), E, NU)
    assert light.active.sum() == 1
    assert heavy.active.sum() == 1
    c = sol.left
    assert np.sum(c.valid[0] & (c.gap[0] < 2e-5)) == 2  # two candidates, one patch


def test_negative_load_rejected(s1002_60e1_140):
    from simcore.errors import ContactError

    ws, tr = s1002_60e1_140
    sol = solve_rigid(ws, tr, np.array([0.0]))
    with pytest.raises(ContactError):
        solve_wheel(sol.left, np.array([-1.0]), E, NU)
