"""Where the contact-table sections are placed (simcore/turnout/placement.py).

The sections of a route must resolve every place where the rails change fast,
in either direction of travel: the rails' gauge points and tops interpolate
linearly between neighbouring sections (within the tolerance, or the interval
is MIN_SECTION_STEP short).  Before this rule the
second (trailing) switch toe of the seed-004 crossover had 0.76 m between the
section at the toe and the next one, and the kernel faded the switch-rail tip
out and slid the stock rail over that whole length: 15-83 x static force
spikes 0.4-0.5 m past the toe (issue 8).
"""

from __future__ import annotations

import numpy as np
import pytest

from simcore.turnout.placement import (
    INTERPOLATION_TOLERANCE,
    MIN_SECTION_STEP,
    head_features,
    interpolation_error,
)


def _windows(kp: dict) -> list[tuple[float, float]]:
    """Stretches [m] around the switch toes (1 m either side) and heels."""
    out = []
    for k, v in kp.items():
        if k.startswith("switch_toe"):
            out.append((v - 1.0, v + 1.0))
        elif k.startswith("switch_heel"):
            out.append((v - 0.3, v + 0.3))
    return out


def _check(route):
    s = route.suggested_positions(1.0, refine=True)
    half = 0.5 * route.gauge_nominal
    memo = {}

    def feat(x):
        if x not in memo:
            memo[x] = head_features(route.section(float(x)), half)
        return memo[x]

    worst_rail_change = 0.0
    worst_error = 0.0
    n_checked = 0
    for lo, hi in _windows(route.key_points):
        inside = s[(s >= lo) & (s <= hi)]
        assert inside.size >= 2
        for a, b in zip(inside[:-1], inside[1:]):
            fa, fb = feat(a), feat(b)
            if fa.keys() != fb.keys():
                worst_rail_change = max(worst_rail_change, b - a)
                continue
            if b - a <= MIN_SECTION_STEP + 1e-9:
                continue
            # thirds: not the refinement's own check points (quarters and midpoint)
            for f in (1 / 3, 2 / 3):
                worst_error = max(worst_error,
                                  interpolation_error(fa, fb, feat(a + f * (b - a)), f))
            n_checked += 1
    return worst_rail_change, worst_error, n_checked


@pytest.mark.parametrize("entry,route_name,direction", [
    ("vampire_1_9_r190", "diverging", "facing"),
    ("vampire_1_9_r190", "diverging", "trailing"),
])
def test_sections_resolve_the_switch_toes_and_heels_in_either_direction(build, entry,
                                                                          route_name, direction):
    route = build(entry).route(route_name, direction=direction)
    rail_change, error, n = _check(route)
    # near the toes and heels the rails interpolate linearly between sections (the
    # old rule left 0.87 m before the 1:9 toe, where the straight stock rail leaves
    # the lead curve's gauge line: 0.4 mm off at a third of the interval)
    assert n > 10
    assert error <= 1.5 * INTERPOLATION_TOLERANCE
    # the switch-rail tip begins in an interval that the neighbouring rails' geometry
    # bounds (its contact is faded over it): the old rule had 0.76 m at the seed-004
    # crossover's second toe (not run here: refining the crossover takes ~25 s CPU)
    assert 0.0 < rail_change <= 0.25


def test_refinement_keeps_the_route_positions_and_mirrors_with_the_direction(build):
    t = build("vampire_1_9_r190")
    facing = t.route("diverging")
    s = facing.suggested_positions(1.0, refine=True)
    base = np.asarray(facing.base.base_suggested_positions(1.0))
    # it only adds sections
    assert np.all(np.isin(np.round(base, 9), np.round(s, 9)))
    assert s.size > base.size
    trailing = t.route("diverging", direction="trailing").suggested_positions(1.0, refine=True)
    assert np.allclose(np.sort(facing.length - trailing), s)
