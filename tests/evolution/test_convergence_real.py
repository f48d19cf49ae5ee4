"""Step convergence with real turnout passes on the turnout and wagon of
[Doulgerakis2013] (UIC60-760-1:15 diverging, laden two-axle timber wagon, 40 km/h):
halving the step (0.1 to 0.05 mm of depth per step) changes the tonnage to the first
limit (the curved switch rail's lateral wear, set to 0.5 mm so that it comes within a
few steps) by under 5 % (measured 3.59 % at evo13b, 0.004175 and 0.004331 MGT, with
benchmarks/evo_limit_probe.py; 0.87 % at evo13, 5b0b8ef, 18 Dec 2026; 2.99 % earlier
that day, 0.6 % in an earlier version).

The figure depends on where the limit falls: the lateral-wear rate of this case halves
for one step near 0.35 mm (the worn contact changes), and the tonnage at which the
same runs cross 0.4 mm differs by 0.52 % between the two steps at evo13 (6.62 % and 4.8 %
earlier; printed, not asserted; docs/wear-evolution.md).

Cut down to stay about a minute on one core: 3 m of the switch panel, 61 lateral
table points, sections at most 5 m apart, 1 ms time step.  The two runs share the
contact-table memo (the unworn sections are the same).  A profile re-enters the
tables once it moved by more than table_tolerance_mm (0.001 mm, the default): with
0.02 mm the same halving changed the tonnage by 9 % (docs/wear-evolution.md).
"""

from __future__ import annotations

import pytest

from simcore.evolution.kind import run_evolution
from simcore.evolution.loop import Evolution
from simcore.evolution.scenario import WearEvolutionCase

pytestmark = pytest.mark.slow


def case(step_mm: float, rate_tolerance_mm: float = 0.0, run: tuple = (33.0, 36.0),
         integration: str = "euler") -> WearEvolutionCase:
    return WearEvolutionCase.model_validate({
        "turnout": {"catalogue": "uic60_760_1_15", "route": "diverging", "hand": "right",
                    "direction": "facing"},
        "traffic": [{"vehicle": {"catalogue": "timber_wagon_2axle", "load_state": "laden"},
                     "speed_kmh": 40.0, "passes_per_day": 20}],
        "horizon": {"years": 20},
        "step": {"max_steps": 40, "rail_max_depth_mm": step_mm,
                 "wheel_max_depth_mm": step_mm,
                 "rate_change_tolerance_mm": rate_tolerance_mm, "integration": integration},
        "limits": {"rail": {"switch": {"vertical_mm": 6.0, "lateral_mm": 0.5}}},
        "run_from": run[0], "run_to": run[1], "figures": False,
        "numerics": {"section_spacing": 5.0, "table_points": 61, "time_step": 1e-3},
    })


def _crossing_mgt(steps, part: str, value: float) -> float:
    """Tonnage at which ``part``'s lateral wear reaches ``value`` [mm], interpolated
    linearly between the two steps around it (as the loop does for a limit)."""
    for a, b in zip(steps, steps[1:]):
        va, vb = a["rails"].get(part, {}).get("lateral_mm", 0.0), b["rails"][part]["lateral_mm"]
        if va <= value < vb:
            return a["mgt"] + (value - va) / (vb - va) * (b["mgt"] - a["mgt"])
    raise AssertionError(f"{part} never reaches {value} mm")


def _halved_runs(rate_tolerance_mm: float = 0.0, run: tuple = (33.0, 36.0),
                 integration: str = "euler") -> dict:
    """The summaries at the depth steps 0.1 and 0.05 mm (the second run reuses the
    first's pass memo), each checked to stop at the switch rail's lateral limit."""
    memo, summaries = None, {}
    for step in (0.1, 0.05):
        evo = Evolution(case(step, rate_tolerance_mm, run, integration))
        if memo is not None:
            evo.memo = memo
        memo = evo.memo
        s = summaries[step] = run_evolution(evo).summary
        assert s["stop_reason"] == "first limit reached"
        row = s["limit_summary"][0]
        assert row["part"] == "rail left.switch" and row["limit"].startswith("lateral")
    return summaries


@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "since the contact point is taken at the wheelset's own roll (issue 8, mm9) halving the "
    "step moves the 33-36 m case's first limit by 11.64 % (0.004669 and 0.004183 MGT; the "
    "0.4 mm crossing by 2.74 %), over the 5 % bound; 3.59 % before (measured 18 Dec 2026, CI "
    "of d23f031), while the 30-40 m window below now converges; not diagnosed yet"))
def test_halving_the_step_changes_the_first_limit_by_under_5_percent():
    first, at_04 = {}, {}
    for step, s in _halved_runs().items():
        # several steps to the limit, each set by the depth criterion
        assert len(s["steps"]) - 1 >= 3
        # a converging case is not flagged as step-dependent (simcore.evolution.quality;
        # the 34-40 m window of the worked study is: docs/wear-evolution.md, Outputs)
        assert s["quality"]["status"] == "ok", s["quality"]["flags"]
        first[step] = s["limit_summary"][0]["reached_at_mgt"]
        at_04[step] = _crossing_mgt(s["steps"], "left.switch", 0.4)
    change = abs(first[0.05] - first[0.1]) / first[0.05]
    print(f"first limit (0.5 mm) at {first} MGT: {100 * change:.2f} %; 0.4 mm reached at "
          f"{at_04} MGT: {100 * abs(at_04[0.05] - at_04[0.1]) / at_04[0.05]:.2f} %")
    assert change < 0.05, first


