"""The creepages see each wheel's own rolling radius at the wheelset's own roll.

The contact tables hold each candidate's contact point (``F_Y``, ``F_Z``) for the
rigid wheelset at the table's roll at that shift.  On a flexible track the two
sides are looked up at different shifts (the rails deflect apart) and the
wheelset's roll is its own, not the table's: the contact point relative to the
wheelset centre (:func:`simcore.dynamics.kernels._get_contact_point`) is then
taken at the wheelset's roll, so that a free-rolling wheel's longitudinal
creepage is ``(V - omega r) / V`` with ``r`` its rolling radius, whatever the
table's roll.  Taken at the table's roll (before issue 8's fix) the point was
``A (roll_table - roll)`` [m] too low or high (``A`` its distance along the axle):
at 7.8 mm shift on the plain S1002 / 60E1 1:40 table, where the table's roll is
8.3 mrad, the wheel opposite the flanging one rolled on 466.0 mm instead of
459.7 mm in the creepages; with a 1.6 mm gauge spread under a flanging
wheelset that reversed its steering (the container wagon stayed crabbed in
flange contact on straight track after a curve on the moving tracks).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from simcore.contact.track_tables import F_C, F_DELTA, F_LAT, F_R, F_Y, F_YW, F_Z
from simcore.dynamics import kernels as kn
from tests.dynamics.conftest import plain_tables


def _candidates(tab, side: int, y: float):
    """(fields, table roll [rad], table centre height [m]) at the grid shift nearest ``y``."""
    j = int(np.argmin(np.abs(tab.y - y)))
    f = tab.fields[side, 0, j].astype(float)
    ok = np.isfinite(f[:, F_C]) & (f[:, F_C] > 0) & (f[:, F_LAT] < 0.5)
    return f[ok], float(tab.roll[0, j]), float(tab.zc[0, j]), float(tab.y[j])


def test_the_table_point_is_the_wheel_point_at_the_table_roll():
    """At the table's own roll the point is the table's (the formula agrees with
    the table construction), so the rigid track's contact at its table pose is
    unchanged."""
    tab = plain_tables()
    a0 = float(tab.a0)
    for y in (0.0, 0.004, 0.0064, 0.0078):
        for side in (0, 1):
            sg = 1.0 if side == 0 else -1.0
            f, roll_t, zc, yj = _candidates(tab, side, y)
            for k in range(f.shape[0]):
                _, ry, rz, rr = kn._get_contact_point(f, k, False, math.tan(f[k, F_DELTA]), a0, 0.0,
                                                      sg * roll_t, 0.0)
                # (the table's fields are float32: 0.46 m to about 3e-8 m)
                assert ry == pytest.approx(f[k, F_Y] - sg * yj, abs=1e-7)
                assert rz == pytest.approx(f[k, F_Z] - zc, abs=1e-7)
                assert rr == f[k, F_R]


@pytest.mark.parametrize("roll", [0.0, 0.4e-3, -2e-3])
def test_free_rolling_creepage_uses_the_wheel_radius_at_any_roll(roll):
    """A wheelset that does not yaw, translate or roll about its axle rate: each
    candidate's longitudinal creepage is ``(V - omega r) / V`` to round-off at
    a roll other than the table's (8.3 mrad at 7.8 mm: the right wheel's points,
    which sit 6 mm off in height at the table's roll)."""
    tab = plain_tables()
    a0 = float(tab.a0)
    V = 13.9
    omega = V / 0.46
    f, roll_t, zc, yj = _candidates(tab, 1, 0.0078)
    assert roll_t > 5e-3    # the case: the table's roll far from the wheelset's
    sg = -1.0
    roll_s = sg * roll
    Ox, Oy, Oz, vx0, sin_yaw = kn._get_wheel_rotation(np.zeros((1, 6)), 0, V, omega, 0.0,
                                                      sg * yj, 0.0, 0.0, roll_s, 0.0)
    assert f.shape[0] >= 1
    for k in range(f.shape[0]):
        delta = f[k, F_DELTA]
        rx, ry, rz, rr = kn._get_contact_point(f, k, False, math.tan(delta), a0, 0.0, roll_s,
                                               sin_yaw)
        xi, _, _ = kn._get_creepages(V, Ox, Oy, Oz, vx0, 0.0, 0.0, rx, ry, rz,
                                     math.cos(delta), math.sin(delta))
        assert xi == pytest.approx((V - omega * rr) / V, abs=1e-12), (k, f[k, F_YW])
        # the old point (the table's, at its own roll) is off by A (roll_t - roll)
        rz_table = f[k, F_Z] - zc
        assert abs(rz_table - rz) > 4e-3
