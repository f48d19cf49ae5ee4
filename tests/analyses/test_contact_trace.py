"""The contact_trace job kind: a wheelset at fixed shifts along a turnout route.

Reference values and where they come from:

* [VAMPIRE-Turnout] (VAMPIRE 1:9 R190 turnout): the wheel running toward the crossing
  nose dips as it passes from the wing rail to the nose (Fig. 10); the seed's
  wheelset is held at 9.5 mm, "the turning point for the wheel flange
  contact" of its profiles.  The depth window 0.5..5 mm and "decimetres"
  extent are the brief's physical plausibility bounds; the location (between
  the nose tip and where the nose reaches full height) is the mechanism the
  seed describes (the wheel climbs back as it runs up the nose ramp).
* [CN60-WornTurnout] Fig. 9 (CN60-350-1:12, nominal profiles, zero shift): lateral
  contact-point variation 36.01 mm and vertical 1.54 mm through the switch
  panel.  Compared within a factor (our switch design is parametric, U).
* [Chen-WheelDiameter] Table 1 / mechanism: a wheel shifted toward its own field side
  brings its larger-radius flange root over the to-rail (switch rail, nose,
  both on the gauge side of the from-rail) sooner, so the transfer comes
  earlier in the facing direction.
* Analytic limits: mirror symmetry of a left- and right-hand turnout; one
  contact patch per wheel on plain track away from flange contact.
"""

from __future__ import annotations

import copy
import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from simcore.analyses.contact_trace import (
    KIND,
    ContactTraceCase,
    find_transfers,
    simulate,
    trace_positions,
    vertical_dip,
)
from simcore.errors import Cancelled

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "worker"))
from tw_fixtures import *  # the API fixtures (sqlite_api, ...)

SEED000 = {"catalogue": "vampire_1_9_r190", "route": "diverging", "hand": "right",
           "direction": "facing"}


def run(turnout=SEED000, **kw):
    case = {"turnout": turnout, "figures": False, **kw}
    return simulate(ContactTraceCase.model_validate(case))


def route_of(turnout=SEED000):
    from simcore.turnout.catalogue import TurnoutChoice

    return TurnoutChoice(**turnout).build()


def transfer(rec: dict, side: str, a: str, b: str) -> dict:
    found = [t for t in rec[side]["transfers"] if (t["from"], t["to"]) == (a, b)]
    assert len(found) == 1, rec[side]["transfers"]
    return found[0]


def flange_contact_shift(route, s: float) -> float:
    """Smallest shift [m] toward the left wheel at which its contact jumps onto
    the flange flank (contact angle > 45 deg) on the section at ``s``: what
    [VAMPIRE-Turnout] calls "the turning point for the wheel flange contact".  Found
    by bisection on the rigid geometry, independently of contact_trace."""
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), 0.46)
    ws = Wheelset(wheel, wheel)
    track = route.section(s)

    def flange(y):
        c = solve_rigid(ws, track, np.array([y])).left
        k = np.nanargmin(np.where(c.valid[0] & ~c.lateral[0], c.gap[0], np.inf))
        return np.degrees(c.contact_angle[0, k]) > 45.0

    lo, hi = 0.0, 0.008   # (past ~11 mm the climbing contact angle falls below 45 deg again)
    assert not flange(lo) and flange(hi)
    while hi - lo > 2e-5:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if flange(mid) else (mid, hi)
    return hi


def nose_full_height(route, side: str, s0: float, s1: float) -> float:
    """First s [m] at which the nose has no height reduction left."""
    for s in np.arange(s0, s1, 0.005):
        for p in route.section(s).side(side).parts:
            if p.name == "nose" and p.profile.meta.get("height_reduction", 1.0) == 0.0:
                return float(s)
    raise AssertionError("the nose never reaches full height")


# ---------------------------------------------------------------------------
# [VAMPIRE-Turnout]: the crossing
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def vampire():
    route = route_of()
    kp = route.key_points
    y_flange = flange_contact_shift(route, 10.0)
    # the study's shift ([VAMPIRE-Turnout]) is the flange-contact turning point of its own profiles;
    # ours (S1002 on upright 60E1) is reached earlier: keep just below it
    y_eq = round(y_flange - 0.3e-3, 5)
    shifts = [0.0, 0.004, y_eq, 0.0095]
    res = run(shifts=shifts, s_from=kp["knuckle"] - 0.15, s_to=kp["nose_tip"] + 0.85,
              step=0.02)
    return {"route": route, "kp": kp, "res": res, "y_eq": y_eq, "y_flange": y_flange,
            "full": nose_full_height(route, "left", kp["nose_tip"], kp["nose_tip"] + 1.2)}


