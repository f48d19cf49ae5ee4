"""Where the first limit of a step-convergence case comes from, step by step (issue 13).

Runs the real-pass case of ``tests/evolution/test_convergence_real.py`` (laden timber
wagon, 40 km/h, UIC60-760-1:15 diverging, 61 table points, 5 m sections, 1 ms, curved
switch-rail lateral limit 0.5 mm) and records at every step: tonnage, the step length and
what set it (rail or wheel depth), the curved switch rail's lateral wear (largest, where)
and its lateral-wear *rate* the step used (the rate map's own lateral measure), the
crossing of the limit within the step (fraction, linear and on the rail map).

    python benchmarks/evo_limit_probe.py --out p.json --step 0.1 [--run-from 30 --run-to 40]
        [--mapping linear|histospline] [--rate-tol MM]

A diagnosis tool, not a test; nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import time


def build_case(step_mm, run_from, run_to, mapping, rate_tol, max_steps, extra_step=None):
    from simcore.evolution.scenario import WearEvolutionCase

    step = {"max_steps": max_steps, "rail_max_depth_mm": step_mm, "wheel_max_depth_mm": step_mm,
            "rate_change_tolerance_mm": rate_tol, "depth_mapping": mapping}
    step.update(extra_step or {})
    return WearEvolutionCase.model_validate({
        "turnout": {"catalogue": "uic60_760_1_15", "route": "diverging", "hand": "right",
                    "direction": "facing"},
        "traffic": [{"vehicle": {"catalogue": "timber_wagon_2axle", "load_state": "laden"},
                     "speed_kmh": 40.0, "passes_per_day": 20}],
        "horizon": {"years": 20},
        "step": step,
        "limits": {"rail": {"switch": {"vertical_mm": 6.0, "lateral_mm": 0.5}}},
        "run_from": run_from, "run_to": run_to, "figures": False,
        "numerics": {"section_spacing": 5.0, "table_points": 61, "time_step": 1e-3},
    })


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--step", type=float, default=0.1)
    ap.add_argument("--run-from", type=float, default=30.0)
    ap.add_argument("--run-to", type=float, default=40.0)
    ap.add_argument("--mapping", default="linear")
    ap.add_argument("--rate-tol", type=float, default=0.0)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--step-json", default=None, help="more step options, as JSON")
    args = ap.parse_args(argv)

    from simcore.evolution import loop
    from simcore.evolution.kind import run_evolution

    rows: list[dict] = []
    orig_rates, orig_record, orig_limits = (loop.Evolution._rates, loop.Evolution._record,
                                            loop.Evolution._limits)

    def _rates(self, outs, smooth, along_bins):
        res = orig_rates(self, outs, smooth, along_bins)
        rate, r_max, w_rates, w_max = res
        saved = [w.rail for w in self.worns]
        try:
            for w in self.worns:
                w.rail = rate
            lat_rate = self._rail_measures().get("left.switch", {})
        finally:
            for w, r in zip(self.worns, saved):
                w.rail = r
        iw = max(((i, w, sd) for i, r in enumerate(w_rates) for w in range(r.shape[0])
                  for sd in (0, 1)), key=lambda t: w_rates[t[0]][t[1]].max(axis=-1)[t[2]])
        self._probe = {"r_max_um_day": 1e6 * r_max, "w_max_um_day": 1e6 * w_max,
                       "w_max_label": loop.wheel_label(*iw),
                       "switch_lateral_rate_um_day": 1e3 * lat_rate.get("lateral_mm", 0.0),
                       "switch_lateral_rate_at_s": lat_rate.get("lateral_at_s"),
                       "rail_volume_per_pass_m3": [o.rail_volume for o in outs]}
        return res

    def _limits(self, prev, cur, prev_state, step, **kw):
        new = orig_limits(self, prev, cur, prev_state, step, **kw)
        self._probe_cross = [{k: c[k] for k in ("part", "limit", "reached_at_mgt", "value")}
                             for c in new]
        return new

    def _record(self, step, dt, m, extra):
        orig_record(self, step, dt, m, extra)
        sw = m["rails"].get("left.switch", {})
        rows.append({"step": step, "mgt": self.mgt, "passes": self.total_passes,
                     "dt_days": dt, **extra, "probe": getattr(self, "_probe", None),
                     "switch_lateral_mm": sw.get("lateral_mm"),
                     "switch_lateral_at_s": sw.get("lateral_at_s"),
                     "crossings": getattr(self, "_probe_cross", []),
                     "wheels_Sd": {k: v["Sd"] for k, v in m["wheels"].items()},
                     "cpu_s": time.process_time()})
        self._probe, self._probe_cross = None, []

    loop.Evolution._rates, loop.Evolution._record, loop.Evolution._limits = (
        _rates, _record, _limits)
    case = build_case(args.step, args.run_from, args.run_to, args.mapping, args.rate_tol,
                      args.steps, json.loads(args.step_json) if args.step_json else None)
    c0 = time.process_time()
    s = run_evolution(loop.Evolution(case)).summary
    out = {"args": vars(args), "cpu_s": time.process_time() - c0,
           "load_average": os.getloadavg(), "stop_reason": s["stop_reason"],
           "limit_summary": s["limit_summary"], "quality": s.get("quality"), "steps": rows}
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
    print(json.dumps({k: out[k] for k in ("cpu_s", "load_average", "stop_reason",
                                          "limit_summary")}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
