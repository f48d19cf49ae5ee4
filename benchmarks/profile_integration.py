"""Where the integration's CPU time goes, per step, by timing parts of the compiled step.

numba's compiled loop cannot be cProfiled, so this script records the state at
the start of every ``kernels.run_chunk`` call of one pass (the case of
``bench_integration_cpu.py``: seed turnout, 50 km/h, rigid track, tables cached)
and then, from a sample of those states, times with ``time.process_time()``:

- ``run_chunk``: the chunk itself (reference; the state evolves),
- ``step``: the same number of bare ``kernels.step`` calls (no substeps, no record),
- ``element_forces``, ``contact_forces``, ``body_accel_forces``: each alone,
  called once per step at the chunk's start state with ``s_ref`` advancing at
  the speed (the suspension and the wheelsets frozen: the cost of the calls,
  not a simulation),
- ``lookup_faded``: the eight wheel look-ups of a step alone,
- ``creep_law``: once per loaded patch of the start state, per step,

and counts the sample intervals whose steps were split (``substeps_needed``).

    taskset -c 0 .venv/bin/python benchmarks/profile_integration.py --cache DIR
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cache", required=True, help="contact-table cache folder")
    p.add_argument("--every", type=int, default=4, help="time every n-th chunk")
    args = p.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_turnout_pass import case

    import simcore.dynamics.integrate as integrate
    from simcore.analyses.turnout_pass import simulate

    kn = integrate.kn
    original = kn.run_chunk
    captured = []

    # the arguments a chunk changes (the state and the work arrays; the tables and
    # the outputs are shared)
    mutable = (3, 4, 5, 6, 7, 50, 51, 52, 53, 54, 55, 56, 57, 65, 67, 68)
    live = {}

    def copied(a):
        return [x.copy() if i in mutable else x for i, x in enumerate(a)]

    def capture(*a):
        captured.append(copied(a))
        live["out_sub"] = a[64]
        return original(*a)

    c = case(argparse.Namespace(speed=50.0, track="rigid", dt=2.5e-4, table_points=481,
                                no_figures=True))
    simulate(c, cache_dir=args.cache)  # compile / load tables
    kn.run_chunk = capture
    simulate(c, cache_dir=args.cache)
    kn.run_chunk = original

    step, element_forces, contact_forces = kn.step, kn.element_forces, kn.contact_forces
    body_accel_forces, lookup_faded = kn.body_accel_forces, kn.lookup_faded
    from simcore.dynamics.creep_kernels import creep_law
    from simcore.contact.track_tables import NFIELD

    @njit
    def loop_step(n, q, v, tr, trd, estate, t0, s_start, dt, V, pos0, mass, inertia, geo,
                  ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb, eparam, ws_body,
                  ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc,
                  t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, F, Fr, Cw, Kw,
                  kfac, rec, cg, ok):
        for k in range(n):
            step(q, v, tr, trd, estate, s_start + V * (t0 + k * dt), dt, V, pos0, mass,
                 inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb, eparam,
                 ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec,
                 t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, F, Fr, Cw, Kw,
                 kfac, rec, cg, ok)

    @njit
    def loop_elements(n, q, v, estate, t0, s_start, dt, V, pos0, geo, etype, ea, eb, epoint,
                      eda, edb, eparam, F):
        for k in range(n):
            element_forces(q, v, s_start + V * (t0 + k * dt), V, pos0, geo, etype, ea, eb,
                           epoint, eda, edb, eparam, estate, False, F, dt, False)

    @njit
    def loop_contact(n, q, v, tr, trd, t0, s_start, dt, V, pos0, geo, ws_body, ws_table, ws_dr,
                     ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol, law,
                     ktab, mu, G, lp0, lp1, lp2, lp3, track, F, Fr, Cw, Kw, kfac, rec, cg, ok):
        for k in range(n):
            contact_forces(q, v, tr, trd, s_start + V * (t0 + k * dt), V, pos0, geo, ws_body,
                           ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec,
                           t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, False, F,
                           Fr, Cw, Kw, kfac, rec, cg, ok, track[15:], track[7])

    @njit
    def loop_accel(n, q, v, V, pos0, mass, inertia, geo, t0, s_start, dt, ws_of_body, ws_r0, F):
        for k in range(n):
            body_accel_forces(q, v, V, pos0, mass, inertia, geo, s_start + V * (t0 + k * dt),
                              ws_of_body, ws_r0, F)

    # the look-up as contact_forces calls it: with its work arrays where the tree
    # has lookup_faded_with (allocated once a step there), else lookup_faded
    lookup_faded_with = getattr(kn, "lookup_faded_with", None)
    if lookup_faded_with is None:
        @njit
        def loop_lookup(n, q, tr, t0, s_start, dt, V, pos0, ws_body, ws_table, t_s, t_y0,
                        t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol, K2):
            cand = np.empty((K2, NFIELD))
            cpart = np.empty(K2, np.int16)
            cwt = np.empty(K2)
            for k in range(n):
                s_ref = s_start + V * (t0 + k * dt)
                for w in range(ws_body.size):
                    b = ws_body[w]
                    ti = ws_table[w]
                    sw = s_ref + pos0[b, 0] + q[b, 0]
                    for side in range(2):
                        sg = 1.0 if side == 0 else -1.0
                        y_rel = q[b, 1] - (tr[w, 0] + sg * tr[w, 1 + side])
                        lookup_faded(t_s[ti], t_y0, t_dy, t_fields[ti], t_part[ti], t_sec[ti],
                                     t_zc[ti], t_roll[ti], side, sw, y_rel, tol, cand, cpart,
                                     cwt)
    else:
        @njit
        def loop_lookup(n, q, tr, t0, s_start, dt, V, pos0, ws_body, ws_table, t_s, t_y0,
                        t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol, K2):
            cand = np.empty((K2, NFIELD))
            cpart = np.empty(K2, np.int16)
            cwt = np.empty(K2)
            Kt = t_fields.shape[4]
            for k in range(n):
                ab = np.empty((2, Kt, NFIELD))
                pab = np.empty((2, Kt), np.int16)
                match = np.empty(Kt, np.int64)
                used_b = np.empty(Kt, np.bool_)
                s_ref = s_start + V * (t0 + k * dt)
                for w in range(ws_body.size):
                    b = ws_body[w]
                    ti = ws_table[w]
                    sw = s_ref + pos0[b, 0] + q[b, 0]
                    for side in range(2):
                        sg = 1.0 if side == 0 else -1.0
                        y_rel = q[b, 1] - (tr[w, 0] + sg * tr[w, 1 + side])
                        lookup_faded_with(t_s[ti], t_y0, t_dy, t_fields[ti], t_part[ti],
                                          t_sec[ti], t_zc[ti], t_roll[ti], side, sw, y_rel, tol,
                                          cand, cpart, cwt, ab, pab, match, used_b)

    @njit
    def loop_creep(n, rec, law, ktab, V, mu, G, lp0, lp1, lp2, lp3):
        acc = 0.0
        npatch = 0
        for k in range(n):
            for w in range(rec.shape[0]):
                for side in range(2):
                    for j in range(rec.shape[2]):
                        r = rec[w, side, j]
                        if r[kn.PR_N] > 0.0:
                            Fx, Fy, Mz = creep_law(law, ktab, r[kn.PR_A], r[kn.PR_B],
                                                   r[kn.PR_N], r[kn.PR_XI], r[kn.PR_ETA],
                                                   r[kn.PR_PHI], V, mu, G, lp0, lp1, lp2, lp3)
                            acc += Fx
                            npatch += 1
        return acc, npatch

    names = ("run_chunk", "step", "element_forces", "contact_forces", "body_accel_forces",
             "lookup_faded", "creep_law")
    spent = dict.fromkeys(names, 0.0)
    steps_total = 0
    patches = 0
    first = True
    for ci, a in enumerate(captured):
        (n_steps, rec_every, i_out, q, v, tr, trd, estate, t0, s_start, dt, V, pos0, mass,
         inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb, eparam, ws_body,
         ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol,
         law, ktab, mu, G, lp0, lp1, lp2, lp3, track, carbodies, lift_limit, F, Fr, Cw, Kw, kfac,
         rec, cg, ok, out_t, out_ws, out_wheel, out_patch, out_acc, out_body, out_sub,
         wsum, out_peak, wpeak, wlast) = a
        if ci % args.every and not first:
            continue
        reps = 2 if first else 1  # the first call compiles the loops
        for _ in range(reps):
            cp = copied(a)
            t = time.process_time()
            original(*cp)
            spent["run_chunk"] += time.process_time() - t
            cp = copied(a)
            (q2, v2, tr2, trd2, es2) = cp[3:8]
            F2, Fr2, Cw2, Kw2, kfac2, rec2, cg2, ok2 = cp[50:58]
            t = time.process_time()
            loop_step(n_steps, q2, v2, tr2, trd2, es2, t0, s_start, dt, V, pos0, mass, inertia,
                      geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb, eparam, ws_body,
                      ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec,
                      t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, F2, Fr2,
                      Cw2, Kw2, kfac2, rec2, cg2, ok2)
            spent["step"] += time.process_time() - t
            cp = copied(a)
            (q2, v2, tr2, trd2, es2) = cp[3:8]
            F2, Fr2, Cw2, Kw2, kfac2, rec2, cg2, ok2 = cp[50:58]
            t = time.process_time()
            loop_elements(n_steps, q2, v2, es2, t0, s_start, dt, V, pos0, geo, etype, ea, eb,
                          epoint, eda, edb, eparam, F2)
            spent["element_forces"] += time.process_time() - t
            t = time.process_time()
            loop_contact(n_steps, q2, v2, tr2, trd2, t0, s_start, dt, V, pos0, geo, ws_body,
                         ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields, t_part, t_sec,
                         t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3, track, F2,
                         Fr2, Cw2, Kw2, kfac2, rec2, cg2, ok2)
            spent["contact_forces"] += time.process_time() - t
            t = time.process_time()
            loop_accel(n_steps, q2, v2, V, pos0, mass, inertia, geo, t0, s_start, dt,
                       ws_of_body, ws_r0, F2)
            spent["body_accel_forces"] += time.process_time() - t
            t = time.process_time()
            loop_lookup(n_steps, q2, tr2, t0, s_start, dt, V, pos0, ws_body, ws_table, t_s,
                        t_y0, t_dy, t_fields, t_part, t_sec, t_zc, t_roll, tol, rec.shape[2])
            spent["lookup_faded"] += time.process_time() - t
            t = time.process_time()
            _, npatch = loop_creep(n_steps, rec, law, ktab, V, mu, G, lp0, lp1, lp2, lp3)
            spent["creep_law"] += time.process_time() - t
            if first:
                spent = dict.fromkeys(names, 0.0)
                first = False
        steps_total += n_steps
        patches += npatch
    out_sub = live["out_sub"]
    load = " ".join(open("/proc/loadavg").read().split()[:3])
    print(f"timed {steps_total} steps ({len(captured)} chunks, every {args.every}); "
          f"load {load}")
    for k in names:
        print(f"  {k:18s} {spent[k]:7.3f} s CPU  {1e6 * spent[k] / steps_total:7.2f} us/step")
    rest = spent["step"] - spent["element_forces"] - spent["contact_forces"] \
        - spent["body_accel_forces"]
    print(f"  {'step - the three':18s} {rest:7.3f} s CPU  {1e6 * rest / steps_total:7.2f} us/step"
          "  (implicit wheelset solve, local_newton, positions)")
    print(f"  loaded patches per step {patches / steps_total:.2f}; sample intervals with "
          f"substeps > 1: {int(np.sum(out_sub > 1))} of {out_sub.size}, most {out_sub.max()}")


if __name__ == "__main__":
    main()