def test_positive_shift_is_toward_the_crossing_wheel(vampire):
    rec = vampire["res"].summary["shifts"]
    # right-hand diverging: the crossing (nose) is met by the left wheel ...
    assert all(r["left"]["crossing_side"] and not r["right"]["crossing_side"] for r in rec)
    # ... and + shifts move the wheelset left: its contact moves toward the flange
    tr = vampire["res"].traces
    before = vampire["kp"]["knuckle"] - 0.1
    yw = [np.interp(before, t.channels["s"], t.channels["left_main_y_wheel"])
          for t in (tr["shift_0mm"], tr["shift_4mm"])]
    assert yw[1] < yw[0] - 0.005


@pytest.mark.parametrize("which", ["0", "4", "eq"])
def test_vampire_dip_at_the_nose_transfer(vampire, which):
    y = {"0": 0.0, "4": 0.004, "eq": vampire["y_eq"]}[which]
    rec = next(r for r in vampire["res"].summary["shifts"] if r["shift"] == y)
    dip = rec["left"]["dips"]["crossing"]
    kp = vampire["kp"]
    assert 0.5e-3 <= dip["depth"] <= 5e-3, dip
    # decimetres: full width at half depth
    assert 0.1 <= dip["extent"] <= 1.0, dip
    # the dip lies in the crossing panel, and the wheel moves from the wing rail onto the
    # nose between the tip and the nose's full height.  (Before the entry's transfer was
    # designed by the trace principle, benchmarks/crossing_transfer.py, the wheel was lowest
    # at that hand-over; the raised wing now holds it up to the hand-over and the shallower
    # lowest point, 0.6-1.4 mm, lies on the wing near the tip.)
    assert kp["knuckle"] <= dip["s_min"] <= vampire["full"], (dip, vampire["full"])
    t = transfer(rec, "left", "wing", "nose")
    # (its half-load point can read a few mm before the tip: the trace's 20 mm sampling)
    assert kp["nose_tip"] - 0.01 <= t["s_half"] <= vampire["full"], (t, vampire["full"])
    # the other wheel hardly moves
    assert rec["right"]["dips"]["crossing"]["depth"] < 0.2 * dip["depth"]


def test_vampire_literal_9_5_mm(vampire):
    """At the literal 9.5 mm of [VAMPIRE-Turnout] our wheel is past its flange-contact point
    (S1002 on upright 60E1 touches its flange at about 6.2 mm): it rides up
    its flange before the crossing, drops when the wing rail bends away, and
    its flange strikes the nose tip; the check rail would not let it get there."""
    rec = next(r for r in vampire["res"].summary["shifts"] if r["shift"] == 0.0095)
    kp = vampire["kp"]
    assert vampire["y_flange"] < 0.0095
    dip = rec["left"]["dips"]["crossing"]
    assert dip["reference_height"] > 5e-3           # flange-climbed before the panel
    assert dip["depth"] > 5e-3
    assert kp["knuckle"] <= dip["s_min"] <= kp["nose_tip"]
    t = transfer(rec, "left", "wing", "nose")
    assert abs(t["s_half"] - kp["nose_tip"]) <= 0.025    # flange onto the nose tip
    assert rec["right"]["flange_back_contact"]["max_penetration"] > 1e-3
    assert any("check rail" in w["message"] and w["shift"] == 0.0095
               for w in vampire["res"].summary["warnings"])


# ---------------------------------------------------------------------------
# Transfers: direction with the shift, two-point contact
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def switch_trace():
    kp = route_of().key_points
    # (toward the gauge side the trend holds to about -3 mm; beyond, the wheel meets the
    # stock rail, which bends away under it, on the falling field-side edge of its tread,
    # drops, and reaches the switch rail sooner again: see docs/contact-trace.md)
    shifts = [-0.002, 0.0, 0.002, 0.004, 0.006]
    # from plain track before the turnout to past the load transfer onto the switch rail
    return run(shifts=shifts, s_from=kp["turnout_start"] - 0.3, s_to=kp["switch_toe"] + 2.8,
               step=0.03)


