"""The evolution's incremental table rebuild equals a full rebuild.

:class:`simcore.evolution.passes.TableMemo` hands each (wheel pair, route)'s last
tables to ``build_track_tables(previous=...)``: the sections whose rails did not
change keep their rows, the worn ones are built.  Here the switch panel of
UIC60-760-1:15 (diverging, 2 m sections over the tables of 34.8..35.6 m, 61 lateral points) is
tabulated unworn, one rail bin of the curved switch rail is then worn (a 0.3 mm
deep band on its gauge side), and the worn route's tables built incrementally are
compared with the tables a fresh memo builds in full.
"""

from __future__ import annotations

import numpy as np
import pytest

from simcore.evolution.passes import RailWear, TableMemo, WornRoute


@pytest.fixture(scope="module")
def setup():
    from simcore.analyses.turnout_pass import RouteAdapter
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile
    from simcore.turnout.catalogue import TurnoutChoice

    route = TurnoutChoice.model_validate({"catalogue": "uic60_760_1_15", "route": "diverging",
                                          "hand": "right", "direction": "facing"}).build()
    y = np.arange(-0.040, 0.040001, 0.5e-3)
    worn = WornRoute(RouteAdapter(route, 2.0), RailWear.empty(route.length, 0.5, y),
                     window=(34.8, 35.6))
    s1002 = get_profile("S1002")
    wheel = make_wheel(s1002, 0.46)
    ws = Wheelset(wheel, wheel)
    return worn, ws


def _sections(worn):
    return [(float(s), worn.section(float(s))) for s in worn.table_positions()]


def test_incremental_rebuild_equals_full_rebuild(setup):
    worn, ws = setup
    memo = TableMemo(0.012, 61, workers=1)
    before = memo.tables(ws, "s1002", _sections(worn), route_key="r")
    built0 = memo.stats["sections_built"]

    # wear one 0.5 m bin of the curved (left) switch rail, 35.0-35.5 m
    rail = worn.rail
    k = int(np.searchsorted(rail.s_edges, 35.2) - 1)
    depth = np.zeros((rail.s_edges.size - 1, rail.y.size))
    depth[k] = 0.3e-3 * np.exp(-0.5 * ((rail.y + 0.010) / 3e-3) ** 2)
    rail.depth[(0, "switch")] = depth
    sections = _sections(worn)
    changed = [s for s, _ in sections if rail.s_edges[k] <= s < rail.s_edges[k + 1]]
    assert changed, "no tabulated section in the worn bin: the test would prove nothing"

    incremental = memo.tables(ws, "s1002", sections, route_key="r")
    full = TableMemo(0.012, 61, workers=1).tables(ws, "s1002", sections, route_key="r")

    # only the worn sections were built again
    assert memo.stats["sections_built"] - built0 == len(changed)
    assert memo.stats["sections_reused"] == built0 - len(changed)
    # the worn sections' tables did change ...
    i = int(np.flatnonzero(np.isclose(full.s, changed[0]))[0])
    assert not np.allclose(before.fields[:, before.sec[i]], full.fields[:, full.sec[i]],
                           equal_nan=True)
    # ... and the incremental tables are the full rebuild's
    np.testing.assert_array_equal(incremental.s, full.s)
    np.testing.assert_array_equal(incremental.part, full.part)
    assert incremental.part_names == full.part_names
    # (bit-identical here; the tolerance allows the last float32 digit of a field)
    np.testing.assert_allclose(incremental.fields, full.fields, rtol=1e-6, atol=1e-12,
                               equal_nan=True)
    np.testing.assert_allclose(incremental.zc, full.zc, rtol=0, atol=1e-12)
    np.testing.assert_allclose(incremental.roll, full.roll, rtol=0, atol=1e-12)
    print("largest field difference", float(np.nanmax(np.abs(
        incremental.fields.astype(float) - full.fields.astype(float)))))
