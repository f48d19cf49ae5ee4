"""Where a convergence case's wear energy and filtered forces differ between time steps.

One case of ``benchmarks/convergence.py --quick`` (its scenario, tables from ``--cache``) run
at each step of ``--dts`` [s] on ``--track``; its run record kept.  Printed per run: CPU
[s], energy_J, peak filtered Q and Y with their wheel and key point; the frictional energy
``max(0, -(Fx xi + Fy eta + Mz phi))`` [J] of every wheel from the patch records at the
samples (the pass's ``energy_J`` quadrature), split by creepage (xi, eta, phi) and by rail
part, and per ``--bin`` m of each wheelset's own s (relative to the switch toe).
``--numerics JSON`` is merged into every run's numerics (a diagnostic variant, e.g.
``{"contact_damping": 1.0}``); ``--wheel ws1.right --from A --to B`` prints that wheel's
samples (s relative to the toe) with each patch (rail part, N, penetration, wheel and rail
coordinates, contact angle, dissipation), with ``--scan`` also the look-up held still there::

    NUMBA_CACHE_DIR=... nice -n 10 .venv/bin/python benchmarks/conv_diagnose.py \\
        --turnout uk_56e1_r245_1_9_25 --route through --direction facing --speed 40 \\
        --dts 2.5e-4,1.25e-4 --cache CACHE
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def run(case: dict, dt: float, table_points: int, spacing: float, cache: str, extra=None,
        spacing_out=None):
    import convergence as cv

    from simcore.analyses import turnout_pass as tp

    kept = {}
    integrate = tp._integrate

    def keep(*a, **k):
        kept["rec"] = integrate(*a, **k)
        kept["setup"] = a[1]
        return kept["rec"]

    tp._integrate = keep
    try:
        num = {"time_step": dt, "table_points": table_points, "section_spacing": spacing,
               "section_placement": "design", "contact_damping": 0.0, **(extra or {})}
        d = cv.scenario(case, num)
        if spacing_out:
            d["output"]["sample_spacing"] = spacing_out
        c0 = time.process_time()
        res = tp.simulate(tp.TurnoutPassCase.model_validate(d), cache_dir=cache)
        cpu = time.process_time() - c0
    finally:
        tp._integrate = integrate
    return res, kept["rec"], kept["setup"], cpu


def energies(rec):
    """(n, NW, 2, K) dissipation per patch [W/(m/s)] = [N] split into xi, eta, phi, and ds."""
    from simcore.dynamics.patch_record import PR_ETA, PR_FX, PR_FY, PR_MZ, PR_PHI, PR_XI
    P = rec.patch
    parts = {"xi": -P[..., PR_FX] * P[..., PR_XI], "eta": -P[..., PR_FY] * P[..., PR_ETA],
             "phi": -P[..., PR_MZ] * P[..., PR_PHI]}
    ds = np.gradient(rec.ws[:, :, 5], axis=0)
    return parts, ds


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--turnout", required=True)
    p.add_argument("--route", required=True)
    p.add_argument("--direction", required=True)
    p.add_argument("--speed", type=float, required=True)
    p.add_argument("--dts", default="2.5e-4,1.25e-4")
    p.add_argument("--table-points", type=int, default=481)
    p.add_argument("--section-spacing", type=float, default=1.0)
    p.add_argument("--cache", required=True)
    p.add_argument("--numerics", help="JSON merged into every run's numerics (a variant)")
    p.add_argument("--track", default="rigid", choices=("rigid", "moving", "moving_mass"))
    p.add_argument("--sample-spacing", type=float, help="output sample spacing [m]")
    p.add_argument("--bin", type=float, default=2.0)
    p.add_argument("--wheel")
    p.add_argument("--from", dest="s_from", type=float)
    p.add_argument("--to", dest="s_to", type=float)
    p.add_argument("--scan", action="store_true", help="with --wheel: the look-up held "
                   "still over --from..--to at the first sample's state "
                   "(flag_patches.held_scan)")
    args = p.parse_args()
    import convergence as cv

    from simcore.dynamics.patch_record import PR_DELTA, PR_N, PR_PART, PR_PEN, PR_YR, PR_YW

    veh, load = cv.VEHICLES[args.turnout]
    case = {"turnout": args.turnout, "route": args.route, "direction": args.direction,
            "speed_kmh": args.speed, "vehicle": veh, "load": load, "quick": True,
            "track": args.track}
    bins_all = {}
    for dt in (float(x) for x in args.dts.split(",")):
        res, rec, setup, cpu = run(case, dt, args.table_points, args.section_spacing, args.cache,
                                    json.loads(args.numerics) if args.numerics else None,
                                    args.sample_spacing)
        h = cv.headline(res)
        kp = {k: float(v) for k, v in res.summary["turnout"].get("key_points", {}).items()
              if isinstance(v, (int, float))}
        toe = kp.get("switch_toe", kp.get("switch_toe_1", 0.0))
        print(f"\n=== dt {dt:g} s: CPU {cpu:.0f} s, energy_J {h['energy']:.1f}, "
              f"Q {h['Q'] / 1e3:.2f} kN ({h['Q_filtered_at']['wheel']} "
              f"{h['Q_filtered_at']['near']}),"
              f" Y {h['Y'] / 1e3:.2f} kN ({h['Y_filtered_at']['wheel']} "
              f"{h['Y_filtered_at']['near']}); key points rel. toe "
              + ", ".join(f"{k} {v - toe:.1f}"
                          for k, v in sorted(kp.items(), key=lambda kv: kv[1])),
              flush=True)
        parts, ds = energies(rec)
        T = sum(parts.values())
        Tpos = np.maximum(T.sum(axis=-1), 0.0)      # per wheel, floored as the wear code
        NW = rec.ws.shape[1]
        names = setup.tables[int(setup.system.ws_table[0])].part_names
        for w in range(NW):
            for sd in range(2):
                e = {k: float((v[:, w, sd].sum(axis=-1) * ds[:, w]).sum())
                     for k, v in parts.items()}
                byp = {}
                for k in range(rec.patch.shape[3]):
                    pi = rec.patch[:, w, sd, k, PR_PART].astype(int)
                    for part in np.unique(pi[pi > 0]):
                        m = pi == part
                        byp[part - 1] = byp.get(part - 1, 0.0) + float(
                            (T[:, w, sd, k] * ds[:, w] * m).sum())
                pn = {names[sd][q] if q < len(names[sd]) else q: round(v) for q, v in byp.items()}
                e_pos = float((Tpos[:, w, sd] * ds[:, w]).sum())
                print(f"  ws{w + 1}.{'LR'[sd]}: E+ {e_pos:7.1f} J "
                      f"(xi {e['xi']:.0f}, eta {e['eta']:.0f}, phi {e['phi']:.0f}); by part {pn}")
        srel = rec.ws[:, :, 5] - toe
        lo, hi = np.floor(srel.min() / args.bin) * args.bin, srel.max()
        bins = {}
        for a in np.arange(lo, hi, args.bin):
            row = []
            for w in range(NW):
                m = (srel[:, w] >= a) & (srel[:, w] < a + args.bin)
                row.append([float((Tpos[m, w, sd] * ds[m, w]).sum()) for sd in range(2)])
            bins[round(float(a), 3)] = row
        bins_all[dt] = bins
        if args.wheel:
            w = int(args.wheel[2]) - 1
            sd = 0 if args.wheel.endswith("left") else 1
            m = (srel[:, w] >= args.s_from) & (srel[:, w] <= args.s_to)
            if args.scan:
                from flag_patches import held_scan

                held_scan(setup, rec, int(np.flatnonzero(m)[0]), w, sd, args.s_from + toe,
                          args.s_to + toe)
            for i in np.flatnonzero(m):
                pats = []
                for k in range(rec.patch.shape[3]):
                    q = rec.patch[i, w, sd, k]
                    if q[PR_N] > 0:
                        pats.append(f"[{names[sd][int(q[PR_PART]) - 1]} N {q[PR_N] / 1e3:.1f} "
                                    f"pen {q[PR_PEN] * 1e6:.0f}um yw {q[PR_YW] * 1e3:.1f} "
                                    f"yr {q[PR_YR] * 1e3:.1f} d {np.degrees(q[PR_DELTA]):.1f} "
                                    f"T {T[i, w, sd, k]:.0f}]")
                print(f"    s {srel[i, w]:7.3f} y {rec.ws[i, w, 0] * 1e3:6.2f} mm yaw "
                      f"{rec.ws[i, w, 3] * 1e3:6.2f} mrad Y {rec.wheel[i, w, sd, 0] / 1e3:6.1f} "
                      f"Q {rec.wheel[i, w, sd, 1] / 1e3:6.1f} T+ {Tpos[i, w, sd]:7.1f} "
                      + " ".join(pats))
    dts = list(bins_all)
    if len(dts) > 1:
        print(f"\nEnergy per {args.bin:g} m bin (s rel. switch toe) and wheel [J], runs {dts}; "
              "bins where any wheel differs by > 2 J:")
        b0 = bins_all[dts[0]]
        for a in b0:
            rows = [bins_all[d].get(a) for d in dts]
            if any(r is None for r in rows):
                continue
            diff = max(abs(rows[j][w][sd] - rows[0][w][sd]) for j in range(1, len(rows))
                       for w in range(len(rows[0])) for sd in range(2))
            if diff > 2.0:
                print(f"  {a:7.1f}: " + " | ".join(
                    " ".join(f"{r[w][0]:.0f}/{r[w][1]:.0f}" for w in range(len(r))) for r in rows))


if __name__ == "__main__":
    main()