@pytest.fixture(scope="module")
def nose_trace():
    kp = route_of().key_points
    shifts = [-0.002, 0.0, 0.002, 0.004, 0.0055]
    return run(shifts=shifts, s_from=kp["nose_tip"] - 0.01, s_to=kp["nose_tip"] + 0.13,
               step=0.002)


@pytest.mark.parametrize("which, rails", [("switch", ("stock", "switch")),
                                         ("nose", ("wing", "nose"))])
def test_transfer_comes_earlier_toward_the_field_side(switch_trace, nose_trace, which, rails):
    res = switch_trace if which == "switch" else nose_trace
    recs = sorted(res.summary["shifts"], key=lambda r: r["shift"])
    half = [transfer(r, "left", *rails)["s_half"] for r in recs]
    start = [transfer(r, "left", *rails)["s_start"] for r in recs]
    # + shift = the left wheel toward its field side: strictly earlier in s
    assert np.all(np.diff(half) < 0), half
    assert np.all(np.diff(start) <= 1e-9), start
    # and the right wheel meets no such rail
    assert all(not r["right"]["transfers"] for r in recs)


@pytest.mark.parametrize("which", ["switch", "nose"])
def test_two_point_contact_only_in_transfer_zones(switch_trace, nose_trace, which):
    res = switch_trace if which == "switch" else nose_trace
    kp = route_of().key_points
    seen = 0
    for rec in res.summary["shifts"]:
        ch = res.traces[rec["trace"]].channels
        s = ch["s"]
        loads = [ch[k] for k in ch if k.startswith("left_load_")]
        both = (ch["left_n_patches"] >= 2) & (np.sum([x > 0.01 for x in loads], axis=0) >= 2)
        zones = [(t["s_start"], t["s_end"]) for t in rec["left"]["transfers"]]
        for x in s[both]:
            assert any(a - 1e-9 <= x <= b + 1e-9 for a, b in zones), (rec["shift"], x, zones)
        seen += int(both.any())
        if which == "switch" and abs(rec["shift"]) <= 0.004:
            plain = s < kp["turnout_start"]
            assert plain.sum() > 10
            assert np.all(ch["left_n_patches"][plain] == 1)
            assert np.all(ch["right_n_patches"][plain] == 1)
    # the zones exist: two-point contact is found at most shifts
    assert seen >= 3


def test_cn60_switch_panel_lateral_variation():
    turnout = {"catalogue": "cn60_350_1_12", "route": "through"}
    kp = route_of(turnout).key_points
    res = run(turnout, shifts=[0.0], s_from=kp["switch_toe"] - 0.2,
              s_to=kp["switch_heel"] + 0.2, step=0.1)
    rec = res.summary["shifts"][0]
    # right-hand through route: the right wheel meets the straight switch rail
    p = rec["right"]["panels"]["switch"]
    # [CN60-WornTurnout] Fig. 9, nominal profiles: 36.01 mm lateral, 1.54 mm vertical
    assert 0.5 * 36.01e-3 <= p["lateral_variation"] <= 1.5 * 36.01e-3, p
    assert 0.5 * 1.54e-3 <= p["vertical_variation"] <= 2.0 * 1.54e-3, p
    assert rec["left"]["panels"]["switch"]["lateral_variation"] < 2e-3
    transfer(rec, "right", "stock", "switch")


# ---------------------------------------------------------------------------
# Mirror symmetry
# ---------------------------------------------------------------------------

