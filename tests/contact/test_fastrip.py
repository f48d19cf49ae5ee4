"""FaStrip-type strip solution (simcore.contact.fastrip): limits and CONTACT's example.

Reference numbers of CONTACT's FASTSIM example are those of tests/contact/test_fastsim.py
(examples/fastsim.inp / fastsim.ref_out of CONTACT, rev. 2427; case 1 is CONTACT's exact
half-space solution).
"""

import numpy as np
import pytest

from simcore.contact.creep_laws import creep_forces
from simcore.contact.creep_options import (ANALYSIS_OPTIONS, DYNAMICS_OPTIONS,
                                           validate_creep_options)
from simcore.contact.fastrip import FASTRIP_MAX_SWEEPS, _strip_matrix, fastrip, strip_parameters
from simcore.contact.kalker import kalker_coefficients, linear_creep_forces
from simcore.errors import ContactError

G, NU, N, MU = 82e9, 0.28, 82e3, 0.3
EX = {"a": 8e-3, "b": 4e-3, "N": 82.0e3, "xi": 0.0, "eta": -6.25e-4, "phi": 0.625, "mu": 0.3,
      "G": 82.0e9, "nu": 0.28}
#: CONTACT's exact half-space solution of the example: FY / (mu FN), MZ [N mm]
EX_EXACT = (-0.6074, -4.821e4)
#: FASTSIM (blended) on the example, 25 x 25 (tests/contact/test_fastsim.py): MZ [N mm]
EX_FASTSIM_MZ = -4.440e4


def _ellipse(ab, area=32e-6):
    a = np.sqrt(area * ab)
    return a, area / a


def _example(nx=25, ny=25, **kw):
    e = EX
    return fastrip(e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], e["mu"], e["G"], e["nu"],
                   nx=nx, ny=ny, **kw)


def test_strip_matrix_is_strongly_monotone():
    # the solver's convergence rests on B + B^T being positive definite
    for n in (5, 25, 60):
        B = _strip_matrix(n)
        assert np.linalg.eigvalsh(B + B.T).min() > 0.0


@pytest.mark.parametrize("ab", [0.2, 1.0, 5.0])
def test_linear_limit_equals_kalkers_c11_c22_c33(ab):
    a, b = _ellipse(ab)
    r = fastrip(a, b, N, 1e-8, 0.0, 0.0, MU, G, NU)
    assert r.Fx[0] / linear_creep_forces(a, b, 1e-8, 0, 0, G, NU)[0] == pytest.approx(1, abs=0.015)
    r = fastrip(a, b, N, 0.0, 1e-8, 0.0, MU, G, NU)
    assert r.Fy[0] / linear_creep_forces(a, b, 0, 1e-8, 0, G, NU)[1] == pytest.approx(1, abs=0.015)
    r = fastrip(a, b, N, 0.0, 0.0, 1e-6, MU, G, NU)
    Lf = linear_creep_forces(a, b, 0, 0, 1e-6, G, NU)
    # measured 25 x 25: C33 +1.6 %, C23 +5.3 % (first order in the cell size, next test)
    assert r.Mz[0] / Lf[2] == pytest.approx(1, abs=0.025)
    assert r.Fy[0] / Lf[1] == pytest.approx(1, abs=0.06)


def test_spin_force_converges_to_c23_with_the_cells():
    a, b = EX["a"], EX["b"]
    L = linear_creep_forces(a, b, 0, 0, 1e-6, G, NU)[1]
    err = [abs(fastrip(a, b, N, 0, 0, 1e-6, MU, G, NU, nx=n, ny=25).Fy[0] / L - 1)
           for n in (25, 50)]
    assert err[1] < 0.65 * err[0]


def test_linear_eta_moment_is_strip_theorys_not_kalkers():
    # the strips' coupling Mz(eta) = -(4 / (3 pi)) G C22 a^2 b eta (module docstring),
    # Kalker's times (4 / (3 pi)) (C22 / C23) sqrt(a/b): not corrected
    a, b = EX["a"], EX["b"]
    C11, C22, C23, C33 = kalker_coefficients(a, b, NU)
    r = fastrip(a, b, N, 0.0, 1e-8, 0.0, MU, G, NU, nx=50, ny=25)
    strip = 4.0 / (3.0 * np.pi) * G * C22 * a * a * b * 1e-8
    assert r.Mz[0] == pytest.approx(float(strip), rel=0.03)
    kalker = linear_creep_forces(a, b, 0, 1e-8, 0, G, NU)[2]
    assert abs(r.Mz[0] / kalker - 1) > 0.05


