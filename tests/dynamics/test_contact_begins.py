"""A contact that begins beside a continuing one (a second contact on the 1:9 R190
nose as it widens) enters the look-up faded in: the normal force of a wheelset
held still is continuous in ``s`` across the section interval's midpoint."""

from __future__ import annotations

import math

import numpy as np
import pytest

from simcore.contact.tables import JUMP_TOLERANCE
from simcore.contact.track_tables import (F_C, F_DELTA, F_GAP, F_LAT, F_LEVER, F_YW, NFIELD,
                                          build_track_tables)
from simcore.contact.wheelset import Wheelset, make_wheel
from simcore.dynamics.kernels import CANDIDATE_ROWS_PER_SLOT, lookup_faded
from simcore.profiles.catalogue import get_profile
from simcore.turnout.catalogue import get_turnout

#: The left wheel's shift relative to its rail [m] where the seed-000 rigid pass at
#: 5 km/h met the step (docs/turnout-pass.md "A contact that begins beside a
#: continuing one"); the table's lateral grid spacing there, 0.05 mm.
Y_SHIFT = 0.004356
#: The wheelset held this far [m] below the rigid height of the first section.
SINK = 1.5e-4


def _nose_tables():
    """Tables of the two sections 0.02 m apart (the crossing's spacing) at tip + 0.155
    and + 0.175 m on the diverging route's nose (left side): the second has a
    second nose contact 4.5 mm from the first on the wheel, the first has not."""
    # the transfer the situation was met on: the default nose height reduction and no
    # wing raise (the entry's derived transfer, benchmarks/crossing_transfer.py, moves
    # the nose contacts; the look-up is what is tested here)
    route = get_turnout("vampire_1_9_r190", wing_raise=[],
                        nose_height_reduction=None).route("diverging")
    tip = route.key_points["nose_tip"]
    sections = [(s, route.section(s)) for s in (tip + 0.15545, tip + 0.17545)]
    wheel = make_wheel(get_profile("S1002"), 0.46)
    return build_track_tables(Wheelset(wheel, wheel), sections, y_max=0.0065, n_y=261,
                              workers=1)


@pytest.fixture(scope="module")
def nose_tables():
    return _nose_tables()


def _force(t, s, zs, roll_s, side=0):
    """Sum of ``w C pen^1.5`` [N] over the running-surface candidates at (s, Y_SHIFT)
    with the wheelset at height ``zs`` [m] and roll ``roll_s`` [rad] (side frame),
    and the wheel coordinates [m] of the nose candidates carrying load."""
    rows = CANDIDATE_ROWS_PER_SLOT * t.fields.shape[3]
    out = np.zeros((rows, NFIELD))
    op = np.full(rows, -1, np.int16)
    w = np.zeros(rows)
    _, _, inside = lookup_faded(t.s, t.y[0], t.y[1] - t.y[0], t.fields, t.part, t.sec, t.zc,
                                t.roll, side, s, Y_SHIFT, JUMP_TOLERANCE, out, op, w)
    assert inside
    total, loaded = 0.0, []
    for r in range(rows):
        if op[r] < 0 or w[r] <= 0 or out[r, F_LAT] > 0.5:
            continue
        pen = -(out[r, F_GAP] + zs + out[r, F_LEVER] * roll_s) * math.cos(out[r, F_DELTA])
        if pen > 0:
            total += w[r] * out[r, F_C] * pen ** 1.5
            loaded.append((out[r, F_YW], w[r]))
    return total, loaded


def test_a_nose_contact_that_begins_is_faded_in(nose_tables):
    t = nose_tables
    i = int(np.searchsorted(t.y, Y_SHIFT))
    zs = float(t.zc[t.sec[0], i]) - SINK
    roll_s = float(t.roll[t.sec[0], i])
    ds = 1.0e-6
    # the situation of the pass: one loaded nose contact at the first section, a
    # second one, more than the jump tolerance away on the wheel, at the other
    _, at0 = _force(t, t.s[0] + ds, zs, roll_s)
    _, at1 = _force(t, t.s[1] - ds, zs, roll_s)
    assert len([yw for yw, w in at0 if w > 0.01]) == 1
    yw1 = [yw for yw, w in at1 if w > 0.99]
    assert len(yw1) == 2 and max(yw1) - min(yw1) > JUMP_TOLERANCE
    # the force of the held wheelset over the interval: no step (the old look-up
    # added the new contact's whole force at the midpoint, 1.3 x the force there)
    s = np.linspace(t.s[0] + ds, t.s[1] - ds, 41)
    f = np.array([_force(t, x, zs, roll_s)[0] for x in s])
    assert f[-1] > 2.0 * f[0]
    assert np.max(np.abs(np.diff(f))) < 2.0 * (f[-1] - f[0]) / (s.size - 1)