def test_left_and_right_hand_traces_mirror():
    kp = route_of().key_points
    common = {"s_from": kp["nose_tip"] - 0.05, "s_to": kp["nose_tip"] + 0.15, "step": 0.01}
    rh = run({**SEED000, "hand": "right"}, shifts=[0.004], **common)
    lh = run({**SEED000, "hand": "left"}, shifts=[-0.004], **common)
    a = rh.traces["shift_4mm"].channels
    b = lh.traces["shift_-4mm"].channels
    np.testing.assert_array_equal(a["s"], b["s"])
    for name in ("n_patches", "main_Y", "main_Z", "main_y_wheel", "main_y_rail",
                 "main_contact_angle", "main_rolling_radius", "main_N", "wheel_height",
                 "load_wing", "load_nose", "second_Y"):
        for sa, sb in (("left", "right"), ("right", "left")):
            if f"{sa}_{name}" not in a:
                continue
            x, y = a[f"{sa}_{name}"], b[f"{sb}_{name}"]
            # Where a wheel balances on a rail edge (nose), solve_rigid closes its roll
            # bracket on a step and leaves the (< 1e-5 m) residual gap on the right
            # wheel, whichever that is: mirrored traces then differ by micrometres.
            # Everywhere else they agree to rounding.
            scale = 1e3 if name.endswith("_N") else 1.0
            np.testing.assert_allclose(x, y, atol=1e-5 * scale, rtol=1e-6, equal_nan=True,
                                       err_msg=name)
            close = np.isclose(x, y, atol=1e-9 * scale, rtol=1e-9, equal_nan=True)
            assert close.mean() >= 0.9, (name, np.flatnonzero(~close))
    np.testing.assert_allclose(a["zc"], b["zc"], atol=1e-10)
    np.testing.assert_allclose(a["roll"], -b["roll"], atol=1e-10)
    assert rh.summary["shifts"][0]["left"]["transfers"] == \
        lh.summary["shifts"][0]["right"]["transfers"]


# ---------------------------------------------------------------------------
# Scenario validation (HTTP 422 at the API)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("change, field, text", [
    ({"s_to": 500.0}, "s_to", "outside the turnout route"),
    ({"s_from": -1.0}, "s_from", "outside the turnout route"),
    ({"s_from": 54.0, "s_to": 53.0}, "s_to", "greater than s_from"),
    ({"shifts": [0.0, 0.02]}, "shifts.1", "less than or equal"),
    ({"shifts": []}, "shifts", "at least 1"),
    ({"shifts": [0.001, 0.001]}, "shifts", "distinct"),
    ({"turnout": {"catalogue": "no_such_turnout"}}, "turnout", "unknown turnout"),
    ({"turnout": {**SEED000, "route": "sideways"}}, "turnout", "routes"),
    ({"s_from": None, "s_to": None, "step": 0.001}, "step", "at most"),
    ({"plot_sections": [1e4]}, "plot_sections", "outside"),
    ({"step": 0.0005}, "step", "greater than or equal"),
])
def test_bad_scenarios_name_the_field(change, field, text):
    case = {**copy.deepcopy(KIND.example), **change}
    with pytest.raises(ValidationError) as exc:
        ContactTraceCase.model_validate(case)
    errs = exc.value.errors()
    locs = [".".join(str(x) for x in e["loc"]) for e in errs]
    assert any(loc == field or loc.startswith(field + ".") for loc in locs), locs
    assert any(text in e["msg"] for e in errs), errs


def test_positions_cover_the_range_and_the_dense_zones():
    route = route_of()
    kp = route.key_points
    s = trace_positions(route, 52.0, 55.0, 0.1)
    assert s[0] == 52.0 and s[-1] == 55.0
    assert np.min(np.diff(s)) >= 0.005 - 1e-12          # merged closer than 5 mm
    assert np.max(np.diff(s)) <= 0.1 + 1e-9
    # plain track: no more positions than the step needs
    plain = trace_positions(route, 5.0, 15.0, 0.5)
    assert plain.size <= 10 / 0.5 + 3 and np.max(np.diff(plain)) <= 0.5 + 1e-9
    # the route's dense crossing positions are kept (between knuckle and nose tip + 1 m)
    inside = s[(s > kp["knuckle"]) & (s < kp["nose_tip"] + 0.9)]
    assert np.median(np.diff(inside)) < 0.05


def test_api_rejects_a_trace_outside_the_turnout(sqlite_api):
    scenario = {**copy.deepcopy(KIND.example), "s_to": 500.0}
    r = sqlite_api.post("/v1/jobs", json={"kind": "contact_trace", "scenario": scenario})
    assert r.status_code == 422, r.text
    err = r.json()["errors"][0]
    assert err["field"] == "body.scenario.s_to"
    assert "outside the turnout route" in err["reason"]


