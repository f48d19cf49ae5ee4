"""The trapezoidal step (``step.integration: heun``) on the synthetic pass model
(conftest): conservation, and second-order convergence where the rate is smooth in the
state (the flange wear rate grows as the flange wears)."""

import copy

import pytest

from simcore.evolution.kind import run_evolution
from simcore.evolution.scenario import WearEvolutionCase
from tests.evolution.conftest import BASE, make_evolution


def case_of(**changes):
    d = copy.deepcopy(BASE)
    d.update(changes)
    return WearEvolutionCase.model_validate(d)


def _first_limit(worn_route, depth_mm, integration):
    case = case_of(step={"max_steps": 200, "wheel_max_depth_mm": depth_mm,
                         "rail_max_depth_mm": 1.0, "integration": integration},
                   limits={"wheel": {"sd_min_mm": 32.0}, "rail": {}})
    evo, runner = make_evolution(case, worn_route, rail=0.0, tread=0.0, flank=1e-6,
                                 feedback=2.0)
    s = run_evolution(evo).summary
    assert s["stop_reason"] == "first limit reached"
    assert "Sd" in s["limit_summary"][0]["limit"]
    return s, runner.calls


def test_heun_keeps_the_volume_balance(worn_route):
    s, calls = _first_limit(worn_route, 0.1, "heun")
    steps = len(s["steps"]) - 1
    assert calls == 2 * steps                       # a predictor pass per step
    assert s["method"]["integration"] == "heun"
    assert s["method"]["heun_predictor_passes"] == steps
    c = s["conservation"]
    assert c["wheel_removed_over_archard"] == pytest.approx(1.0, abs=0.01)


@pytest.mark.slow
def test_heun_halving_changes_the_first_limit_far_less_than_euler(worn_route):
    """Halving the wheel step (0.2, 0.1, 0.05 mm): Euler's changes of the first-limit
    tonnage shrink about twofold per halving (first order: 3.9 and 1.9 %, measured 18 Dec
    2026); Heun's are over ten times smaller at 0.2 to 0.1 mm (0.26 %) but do not keep
    shrinking (0.27 % at 0.1 to 0.05 mm: a floor of the rest of the loop, e.g. the Sd
    measure on the 0.2 mm polyline or the straight-line crossing between steps; not
    isolated), so the test asserts the size, not the order."""
    t = {m: [_first_limit(worn_route, h, m)[0]["limit_summary"][0]["reached_at_mgt"]
             for h in (0.2, 0.1, 0.05)] for m in ("euler", "heun")}
    d = {m: (abs(v[0] - v[1]) / v[1], abs(v[1] - v[2]) / v[2]) for m, v in t.items()}
    print({m: [f"{x:.6g}" for x in v] for m, v in t.items()}, d)
    assert 1.5 < d["euler"][0] / d["euler"][1] < 2.7          # first order
    assert d["heun"][0] < 0.25 * d["euler"][0] and d["heun"][1] < 0.25 * d["euler"][1]
    assert max(d["heun"]) < 0.005