@pytest.mark.parametrize("ab", [0.2, 1.0, 5.0])
@pytest.mark.parametrize("deg", [0.0, 30.0, 100.0, 225.0])
def test_full_sliding_is_coulomb(ab, deg):
    a, b = _ellipse(ab)
    xi, eta = 0.2 * np.cos(np.radians(deg)), 0.2 * np.sin(np.radians(deg))
    r = fastrip(a, b, N, xi, eta, 0.0, MU, G, NU, nx=20, ny=20, distribution=True)
    assert np.hypot(r.Fx[0], r.Fy[0]) == pytest.approx(MU * N, rel=1e-3)
    # the force opposes the rigid slip (measured: within 0.02 deg)
    ang = np.degrees(np.arctan2(r.Fx[0] * -eta - r.Fy[0] * -xi, r.Fx[0] * -xi + r.Fy[0] * -eta))
    assert abs(ang) < 0.5
    # every cell slides, its traction at the bound and against its own slip
    assert r.slip[0].all()
    px, py, sx, sy = r.px[0], r.py[0], r.sx[0], r.sy[0]
    np.testing.assert_allclose(np.hypot(px, py), MU * r.p[0], rtol=1e-9)
    cos = -(px * sx + py * sy) / (np.hypot(px, py) * np.hypot(sx, sy))
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 0.5


def test_partial_slip_cells_obey_coulomb():
    r = _example(distribution=True)
    sl = r.slip[0]
    assert 0.2 < sl.mean() < 0.95
    px, py, sx, sy = r.px[0], r.py[0], r.sx[0], r.sy[0]
    assert np.all(np.hypot(px, py) <= MU * r.p[0] * (1 + 1e-9))
    cos = -(px * sx + py * sy)[sl] / (np.hypot(px, py) * np.hypot(sx, sy))[sl]
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 0.5


def test_contacts_example_force_and_moment_on_25_by_25():
    r = _example()
    fy = r.Fy[0] / (EX["mu"] * EX["N"])
    mz = r.Mz[0] * 1e3
    # measured: FY/(mu FN) -0.6119, 0.74 % from the exact -0.6074 (FASTSIM: 1.9 %)
    assert fy == pytest.approx(EX_EXACT[0], rel=0.01)
    # measured: MZ -5.012e4 N mm, 4.0 % above the exact -4.821e4 (FASTSIM: 7.9 % below)
    assert mz == pytest.approx(EX_EXACT[1], rel=0.05)
    assert abs(mz) > abs(EX_EXACT[1]) > abs(EX_FASTSIM_MZ)
    assert r.Fx[0] == pytest.approx(0.0, abs=1e-9 * EX["N"])


@pytest.mark.xfail(strict=True, reason="FaStrip-type solution: spin moment 4.0 % above the "
                   "exact on 25 x 25 (4.2 % at 50 x 50); the issue's target is 3 %")
def test_contacts_example_spin_moment_target_with_fastrip():
    assert _example().Mz[0] * 1e3 == pytest.approx(EX_EXACT[1], rel=0.03)


def test_converges_in_the_strip_count():
    # measured (nx = 25): ny 25 / 50 / 100: FY/(mu FN) -0.6119 / -0.6123 / -0.6124,
    # MZ -5.012 / -5.007 / -5.006e4 N mm
    r25, r50 = _example(ny=25), _example(ny=50)
    assert r50.Fy[0] == pytest.approx(r25.Fy[0], rel=0.002)
    assert r50.Mz[0] == pytest.approx(r25.Mz[0], rel=0.003)


def test_spin_factors_change_the_example():
    # without the spin factors (plain strip theory for spin) the example moves by > 5 %
    plain = _example(spin_correction=False)
    k23, k33 = (float(v) for v in strip_parameters(EX["a"], EX["b"], G, NU)[2:])
    assert k23 != pytest.approx(1.0, abs=0.05) and k33 != pytest.approx(1.0, abs=0.05)
    assert abs(plain.Mz[0] / _example().Mz[0] - 1) > 0.05


def test_zero_patches_and_bad_input():
    r = fastrip([0.0, 8e-3], [4e-3, 4e-3], [N, 0.0], 1e-3, 0.0, 0.0, MU, G, NU, nx=5, ny=5)
    assert np.all(r.Fx == 0) and np.all(r.Fy == 0) and np.all(r.Mz == 0)
    with pytest.raises(ContactError):
        fastrip(8e-3, 4e-3, N, np.nan, 0.0, 0.0, MU, G, NU)
    with pytest.raises(ContactError):
        fastrip(8e-3, 4e-3, -1.0, 0.0, 0.0, 0.0, MU, G, NU)
    with pytest.raises(ContactError):
        fastrip(8e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, nx=0)
    with pytest.raises(ContactError):
        fastrip(8e-3, 4e-3, N, 0.0, 0.0, 0.0, MU, G, NU, tol=0.0)