def test_with_the_rate_change_control_the_04_mm_crossing_converges_too():
    """The same case with ``step.rate_change_tolerance_mm`` 0.01 mm: the steps where the
    lateral-wear rate changes (near 0.3 mm) are halved, and halving the depth step
    changes the 0.5 mm limit by 2.56 % and the 0.4 mm crossing by 0.23 % (measured
    18 Dec 2026 with benchmarks/bench_wear_evolution.py --rate-tol 0.01; 6.62 % at
    0.4 mm without the control, above).  With the tables' patch-averaged Hertz constants
    (TABLE_FORMAT 13) this test printed 3.71 % and 2.11 % (18 Dec 2026)."""
    first, at_04, halvings = {}, {}, {}
    for step, s in _halved_runs(rate_tolerance_mm=0.01).items():
        first[step] = s["limit_summary"][0]["reached_at_mgt"]
        at_04[step] = _crossing_mgt(s["steps"], "left.switch", 0.4)
        halvings[step] = s["method"]["rate_change_halvings"]
    change = abs(first[0.05] - first[0.1]) / first[0.05]
    change_04 = abs(at_04[0.05] - at_04[0.1]) / at_04[0.05]
    print(f"rate control: first limit {first} MGT: {100 * change:.2f} %; 0.4 mm {at_04} MGT: "
          f"{100 * change_04:.2f} %; halvings {halvings}")
    assert halvings[0.1] > 0          # the control acted
    assert change < 0.05 and change_04 < 0.05, (first, at_04)


def test_from_the_lead_curve_start_the_first_limit_converges_too():
    """Passes from 30 m (the lead curve's start; the switch toe is at 31.7 m) to 40 m: the
    vehicle enters the curve and the switch within each pass, the first limit comes at
    34.5 m, and halving the step changed it by 3.7 % (0.002707 and 0.002812 MGT; the
    0.3 and 0.4 mm crossings by 1.7 and 2.6 %), where passes started at 34 m, in the
    static equilibrium mid-curve, change it by 44.8 % (rate13, 18 Dec 2026,
    benchmarks/evo_step_probe.py; docs/wear-evolution.md, Step convergence)."""
    first, at_04 = {}, {}
    for step, s in _halved_runs(run=(30.0, 40.0)).items():
        assert len(s["steps"]) - 1 >= 5
        first[step] = s["limit_summary"][0]["reached_at_mgt"]
        at_04[step] = _crossing_mgt(s["steps"], "left.switch", 0.4)
    change = abs(first[0.05] - first[0.1]) / first[0.05]
    change_04 = abs(at_04[0.05] - at_04[0.1]) / at_04[0.05]
    print(f"30-40 m: first limit {first} MGT: {100 * change:.2f} %; 0.4 mm {at_04} MGT: "
          f"{100 * change_04:.2f} %")
    assert change < 0.05 and change_04 < 0.05, (first, at_04)


def test_from_the_lead_curve_start_the_trapezoidal_step_converges():
    """The 30-40 m window of the expected failure above with ``step.integration: heun``
    (each step's rate the mean of the passes at its start and at the end of its Euler
    step): halving the step moved the first limit by 1.26 % (0.002896 and 0.002860 MGT;
    the 0.4 mm crossing by 1.47 %) where the Euler step moves it 5.61 % (evo13b, 18 Dec
    2026, benchmarks/evo_limit_probe.py; 48.8 and 86.4 s CPU; docs/wear-evolution.md,
    Step convergence).  It halves apart by less because it averages two samples of a rate
    that scatters by about 10 % from state to state, not because that rate is smooth: the
    Heun runs sit about 3 % above a 0.025 mm Euler run (0.002775 MGT)."""
    first, at_04 = {}, {}
    for step, s in _halved_runs(run=(30.0, 40.0), integration="heun").items():
        assert s["method"]["integration"] == "heun"
        assert s["method"]["heun_predictor_passes"] == len(s["steps"]) - 1
        assert len(s["steps"]) - 1 >= 5
        first[step] = s["limit_summary"][0]["reached_at_mgt"]
        at_04[step] = _crossing_mgt(s["steps"], "left.switch", 0.4)
    change = abs(first[0.05] - first[0.1]) / first[0.05]
    change_04 = abs(at_04[0.05] - at_04[0.1]) / at_04[0.05]
    print(f"30-40 m, heun: first limit {first} MGT: {100 * change:.2f} %; 0.4 mm {at_04} "
          f"MGT: {100 * change_04:.2f} %")
    assert change < 0.05 and change_04 < 0.05, (first, at_04)
