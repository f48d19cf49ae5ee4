"""Fixed against adaptive step (numerics.step_control) on the [VAMPIRE-Turnout] pass
(bench_turnout_pass.py's case: 1:9 R190 diverging, container wagon, tables cached): the
integration's CPU time and real-time ratio, and the accuracy of the headline numbers
against the fixed 0.25 ms and the refined fixed 0.125 ms runs.

    taskset -c 0 nice -n 10 .venv/bin/python benchmarks/bench_step_control.py --cache DIR \
        --speeds 20,50,100 [--track moving|moving_mass] [--rounds 2] [--json out.jsonl] \
        [--diagnose]

CPU: ``time.process_time()`` around every compiled integration call
(``kernels.run_chunk`` for the fixed step, ``step_control.run_chunk_adaptive`` for the
adaptive one) of one ``simulate()``, after one untimed run of each variant (compiles or
loads the kernels and the tables); the variants are run alternated, round by round, so
that they share the machine's load.  Accuracy (per speed, against ``fixed 0.125 ms``
and ``fixed 0.25 ms``): the largest EN 14363-filtered Q and Y over the wheels, the wear
energy per pass (J), the Archard wheel volume, and the largest raw (held) Q with the key
point it is nearest to.

``--profile-steps`` prints, for each adaptive run, where along the route (bins of the
vehicle's front position ``s`` [m], from the compiled calls of about ``chunk_time`` each)
the steps are taken: accepted and rejected steps, step calls, mean and shortest step, and
which error component limited the accepted steps there (the ``who`` counts of
``run_chunk_adaptive`` differenced call by call).

``--diagnose`` (needs the ``fixed 0.125 ms`` variant) also prints, for every other
variant, the wheel of its largest filtered Y and, at that sample, both runs' wheelset
lateral position and every patch (normal force, contact angle, penetration, lateral force
in the side frame), and the wheel whose wear energy differs most: where the difference
sits (docs/turnout-pass.md, "Adaptive step").
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

VARIANTS = {
    "fixed 0.25 ms": {"time_step": 2.5e-4},
    "fixed 0.125 ms": {"time_step": 1.25e-4},
    "adaptive": {"time_step": 2.5e-4, "step_control": "adaptive"},
    "adaptive substeps": {"time_step": 2.5e-4, "step_control": "adaptive",
                          "step_substeps": True},
}


def headline(res) -> dict:
    summ = res.summary
    m = res.metrics
    kp = {k: float(v) for k, v in summ["turnout"].get("key_points", {}).items()
          if isinstance(v, (int, float))}
    e = max(summ["maxima"]["vertical_force"], key=lambda e: e["raw"]["value"] or 0.0)
    pos = e["raw"]["position"]
    near = ""
    if pos is not None and kp:
        name, at = min(kp.items(), key=lambda kv: abs(kv[1] - pos))
        near = f"{name} {pos - at:+.2f} m"
    return {"Q_filt": m.get("max_vertical_force"), "Y_filt": m.get("max_lateral_force"),
            "energy": m.get("energy_J"), "archard": m.get("archard_wheel_volume_m3"),
            "Q_raw": e["raw"]["value"], "Q_raw_near": near,
            "flags": sorted(f["name"] for f in summ["quality"]["flags"]),
            "steps": summ["run"]["steps"], "step_control": summ["run"].get("step_control"),
            "simulated": summ["run"]["simulated_time"]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cache", required=True, help="contact-table cache folder")
    p.add_argument("--speeds", default="20,50,100", help="[km/h], comma separated")
    p.add_argument("--track", choices=("rigid", "moving", "moving_mass"), default="rigid")
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--variants", default=",".join(VARIANTS))
    p.add_argument("--rtol", type=float, help="numerics.step_rtol of the adaptive run")
    p.add_argument("--atol-displacement", type=float)
    p.add_argument("--atol-velocity", type=float)
    p.add_argument("--dt-max", type=float, help="numerics.time_step_max [s]")
    p.add_argument("--error-bodies", choices=("all", "wheelsets"),
                   help="numerics.step_error_bodies of the adaptive run")
    p.add_argument("--force-rtol", type=float, help="numerics.step_force_rtol of the adaptive "
                   "run (0: no contact-force estimate)")
    p.add_argument("--json", help="append one JSON line per run here")
    p.add_argument("--no-untimed", action="store_true",
                   help="no untimed first run (the first CPU figures then include compiling "
                   "and table loading; for --profile-steps)")
    p.add_argument("--profile-steps", type=float, default=0.0, metavar="BIN_M",
                   help="print the adaptive runs' steps and limiting error terms in bins "
                   "of BIN_M metres along the route")
    p.add_argument("--diagnose", action="store_true",
                   help="print where each variant's Y and wear energy differ from fixed 0.125 ms")
    args = p.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_turnout_pass import case

    import simcore.dynamics.integrate as integrate
    import simcore.dynamics.step_control as sc
    from simcore.analyses.turnout_pass import TurnoutPassCase, simulate

    spent = [0.0]

    def timed(f):
        def g(*a):
            t = time.process_time()
            out = f(*a)
            spent[0] += time.process_time() - t
            return out
        return g

    integrate.kn.run_chunk = timed(integrate.kn.run_chunk)
    records = {}
    if args.diagnose:
        import simcore.analyses.turnout_pass as tp

        integrate_pass = tp._integrate

        def keep(*a, **kw):
            records["last"] = integrate_pass(*a, **kw)
            return records["last"]

        tp._integrate = keep
    compiled = sc.run_chunk_adaptive
    sc.run_chunk_adaptive = timed(sc.run_chunk_adaptive)
    calls = []
    if args.profile_steps > 0:
        sc.run_chunk_adaptive = profiled(sc.run_chunk_adaptive, calls, compiled.py_func)
    adaptive_extra = {k: v for k, v in (("step_rtol", args.rtol),
                                        ("step_atol_displacement", args.atol_displacement),
                                        ("step_atol_velocity", args.atol_velocity),
                                        ("time_step_max", args.dt_max),
                                        ("step_error_bodies", args.error_bodies),
                                        ("step_force_rtol", args.force_rtol))
                      if v is not None}
    names = [v.strip() for v in args.variants.split(",")]
    for speed in (float(x) for x in args.speeds.split(",")):
        base = case(argparse.Namespace(speed=speed, track=args.track, dt=2.5e-4,
                                       table_points=481, no_figures=True)).model_dump(
                                           by_alias=True)
        cases = {}
        for name in names:
            d = json.loads(json.dumps(base))
            d["numerics"].update(VARIANTS[name])
            if name.startswith("adaptive"):
                d["numerics"].update(adaptive_extra)
            cases[name] = TurnoutPassCase.model_validate(d)
        for name in names if not args.no_untimed else ():  # untimed: kernels and tables
            simulate(cases[name], cache_dir=args.cache)
        results = {}
        for r in range(args.rounds):
            for name in names:
                spent[0] = 0.0
                res = simulate(cases[name], cache_dir=args.cache)
                load = " ".join(open("/proc/loadavg").read().split()[:3])
                h = headline(res)
                h.update(speed=speed, track=args.track, variant=name, round=r,
                         cpu_integration=spent[0], load=load,
                         real_time_ratio_cpu=h["simulated"] / spent[0])
                results.setdefault(name, []).append(h)
                if args.diagnose:
                    records[name] = (records["last"], res)
                if calls:
                    print_step_profile(speed, name, calls, args.profile_steps, res)
                    calls.clear()
                sc_ = h["step_control"] or {}
                extra = (f", {sc_.get('accepted_steps')} accepted / "
                         f"{sc_.get('rejected_steps')} rejected ({sc_.get('rejected_by_force_lag')} "
                         f"by the force lag, {sc_.get('rejected_by_failure')} failed) / "
                         f"{sc_.get('step_calls')} "
                         f"step calls, h {sc_.get('smallest_step'):.3g}"
                         f"-{sc_.get('largest_step'):.3g} s, limited by {sc_.get('limited_by')}" if sc_.get("mode") == "adaptive"
                         else f", {h['steps']} steps")
                print(f"{speed:5.0f} km/h {args.track} {name:20s} round {r}: integration CPU "
                      f"{spent[0]:.3f} s ({h['real_time_ratio_cpu']:.2f}x real time){extra}, "
                      f"load {load}", flush=True)
                if args.json:
                    with open(args.json, "a") as f:
                        f.write(json.dumps(h, default=float) + "\n")
        last = {n: v[-1] for n, v in results.items()}
        for ref in ("fixed 0.125 ms", "fixed 0.25 ms"):
            if ref not in last:
                continue
            R = last[ref]
            for name, h in last.items():
                if name == ref:
                    continue
                parts = []
                for k in ("Q_filt", "Y_filt", "energy", "archard", "Q_raw"):
                    a, b = h.get(k), R.get(k)
                    if a is None or b is None:
                        parts.append(f"{k} n/a")
                        continue
                    parts.append(f"{k} {a:.4g} ({100 * (a - b) / abs(b):+.2f} %)")
                print(f"{speed:5.0f} km/h {name:20s} vs {ref}: " + ", ".join(parts)
                      + f"; raw Q near {h['Q_raw_near']} (ref {R['Q_raw_near']}); "
                      f"flags {h['flags']} (ref {R['flags']})", flush=True)
        if args.diagnose and "fixed 0.125 ms" in records:
            for name in names:
                if name != "fixed 0.125 ms":
                    diagnose(speed, name, records[name], records["fixed 0.125 ms"])


def profiled(f, calls, py_func):
    """``f`` (run_chunk_adaptive) recording per call: start and end time [s], the
    controller's accepted / rejected / step-call counts and the ``who`` counts
    (module docstring, ``--profile-steps``)."""
    import inspect

    import numpy as np

    import simcore.dynamics.step_control as sc

    sig = inspect.signature(py_func)

    def g(*a):
        b = sig.bind(*a).arguments
        ctrl, who = b["ctrl"], b["who"]
        before = (ctrl[sc.C_T], ctrl[sc.C_ACCEPTED], ctrl[sc.C_REJECTED], ctrl[sc.C_CALLS],
                  who.copy())
        out = f(*a)
        calls.append({"t0": before[0], "t1": ctrl[sc.C_T], "s_start": b["s_start"],
                      "V": b["V"], "nb": b["mass"].size, "accepted": ctrl[sc.C_ACCEPTED] - before[1],
                      "rejected": ctrl[sc.C_REJECTED] - before[2],
                      "calls": ctrl[sc.C_CALLS] - before[3], "who": who - before[4],
                      "hmin": float(np.min(b["out_hmin"][b["i_out"]:out[2]]))
                      if out[2] > b["i_out"] else np.nan})
        return out
    return g


def _who_label(i, r, k, nb):
    import simcore.dynamics.step_control as sc

    if i >= nb and r == sc.N_TRACK_STATES:
        return f"ws{i - nb + 1} force lag"
    if i >= nb:
        return f"ws{i - nb + 1} {sc.TRACK_NAMES[r]}{'_v' if k else ''}"
    return f"body{i} {sc.DOF_NAMES[r]}{'_v' if k else ''}"


def print_step_profile(speed, name, calls, bin_m, res) -> None:
    """The adaptive run's steps in bins of ``bin_m`` [m] of the front position, with the
    three components that limited most accepted steps there, and the whole run's split
    between the turnout (switch toe to crossing end) and plain track."""
    import numpy as np

    kp = {k: float(v) for k, v in res.summary["turnout"].get("key_points", {}).items()
          if isinstance(v, (int, float))}
    nb = calls[0]["nb"]
    bins = {}
    for c in calls:
        s_mid = c["s_start"] + c["V"] * 0.5 * (c["t0"] + c["t1"])
        k = int(np.floor(s_mid / bin_m))
        b = bins.setdefault(k, {"accepted": 0, "rejected": 0, "calls": 0, "dt": 0.0,
                                "who": np.zeros_like(c["who"]), "hmin": np.inf})
        b["accepted"] += c["accepted"]
        b["rejected"] += c["rejected"]
        b["calls"] += c["calls"]
        b["dt"] += c["t1"] - c["t0"]
        b["who"] += c["who"]
        b["hmin"] = min(b["hmin"], c["hmin"])
    print(f"{speed:5.0f} km/h {name}: steps along the route (key points "
          + ", ".join(f"{k} {v:.1f}" for k, v in sorted(kp.items(), key=lambda kv: kv[1]))
          + ")", flush=True)
    total = np.zeros_like(calls[0]["who"])
    for k in sorted(bins):
        b = bins[k]
        total += b["who"]
        w = b["who"]
        n = w.sum()
        top = []
        for flat in np.argsort(w, axis=None)[::-1][:3]:
            i, r, kk = np.unravel_index(flat, w.shape)
            if w[i, r, kk] == 0:
                break
            top.append(f"{_who_label(i, r, kk, nb)} {100 * w[i, r, kk] / max(n, 1):.0f}%")
        hmean = b["dt"] / max(b["accepted"], 1)
        print(f"    s {k * bin_m:6.1f}-{(k + 1) * bin_m:6.1f} m: {b['accepted']:6.0f} acc "
              f"{b['rejected']:5.0f} rej {b['calls']:6.0f} calls, h mean {1e3 * hmean:.3f} ms "
              f"min {1e3 * b['hmin']:.3f} ms; " + ", ".join(top), flush=True)


def diagnose(speed, name, run, ref) -> None:
    """Print where ``run`` = (RunRecord, result) differs from ``ref``: the wheel of its
    largest filtered Y with both runs' patches there, and the wheel whose wear energy
    differs most (module docstring)."""
    import numpy as np

    from simcore.dynamics.patch_record import PR_DELTA, PR_FLAT, PR_N, PR_PART, PR_PEN
    from simcore.indices.filtering import FORCE_LOWPASS_HZ, lowpass

    (rec, res), (rrec, rres) = run, ref
    fs = 1.0 / (rec.t[1] - rec.t[0])
    Y = np.abs(lowpass(rec.wheel[..., 3], fs, FORCE_LOWPASS_HZ, axis=0))
    Yr = np.abs(lowpass(rrec.wheel[..., 3], fs, FORCE_LOWPASS_HZ, axis=0))
    i, w, sd = np.unravel_index(int(np.argmax(Y)), Y.shape)
    print(f"{speed:5.0f} km/h {name}: largest filtered Y {Y[i, w, sd] / 1e3:.1f} kN on "
          f"wheelset {w + 1} side {sd} at s = {rec.ws[i, w, 5]:.2f} m (ref there "
          f"{Yr[i, w, sd] / 1e3:.1f} kN); wheelset y {1e3 * rec.ws[i, w, 0]:.4f} mm "
          f"(ref {1e3 * rrec.ws[i, w, 0]:.4f} mm)", flush=True)
    for label, r in ((name, rec), ("fixed 0.125 ms", rrec)):
        for P in r.patch[i, w, sd]:
            if P[PR_N] > 0.0:
                print(f"    {label:20s} patch part {P[PR_PART]:.0f}: N {P[PR_N] / 1e3:.1f} kN, "
                      f"angle {np.degrees(P[PR_DELTA]):.1f} deg, pen {1e6 * P[PR_PEN]:.2f} um, "
                      f"lateral {P[PR_FLAT] / 1e3:.1f} kN", flush=True)
    if name in ("adaptive", "adaptive substeps") and rec.step_min is not None:
        print(f"    steps in that interval: {rec.step_count[i]}, shortest "
              f"{rec.step_min[i]:.3g} s", flush=True)
    wheels = res.summary["wear"]["wheels"]
    rwheels = rres.summary["wear"]["wheels"]
    diff = {k: wheels[k]["energy_J"]["total"] - rwheels[k]["energy_J"]["total"] for k in wheels}
    k = max(diff, key=lambda k: abs(diff[k]))
    print(f"    wear energy: {k} differs most, {diff[k]:+.0f} J (tread "
          f"{wheels[k]['energy_J']['tread']:.0f} vs {rwheels[k]['energy_J']['tread']:.0f}, "
          f"flange {wheels[k]['energy_J']['flange']:.0f} vs "
          f"{rwheels[k]['energy_J']['flange']:.0f} J)", flush=True)


if __name__ == "__main__":
    main()
