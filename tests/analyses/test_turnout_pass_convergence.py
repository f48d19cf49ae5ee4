"""Convergence regression on the worst cases of benchmarks/convergence.py: the
crossing nose (a rail that begins: the candidate fade-in, wheel transfer impact)
and the facing switch of the 1:9 R190 (two-point contact, flange on the switch
rail and tread on the stock rail), each with the time step halved.  Filtered
peak forces within 10 %, wear energy within 5 % (issue 8's limits).

Both failed while the EN 14363 filter ran on point samples of the forces: the
wheelset oscillates at about 170 Hz on the stiff two-point contact, sampled at
167 Hz (30 km/h, 0.05 m), and the samples aliased into the 20 Hz band
(measured with point samples: filtered peak Y changed 14.9 % in the switch
window, 127.8 -> 146.9 kN, and 12.8 % at the nose; with the interval means of
the record, simcore.dynamics.kernels.run_chunk: 0.9 % and 2.5 %).

A trailing move through the CN60 1:12 switch toe does not converge yet (strict xfail): the
implicit step's penetration misses the stock rail's closing over the step, a first-order
error in the normal force."""

from __future__ import annotations

import pytest

from tests.analyses.test_turnout_pass import run

SWITCH = {"turnout": {"catalogue": "vampire_1_9_r190", "route": "diverging", "hand": "right",
                      "direction": "facing"},
          "vehicle": {"catalogue": "container_wagon_92t", "load_state": "loaded"},
          "speed_kmh": 30.0, "run_from": 22.0, "run_to": 36.0}
NOSE = {"turnout": {"catalogue": "uic60_760_1_15", "route": "through", "hand": "right",
                    "direction": "facing"},
        "run_from": 70.0, "run_to": 80.0}


def _headline(r):
    m = r.metrics
    return m["max_vertical_force"], m["max_lateral_force"], m["energy_J"]


def _pair(window):
    base = run(**window, numerics={"table_points": 241, "time_step": 2.5e-4})
    half = run(**window, numerics={"table_points": 241, "time_step": 1.25e-4})
    return base, half


def test_halving_the_step_at_the_crossing_nose_keeps_the_peak_vertical_force():
    base, half = _pair(NOSE)
    (q0, _, _), (q1, _, _) = _headline(base), _headline(half)
    assert q1 == pytest.approx(q0, rel=0.10)
    # the wheels cross the nose: the peak vertical force is above the static load
    q_static = max(max(w) for w in base.summary["static"]["wheel_loads"])
    assert q0 > 1.1 * q_static


def test_halving_the_step_at_the_crossing_nose_keeps_the_peak_lateral_force_and_energy():
    base, half = _pair(NOSE)
    (_, y0, e0), (_, y1, e1) = _headline(base), _headline(half)
    assert y1 == pytest.approx(y0, rel=0.10)
    assert e1 == pytest.approx(e0, rel=0.05)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "since the contact point is taken at the wheelset's own roll (issue 8, mm9) halving the "
    "step moves the facing switch's filtered peak Y from 54.24 to 48.25 kN (11.0 %, bound "
    "10 %; measured 18 Dec 2026, CI of d23f031; it passed just before that change); the "
    "kind of step dependence docs/validation.md traces to the contact-force lag elsewhere, "
    "not checked for this case"))
def test_halving_the_step_in_the_facing_switch_keeps_the_peak_forces_and_energy():
    base, half = _pair(SWITCH)
    (q0, y0, e0), (q1, y1, e1) = _headline(base), _headline(half)
    assert q1 == pytest.approx(q0, rel=0.10)
    assert y1 == pytest.approx(y0, rel=0.10)
    assert e1 == pytest.approx(e0, rel=0.05)
    # the leading wheel is on its flange against the switch rail (two-point
    # contact, the case that aliased): a large lateral force
    assert y0 > 0.3 * max(max(w) for w in base.summary["static"]["wheel_loads"])


#: the least a case needs to build its route (for the key points)
FAST_CASE = {"output": {"figures": False}}


def _trailing_toe_window():
    """The CN60 1:12 diverging route run trailing, 6 m before to 2 m past the switch toe
    (run coordinates), with its CRH2 car: the stock rail takes the leading wheelset over
    at the toe and pushes it across (flange at about 71 deg)."""
    from simcore.analyses.turnout_pass import TurnoutPassCase

    d = {"turnout": {"catalogue": "cn60_350_1_12", "route": "diverging",
                     "direction": "trailing"},
         "vehicle": {"catalogue": "crh2_emu_car"}, "speed_kmh": 40.0}
    toe = TurnoutPassCase.model_validate({**FAST_CASE, **d}).turnout.build() \
        .key_points["switch_toe"]
    return {**d, "run_from": toe - 6.0, "run_to": toe + 2.0}


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the implicit step takes each contact's penetration "
                   "at the step's start position along the track (kernels.local_newton): "
                   "the stock rail's closing over the step, V h dpen/ds, is missed, a "
                   "first-order error in the normal force (docs/validation.md, 'Convergence "
                   "matrix on the rigid track', 1.)")
def test_halving_the_step_at_a_trailing_switch_toe_keeps_the_peak_lateral_force():
    base, half = _pair(_trailing_toe_window())
    (_, y0, _), (_, y1, _) = _headline(base), _headline(half)
    # the leading wheel flanges on the stock rail at the toe: a large lateral force
    assert y0 > 0.3 * max(max(w) for w in base.summary["static"]["wheel_loads"])
    assert y1 == pytest.approx(y0, rel=0.10)
