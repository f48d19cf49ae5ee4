"""The wing-to-nose transfer of the fixed crossings: the rigid wheel path over it, for a band
of lateral shifts, stays within the bounds of the measured UK crossing.

The catalogue's fixed crossings carry a wing raise and a nose height reduction derived by
the trace principle (``benchmarks/crossing_transfer.py derive``, C, this model).  Their
rigid path (an S1002 wheelset of the vehicle's radius, no load, zero yaw,
:func:`simcore.contact.geometry.solve_rigid`) at shifts -4..+4 mm, from the knuckle to
0.8 m past the nose tip, is measured as in that script: the dip below the height at the
knuckle and the largest change of slope over 30 mm.  The UK 56E1 1:9.25 crossing, built
from slices measured on a real crossing (`uk_crossing.slcs` [CONTACT2025]), gives the
realistic target, measured here the same way (C: ``crossing_transfer.py measure
uk_56e1_r245_1_9_25 through nose_tip 0.46``, from 0.5 m before its tip): dip 0.27-0.59 mm,
concave slope change 9.4-9.5 mrad.  The bounds below are that crossing's largest dip and
slope change.  The former geometry (the default nose height reduction, no wing raise)
dipped 1.40-1.48 mm with 13-15 mrad and fails them.
"""

from __future__ import annotations

import numpy as np
import pytest

from simcore.contact.geometry import solve_rigid
from simcore.contact.wheelset import Wheelset, make_wheel
from simcore.profiles.catalogue import get_profile
from simcore.turnout.catalogue import get_turnout

pytestmark = pytest.mark.slow

SHIFTS = (-0.004, -0.002, 0.0, 0.002, 0.004)
STEP = 0.005
WINDOW = 0.03

#: The UK crossing's largest dip of the band (0.59 mm, C as in the module docstring).
DIP_BOUND = 0.6e-3
#: The UK crossing's largest slope change of the band (9.5 mrad, C as above).
KINK_BOUND = 9.5e-3

#: (entry, route, tip key, wheel radius [m]): the facing crossings of the catalogue's fixed
#: entries with the radius of the vehicle the studies run on them.
CASES = [
    ("lrt_crossover_9_r180", "crossover", "nose_tip_1", 0.33),
    ("lrt_crossover_9_r50", "crossover", "nose_tip_1", 0.33),
    ("vampire_1_9_r190", "diverging", "nose_tip", 0.46),
]


def _band_path(entry, route, tip_key, radius, **overrides):
    """Dip [m] and largest |slope change| over WINDOW [rad] of each shift's centre path."""
    wheel = make_wheel(get_profile("S1002"), radius)
    ws = Wheelset(wheel, wheel)
    r = get_turnout(entry, **overrides).route(route)
    kp = r.key_points
    tip, kn = kp[tip_key], kp[tip_key.replace("nose_tip", "knuckle")]
    ss = np.arange(kn, tip + 0.8 + 1e-9, STEP)
    z = np.array([solve_rigid(ws, r.section(float(s)), list(SHIFTS),
                              check_clearance=False).zc for s in ss])
    w = int(round(WINDOW / STEP))
    out = []
    for j in range(len(SHIFTS)):
        sl = np.gradient(z[:, j], ss)
        d = sl[w:] - sl[:-w]
        out.append((float(z[0, j] - z[:, j].min()), float(np.max(np.abs(d)))))
    return out


@pytest.mark.parametrize("entry,route,tip_key,radius", CASES, ids=[c[0] for c in CASES])
def test_transfer_path_is_within_the_uk_crossing_bounds(entry, route, tip_key, radius):
    d = get_turnout(entry).design
    assert d.wing_raise and d.nose_height_reduction is not None, \
        "the entry carries its derived transfer"
    for y, (dip, kink) in zip(SHIFTS, _band_path(entry, route, tip_key, radius)):
        assert dip <= DIP_BOUND, f"y = {y * 1e3:+.0f} mm: dip {dip * 1e3:.2f} mm"
        assert kink <= KINK_BOUND, f"y = {y * 1e3:+.0f} mm: slope change {kink * 1e3:.1f} mrad"


def test_former_transfer_fails_the_bounds():
    """The bound tells the geometries apart: the former one (default nose height reduction,
    no wing raise) dips more than DIP_BOUND for every shift."""
    entry, route, tip_key, radius = CASES[0]
    band = _band_path(entry, route, tip_key, radius, wing_raise=[],
                      nose_height_reduction=None)
    assert all(dip > 2.0 * DIP_BOUND for dip, _ in band)
    assert max(kink for _, kink in band) > KINK_BOUND