@pytest.mark.slow
def test_api_runs_the_example_and_stores_figures(sqlite_api):
    from worker.job_runner import run_job

    scenario = {**copy.deepcopy(KIND.example), "s_from": 53.4, "s_to": 53.9, "step": 0.05}
    r = sqlite_api.post("/v1/jobs", json={"kind": "contact_trace", "scenario": scenario})
    assert r.status_code == 202, r.text
    run_job(r.json()["id"], sqlite_api.settings)
    job = sqlite_api.job(r.json()["id"])
    assert job["status"] == "succeeded", job
    items = sqlite_api.get(f"/v1/jobs/{job['id']}/outputs").json()["items"]
    kinds = {o["name"]: o["kind"] for o in items}
    # the service stores simcore's "trace.png" as the output "trace" (no trace.png.png)
    assert {kinds[n] for n in ("plan", "sections", "trace", "trace_shifts")} == {"figure"}
    assert kinds["shift_0mm"] == kinds["shift_4mm"] == "trace"
    png = sqlite_api.client.get(next(o for o in items if o["name"] == "trace")
                                ["links"]["download"], headers={"X-API-Key": sqlite_api.key})
    assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
    result = sqlite_api.get(f"/v1/jobs/{job['id']}/result").json()
    assert result["summary"]["schema"] == "turnout-wear/contact-trace-result/1"


# ---------------------------------------------------------------------------
# Progress, cancel, pieces
# ---------------------------------------------------------------------------

def test_progress_and_cancel():
    case = ContactTraceCase.model_validate({"turnout": SEED000, "s_from": 10.0, "s_to": 11.0,
                                            "step": 0.1, "figures": False})
    seen = []
    res = simulate(case, on_progress=lambda f, st: seen.append(f))
    assert seen[0] == 0.0 and seen[-1] == 1.0
    assert all(b >= a for a, b in itertools.pairwise(seen))
    # plain track: one distinct section, one patch per wheel, no transfer
    assert res.summary["n_distinct_sections"] == 1
    ch = res.traces["shift_0mm"].channels
    assert np.all(ch["left_n_patches"] == 1) and np.all(ch["right_load_rail"] == 1.0)
    calls = []
    with pytest.raises(Cancelled):
        simulate(case, should_stop=lambda: calls.append(1) or len(calls) > 3)


def test_unsolvable_shift_is_reported_not_fatal():
    res = run(shifts=[0.0, 0.015], s_from=10.0, s_to=10.2, step=0.1)
    ok, bad = res.summary["shifts"]
    assert ok["unsolved_positions"] == 0
    assert bad["unsolved_positions"] == res.summary["n_positions"] >= 3
    assert np.all(np.isnan(res.traces["shift_15mm"].channels["left_main_Y"]))
    assert "flange" in res.summary["warnings"][0]["message"]


def test_find_transfers_definitions():
    s = np.arange(10) * 0.1
    a = np.array([1, 1, 1, 0.8, 0.4, 0.1, 0, 0, 0, 0.0])
    b = 1 - a
    present = {"stock": np.ones(10, bool), "switch": np.ones(10, bool)}
    (t,) = find_transfers(s, {"stock": a, "switch": b}, present)
    assert (t["from"], t["to"]) == ("stock", "switch")
    assert t["s_start"] == pytest.approx(0.3) and t["s_end"] == pytest.approx(0.5)
    # share_switch - share_stock: -0.6 at 0.3, +0.2 at 0.4 -> crosses 0 at 0.3 + 0.75 * 0.1
    assert t["s_half"] == pytest.approx(0.375)
    assert t["two_point_length"] == pytest.approx(0.2)
    # a renamed rail (no position where both exist) is no transfer
    rename = {"stock": np.arange(10) < 5, "switch": np.arange(10) >= 5}
    step = (np.arange(10) < 5).astype(float)
    assert find_transfers(s, {"stock": step, "switch": 1 - step}, rename) == []
    # a touch (back to the first rail) is no transfer
    touch = np.array([0, 0, 0, 0.3, 0.6, 0.3, 0, 0, 0, 0.0])
    assert find_transfers(s, {"stock": 1 - touch, "switch": touch}, present) == []


def test_vertical_dip_of_a_triangle():
    s = np.linspace(0.0, 3.0, 301)
    h = -np.maximum(0.0, 0.002 * (1 - np.abs(s - 2.0) / 0.5))   # 2 mm deep, 1 m at the base
    d = vertical_dip(s, h, (1.0, 3.0))
    assert d["depth"] == pytest.approx(0.002) and d["s_min"] == pytest.approx(2.0)
    assert d["extent"] == pytest.approx(0.5, abs=1e-9)          # full width at half depth
    assert d["extent_total"] == pytest.approx(0.98, abs=1e-9)   # below 2 % of the depth
    assert vertical_dip(s, h, (3.5, 4.0)) is None
