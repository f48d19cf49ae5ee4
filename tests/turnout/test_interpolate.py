"""Tests of simcore.turnout.interpolate.

Reference values are analytic: blending two polylines with corresponding
features aligned puts each feature at the blend of its positions; a straight
edge moved laterally stays a straight edge (no two half-height steps).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from simcore.turnout.interpolate import (
    arc_length,
    auto_features,
    interpolate_polylines,
    match_features,
    split_parts,
)


def block(edge_y, top=0.0, depth=0.03, left=-0.03):
    """A rail-like block: gauge face at ``left``, top at ``top``, field edge at ``edge_y``."""
    y = np.array([left, left, edge_y, edge_y])
    z = np.array([top - depth, top, top, top - depth])
    return y, z


@given(st.floats(0.005, 0.05), st.floats(0.005, 0.05), st.floats(0.0, 1.0))
def test_edge_lies_at_the_blend_of_the_edges(ea, eb, t):
    ya, za = block(ea)
    yb, zb = block(eb)
    y, z = interpolate_polylines(ya, za, yb, zb, t)
    # the top field corner (the edge) of the blend
    top = z > -1e-12
    edge = y[top].max()
    assert edge == pytest.approx((1 - t) * ea + t * eb, abs=1e-12)
    # the edge is a single vertical face: no point of the blend lies at an
    # intermediate height between the edges of a and b (no smearing)
    assert np.all((np.abs(z) < 1e-12) | (np.abs(y - edge) < 1e-12) | (np.abs(y + 0.03) < 1e-12))


def test_pointwise_interpolation_would_smear():
    """The reason for feature alignment: pointwise in y, the midpoint of two edges
    at 10 and 20 mm has a half-height step at each, not one edge at 15 mm."""
    ya, za = block(0.010)
    yb, zb = block(0.020)
    q = np.linspace(-0.03, 0.03, 601)
    za_q = np.interp(q, ya[1:], za[1:], right=-0.03)
    zb_q = np.interp(q, yb[1:], zb[1:], right=-0.03)
    mid = 0.5 * (za_q + zb_q)
    assert np.any(np.abs(mid + 0.015) < 1e-9)  # half height: smeared
    y, z = interpolate_polylines(ya, za, yb, zb, 0.5)
    half = np.abs(z + 0.015) < 1e-6
    # at half height only the two faces (gauge face and the one edge at 15 mm)
    assert set(np.round(y[half], 9)) <= {-0.03, 0.015}


def test_explicit_features_are_respected():
    ya = np.linspace(0, 0.1, 11)
    za = np.zeros(11)
    yb = np.linspace(0, 0.2, 21)
    zb = np.zeros(21)
    fa = [0.0, 0.05, 0.1]
    fb = [0.0, 0.15, 0.2]
    y, z = interpolate_polylines(ya, za, yb, zb, 0.5, fa, fb)
    s = arc_length(y, z)
    # the middle feature maps to (0.05 + 0.15) / 2
    assert np.any(np.abs(y - 0.10) < 1e-12)
    assert s[-1] == pytest.approx(0.15)
    with pytest.raises(ValueError):
        interpolate_polylines(ya, za, yb, zb, 0.5, [0.0, 0.1], fb)


def crowned(y0, y1, depth=0.03, radius=0.3, n=200):
    """A crowned rail head: gauge face at ``y0``, top ``-y**2 / (2 radius)``, field face at ``y1``."""
    yt = np.linspace(y0, y1, n)
    zt = -yt ** 2 / (2 * radius)
    y = np.concatenate([[y0], yt, [y1]])
    z = np.concatenate([[zt[0] - depth], zt, [zt[-1] - depth]])
    return y, z


def test_a_part_that_loses_a_leg_keeps_its_top_between_the_two():
    # a: the rail head then a shallow groove and a second leg (as a crossing's V before
    # the second leg leaves the part); b: the rail head alone.  Their feature counts
    # differ; the blend of the common head must not dip below both (the ends-only
    # pairing put a's top on b's gauge face: a hollow of several mm here)
    yh, zh = crowned(-0.03, 0.035)
    y2, z2 = crowned(0.06, 0.12)
    ya = np.concatenate([yh[:-1], [0.035, 0.06], y2[2:]])
    za = np.concatenate([zh[:-1], [-0.006, -0.006], z2[2:]])
    yb, zb = crowned(-0.03, 0.035)
    assert len(auto_features(ya, za)) != len(auto_features(yb, zb))
    fa, fb = match_features(ya, za, yb, zb)
    assert len(fa) == len(fb) and np.all(np.diff(fa) >= 0) and np.all(np.diff(fb) >= 0)
    for t in (0.25, 0.5, 0.75):
        y, z = interpolate_polylines(ya, za, yb, zb, t)
        head = (y > -0.029) & (y < 0.034)
        assert z[head].max() == pytest.approx(0.0, abs=1e-6)
        # over the common head the blend is the head itself (both sections agree there)
        assert np.max(np.abs(z[head] + y[head] ** 2 / 0.6)) < 1e-6
        # a's second leg shrinks onto b's end: nothing of the blend beyond a's extent
        assert y.max() <= 0.12 + 1e-12


def test_a_truncated_face_pairs_with_the_other_sections_corner():
    # b's measurement stops at the field corner; a goes down its field face 7.5 mm:
    # the two ends are not the same point, and b's end pairs with a's corner
    ya, za = crowned(-0.03, 0.035, depth=0.0075)
    yb, zb = ya[:-1], za[:-1]
    yb = yb.copy()
    yb[-1] -= 2e-4  # not exactly the same polyline
    assert len(auto_features(ya, za)) != len(auto_features(yb, zb))
    y, z = interpolate_polylines(ya, za, yb, zb, 0.5)
    assert z.max() == pytest.approx(0.0, abs=1e-6)


def test_auto_features_find_the_corners():
    y, z = block(0.02)
    f = auto_features(y, z)
    assert f[0] == 0 and f[-1] == pytest.approx(arc_length(y, z)[-1])
    assert len(f) == 4  # ends plus the two 45-degree changes (top corners)


def test_split_parts_at_grooves_and_gaps():
    # nose (deep groove to its right) then wing; and a separate check rail
    y = np.concatenate([np.linspace(-0.04, -0.01, 31), np.linspace(-0.01, 0.02, 31),
                        np.linspace(0.02, 0.09, 71)])
    z = np.concatenate([np.full(31, -0.010), np.full(31, -0.055), np.full(71, 0.003)])
    parts = split_parts(y, z)
    assert len(parts) == 2
    (a0, _a1), (_b0, b1) = parts
    assert y[a0] == -0.04 and y[b1 - 1] == pytest.approx(0.09)
    y2 = np.concatenate([np.linspace(0, 0.03, 20), np.linspace(0.05, 0.08, 20)])
    assert len(split_parts(y2, np.zeros(40))) == 2