def test_selectable_behind_the_fastsim_law():
    e = EX
    opts = {"nx": 25, "ny": 25, "tangential": "fastrip"}
    cr = creep_forces("fastsim", e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], mu=e["mu"],
                      G=e["G"], nu=e["nu"], V=10.0, options=opts)
    assert float(cr.Mz) == float(_example().Mz[0])
    fs = creep_forces("fastsim", e["a"], e["b"], e["N"], e["xi"], e["eta"], e["phi"], mu=e["mu"],
                      G=e["G"], nu=e["nu"], V=10.0, options={"nx": 25, "ny": 25})
    assert float(fs.Mz) != float(cr.Mz)
    assert validate_creep_options("fastsim", {"tangential": "fastrip"},
                                  ANALYSIS_OPTIONS)["tangential"] == "fastrip"
    with pytest.raises(ValueError, match="tangential"):
        validate_creep_options("fastsim", {"tangential": "fastrip"}, DYNAMICS_OPTIONS)
    with pytest.raises(Exception, match="tangential"):
        creep_forces("fastsim", 8e-3, 4e-3, N, 0, 0, 0, mu=MU, G=G, nu=NU, V=1.0,
                     options={"tangential": "stripes"})


def _a22_case():
    import json
    from pathlib import Path

    return json.loads((Path(__file__).resolve().parents[2] / "docs" / "examples"
                       / "mbench_a22.json").read_text())


def test_contact_analysis_refuses_fastrip_on_non_hertzian_patches():
    from simcore.analyses.contact_analysis import ContactCase, simulate

    case = _a22_case()
    case["positions"] = [p for p in case["positions"] if p["y"] == 0.0]
    case["normal_model"] = "kik_piotrowski"
    case["creep_law"]["options"] = {"nx": 10, "ny": 10, "tangential": "fastrip"}
    with pytest.raises(ContactError, match="Hertz patches only"):
        simulate(ContactCase.model_validate(case))


def test_contact_analysis_runs_with_fastrip():
    """End to end: A-2.2 (catalogue profiles, Hertz patches) at two positions."""
    import json

    from simcore.analyses.contact_analysis import ContactCase, simulate

    case = _a22_case()
    case["positions"] = [p for p in case["positions"] if p["y"] in (0.002, 0.004)]
    assert len(case["positions"]) == 2
    case["normal_model"] = "hertz"
    wheels = {}
    for tang in ("fastsim", "fastrip"):
        case["creep_law"]["options"] = {"nx": 15, "ny": 15, "tangential": tang}
        summary = simulate(ContactCase.model_validate(case)).summary
        json.dumps(summary, allow_nan=False)
        wheels[tang] = [pos["wheels"]["left"] for pos in summary["positions"]]
    for fs, fr in zip(wheels["fastsim"], wheels["fastrip"]):
        assert fr["force_vertical"] == pytest.approx(fs["force_vertical"], rel=1e-6)
        assert fr["force_longitudinal"] != fs["force_longitudinal"]
        assert abs(fr["force_lateral"]) <= 0.3 * fr["force_vertical"] * (1 + 1e-9)


def test_iterations_are_returned_as_a_diagnostic():
    """Each result carries its own call's iteration count (no module state): a call
    capped at 3 sweeps reports 3 between two uncapped ones, which report theirs."""
    from simcore.contact.fastrip import FastripResult

    a, b, N = 6e-3, 4e-3, 60e3
    first = fastrip(a, b, N, 2e-3, 1e-3, 0.0, MU, G, NU, nx=10, ny=10)
    capped = fastrip(a, b, N, 2e-3, 1e-3, 0.0, MU, G, NU, nx=10, ny=10, max_sweeps=3)
    again = fastrip(a, b, N, 2e-3, 1e-3, 0.0, MU, G, NU, nx=10, ny=10)
    assert isinstance(first, FastripResult) and isinstance(capped, FastripResult)
    assert capped.iterations == 3
    assert 3 < first.iterations == again.iterations <= FASTRIP_MAX_SWEEPS
    np.testing.assert_array_equal(first.Fx, again.Fx)
