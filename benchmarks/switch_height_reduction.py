"""Derive a switch rail's height reduction from the rigid wheel path (trace principle).

    nice -n 10 .venv/bin/python benchmarks/switch_height_reduction.py [ENTRY] [RADIUS_M] \\
        [W_A_MM] [W_B_MM] [W_K_MM]

On the through route the right wheel first runs on the curved stock rail, whose running
edge recedes from the wheel as the stock rail bends off (top width ``w ~ x^2 / 2R`` of the
straight switch rail beside it): the contact moves outward onto the lower part of the
coned tread and the wheel falls (0.5 mm of the wheelset centre by 40 mm of top width on
``cn_no12_movable``, CN60 and an S1002 wheel of radius 0.43 m, the CRH2 stand-in).  The
switch rail then takes the wheel over and lifts it back to the running level.  With a
height-reduction table in straight segments against the top width the take-over is a
corner of the wheel path: the wheel falls at about 0.45 mrad on the stock rail and is
lifted at about 0.6 mrad by the switch rail, a concave kink met at 200 km/h as an
impact.

This script keeps the given table up to top width ``W_K`` (20 mm; the thin blade is kept
well below the wheel, U); from there to the take-over width ``W_A`` (39 mm, where the old
table handed the wheel over: about 40 mm, the width [Chen-WheelDiameter] §5 reports for its
LMA wheel) the switch rail approaches the wheel on the stock rail tangentially, its margin
below the wheel shrinking as ``((x_a - x) / (x_a - x_k))^2`` (a wheelset shifted sideways,
whose stock-rail path is a little lower or higher, is then taken over with a small slope
mismatch); from ``W_A`` it prescribes the wheelset centre's path: a cubic that starts with
the stock-rail path's height and slope at the take-over and ends level at the running
height at top width ``W_B`` (80 mm; no corner at either end).  The switch rail carries the
wheel there on the same tread point as plain track (gauge-side contact at the nominal
position), so the reduction that gives a centre height ``z`` is ``2 (z_ref - z)`` (the
wheelset rests on both rails: a change on one side moves the centre by half; the rigid
solution with the table confirms it to about 1 um).  It prints the take-over, the table, the
rigid path with the entry's catalogue table and with the derived one and their largest
bends ``V^2 z''``
at 200 km/h (0.03 m mean) for lateral shifts -4..+4 mm.  The table is C (this model); no
manufacturer's planing table for a CN60 switch rail was found (U).

Band mode (the turnouts with the default straight-segment table):

    nice -n 10 .venv/bin/python benchmarks/switch_height_reduction.py band ENTRY RADIUS_M \
        W_A_MM[,W_A_MM...] L_M[,L_M...] [W_B_MM] [W_K_MM]

A wheelset shifted sideways by ``y`` (-4..+4 mm, 2 mm apart) falls by a little more or less
on the receding curved stock rail, so one take-over point cannot suit all of them; the
stock-rail paths of the shifted wheelsets form a band of heights.  The switch rail's
reduction ``h(x)`` [m] (``x`` [m] from the switch toe, through route) is built in x:

* up to top width ``W_K`` (20 mm) the entry's own table is kept (the thin blade well
  below the wheel; raising it to 10 mm raised the raw Y at 30 km/h, U);
* from there the switch rail is held 0.02 mm below the lowest of the band's wheels
  (``--approach=quadratic``: plus a margin that shrinks from the kept table's value at
  ``W_K`` as ``((x_s - x) / (x_s - x_k))^2`` to zero at the crossing's start ``x_s``, so
  the thin blade is not raised to the band at once),
  ``h = max_y need_y + 0.02 mm`` with ``need_y(x) = 2 (z_ref,y - z_stock,y(x))`` (the
  reduction at which the switch rail would touch the wheel of the wheelset shifted by ``y``
  if it carried it on the same tread point as plain track; the wheelset rests on both
  rails, so a change on one side moves its centre by half);
* over a length ``L`` [m] centred on the take-over width ``W_A`` it crosses the band at
  constant slope, from 0.02 mm below its lowest wheel to 0.02 mm above its highest: every
  shifted wheelset is taken over inside that length, each with the same small slope
  mismatch (a longer crossing means a smaller one);
* from there a cubic Hermite in x, starting with the crossing's height and slope, ends
  level at zero reduction at top width ``W_B`` (80 mm).

``(W_A, L)`` is chosen from the given grid by the least worst ``|z''|`` [1/m] (0.03 m mean
of a 0.01 m path) over the shifts, between top widths 20 mm and ``W_B`` + 5 mm, on the
model the table is built on (the wheelset centre at ``z_ref,y - min(need_y, h) / 2``: the
grid costs no rigid solutions); the chosen table is then checked with the rigid solution.
The table has a point every 1 mm of top width from ``W_K``.  It prints the grid, the
chosen table (JSON) and the derived (with ``--catalogue`` also the catalogue's) table's
worst rigid-path ``|z''|`` for each shift.  The table is C (this model); no manufacturer's planing table was found (U).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

STEP = 0.01     # path spacing [m]
TABLE_DW = 0.002  # table spacing in top width [m] between W_A and W_B


def rigid_path(t, x, y=0.0, radius=0.43):
    """Wheelset centre heights [m] at ``x`` from the switch toe [m] (through route)."""
    from simcore.contact.geometry import solve_rigid
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), radius)
    ws = Wheelset(wheel, wheel)
    r = t.route("through")
    toe = r.key_points["switch_toe"]
    return np.array([solve_rigid(ws, r.section(float(toe + v)), [y],
                                 check_clearance=False).zc[0] for v in x])


def bends(x, z, speed_kmh=200.0):
    """Largest upward and downward ``V^2 z''`` [m/s^2] of the 0.03 m mean of ``z(x)``."""
    zs = np.convolve(z, np.ones(3) / 3.0, mode="valid")
    h = x[1] - x[0]
    b = (zs[2:] - 2 * zs[1:-1] + zs[:-2]) / h ** 2 * (speed_kmh / 3.6) ** 2
    return float(b.max()), float(x[2 + int(np.argmax(b))]), float(b.min()), \
        float(x[2 + int(np.argmin(b))])


def derive(entry="cn_no12_movable", radius=0.43, w_a=0.039, w_b=0.080, w_k=0.020,
           verbose=True):
    """The table ``[(w, h), ...]`` [m] and its diagnostics."""
    from simcore.turnout.catalogue import get_turnout

    t = get_turnout(entry)
    L = t.model.layout
    r = t.route("through")
    toe = r.key_points["switch_toe"]
    old = [tuple(p) for p in t.design.switch_height_reduction]
    xs = np.arange(-0.5, 9.0, STEP)
    ws = np.array([L.switch_width("straight", toe + v) if v > 0 else 0.0 for v in xs])
    # the stock-rail path: the switch rail lowered out of reach
    low = get_turnout(entry, switch_height_reduction=[(0.0, 0.02), (0.2, 0.02)])
    i_a = int(np.searchsorted(ws, w_a))
    i_b = int(np.searchsorted(ws, w_b))
    x_st = xs[: i_a + 3]
    z_st = rigid_path(low, x_st, radius=radius)
    z_ref = float(z_st[0])
    x_a, x_b = float(xs[i_a]), float(xs[i_b])
    z_a = float(z_st[i_a])
    s_a = float((z_st[i_a + 2] - z_st[i_a - 2]) / (4 * STEP))
    # cubic Hermite from (x_a, z_a, s_a) to (x_b, z_ref, 0)
    Lh = x_b - x_a

    def target(x):
        u = np.clip((x - x_a) / Lh, 0.0, 1.0)
        h00, h10 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u
        h01 = -2 * u ** 3 + 3 * u ** 2
        return h00 * z_a + h10 * Lh * s_a + h01 * z_ref

    # before the take-over the switch rail approaches the wheel on the stock rail
    # tangentially: from the kept table's last point at ``w_k`` its margin below the wheel
    # shrinks as ((x_a - x) / (x_a - x_k))^2, so a wheelset whose stock-rail path lies a
    # little lower or higher (shifted laterally) is taken over with a small slope mismatch
    kept = [(w, h) for w, h in old if w <= w_k + 1e-9]
    need_fn = lambda x: 2.0 * (z_ref - np.interp(x, x_st, z_st))  # noqa: E731
    x_k = float(np.interp(w_k, ws[xs > 0], xs[xs > 0]))
    m_k = float(np.interp(w_k, [w for w, _ in old], [h for _, h in old])) - need_fn(x_k)
    pre = np.arange(w_k + TABLE_DW, w_a - 1e-9, TABLE_DW)
    x_pre = np.interp(pre, ws[xs > 0], xs[xs > 0])
    grid = np.arange(w_a, w_b + 1e-9, TABLE_DW)
    x_of_w = np.interp(grid, ws[xs > 0], xs[xs > 0])
    new = kept + [(round(float(w), 6),
                   round(float(need_fn(x) + m_k * ((x_a - x) / (x_a - x_k)) ** 2), 7))
                  for w, x in zip(pre, x_pre)]
    new += [(round(float(w), 6), round(max(0.0, 2.0 * (z_ref - float(target(x)))), 7))
            for w, x in zip(grid, x_of_w)]
    new[-1] = (new[-1][0], 0.0)
    # check: on the stock rail before x_a the switch rail is below the wheel
    fn = np.interp
    need = 2.0 * (z_ref - z_st[: i_a])
    have = fn(ws[: i_a], [w for w, _ in new], [h for _, h in new])
    margin = float(np.min(have[xs[: i_a] > 0] - need[xs[: i_a] > 0]))
    info = {"z_ref": z_ref, "x_a": x_a, "z_a": z_a, "s_a": s_a, "x_b": x_b,
            "margin_before_takeover": margin, "toe": toe}
    if verbose:
        print(f"{entry}: S1002 R {radius} m, take-over at w {w_a * 1e3:.1f} mm (x {x_a:+.2f} m "
              f"from the toe, fall {(z_ref - z_a) * 1e3:.3f} mm, slope {s_a * 1e3:+.3f} mrad), "
              f"level at w {w_b * 1e3:.1f} mm (x {x_b:+.2f} m)")
        print(f"least margin of the switch rail below the wheel before the take-over: "
              f"{margin * 1e3:.3f} mm (reduction)")
        print("table [(w m, h m)]:", new)
    return new, info


BAND_SHIFTS = (-0.004, -0.002, 0.0, 0.002, 0.004)   # lateral shifts [m]
BAND_MARGIN = 2e-5   # the switch rail's margin to the band's wheels [m] (0.02 mm)
BAND_DW = 0.001      # table spacing in top width [m] from W_K


def curvature(x, z):
    """Worst ``|z''|`` [1/m] of the 0.03 m mean of ``z(x)`` (``x`` 0.01 m apart) and where."""
    zs = np.convolve(z, np.ones(3) / 3.0, mode="valid")
    h = x[1] - x[0]
    c = np.abs(zs[2:] - 2 * zs[1:-1] + zs[:-2]) / h ** 2
    i = int(np.argmax(c))
    return float(c[i]), float(x[2 + i])


def band_table(t, x, ws, need, w_a, length, w_b=0.080, w_k=0.020, approach="hold"):
    """The band table ``[(w, h), ...]`` [m] of catalogue turnout ``t``.

    ``x`` [m] from the toe with switch top widths ``ws`` [m] (increasing for x > 0) and
    ``need`` [m], shape (shifts, len(x)): each shifted wheelset's touching reduction on
    the stock rail (see the module docstring).
    """
    old = [tuple(p) for p in t.design.switch_height_reduction]
    pos = x > 0
    x_of_w = lambda w: np.interp(w, ws[pos], x[pos])  # noqa: E731
    upper = need.max(axis=0) + BAND_MARGIN     # switch rail below every wheel
    lower = need.min(axis=0) - BAND_MARGIN     # switch rail above every wheel
    x_a, x_b = float(x_of_w(w_a)), float(x_of_w(w_b))
    x_s, x_e = x_a - 0.5 * length, x_a + 0.5 * length
    h_s, h_e = float(np.interp(x_s, x, upper)), float(np.interp(x_e, x, lower))
    slope = (h_e - h_s) / length
    lh = x_b - x_e

    x_k = float(x_of_w(w_k))
    h_k = float(np.interp(w_k, [w for w, _ in old], [h for _, h in old]))
    m_k = h_k - float(np.interp(x_k, x, upper))

    def h_of_x(xq):
        if xq <= x_s:
            hold = float(np.interp(xq, x, upper))
            if approach == "quadratic":   # the margin shrinks as ((x_s - x) / (x_s - x_k))^2
                return hold + m_k * ((x_s - xq) / (x_s - x_k)) ** 2
            return hold
        if xq <= x_e:
            return h_s + slope * (xq - x_s)
        u = min(1.0, (xq - x_e) / lh)
        h00, h10 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u
        return max(0.0, h00 * h_e + h10 * lh * slope)

    kept = [(w, h) for w, h in old if w <= w_k + 1e-9]
    if kept[-1][0] < w_k - 1e-9:
        kept.append((w_k, float(np.interp(w_k, [w for w, _ in old], [h for _, h in old]))))
    grid = np.arange(w_k + BAND_DW, w_b + 1e-9, BAND_DW)
    new = kept + [(round(float(w), 6), round(h_of_x(float(x_of_w(w))), 7)) for w in grid]
    new[-1] = (new[-1][0], 0.0)
    return new


def band(entry, radius, w_as, lengths, w_b=0.080, w_k=0.020, verbose=True, need_cache=None,
         approach="hold"):
    """Choose ``(W_A, L)`` from the grid; return ``(table, info)`` (see the docstring)."""
    import time

    from simcore.turnout.catalogue import get_turnout

    c0 = time.process_time()
    t = get_turnout(entry)
    L = t.model.layout
    toe = t.route("through").key_points["switch_toe"]
    # the stock-rail paths: the switch rail lowered out of reach
    low = get_turnout(entry, switch_height_reduction=[(0.0, 0.02), (0.2, 0.02)])
    x = np.round(np.arange(0.0, 15.0, STEP), 6)
    ws = np.array([L.switch_width("straight", toe + v) for v in x])
    i_b = int(np.searchsorted(ws, w_b + 0.005)) + 3
    x = x[:i_b]
    ws = ws[:i_b]
    z_ref = {y: float(rigid_path(low, [-0.5], y=y, radius=radius)[0]) for y in BAND_SHIFTS}
    if need_cache is not None and Path(need_cache).exists():
        need = np.load(need_cache)
    else:
        need = np.array([2.0 * (z_ref[y] - rigid_path(low, x, y=y, radius=radius))
                         for y in BAND_SHIFTS])
        if need_cache is not None:
            np.save(need_cache, need)
    x_k = float(np.interp(w_k, ws[x > 0], x[x > 0]))
    win = x >= x_k   # the compared window: top width 20 mm .. W_B + 5 mm
    rows = []
    best = None
    for w_a in w_as:
        for length in lengths:
            x_a = float(np.interp(w_a, ws[x > 0], x[x > 0]))
            x_b = float(np.interp(w_b, ws[x > 0], x[x > 0]))
            if x_a - 0.5 * length <= x_k or x_a + 0.5 * length >= x_b - 0.2:
                continue   # the crossing must lie between W_K and W_B
            tab = band_table(t, x, ws, need, w_a, length, w_b, w_k, approach)
            # the wheelset rests on the higher of the stock rail and the switch rail,
            # which carries it as plain track would (see need_y): the rank of the grid
            # from this model; the chosen table is checked with the rigid solution
            h = np.interp(ws, [w for w, _ in tab], [hh for _, hh in tab])
            worst, at = max(curvature(x[win], -0.5 * np.minimum(n_y, h)[win])
                            for n_y in need)
            rows.append((w_a, length, worst))
            if verbose:
                print(f"  W_A {w_a * 1e3:.0f} mm, L {length:.2f} m: worst |z''| "
                      f"{worst:.4f} 1/m at toe {at:+.2f} m (model)", flush=True)
            if best is None or worst < best[2]:
                best = (w_a, length, worst, tab)
    w_a, length, worst, tab = best
    info = {"w_a": w_a, "length": length, "worst": worst, "grid": rows, "x": x, "win": win,
            "need": need,
            "cpu_s": time.process_time() - c0}
    return tab, info


def main_band(argv):
    import json

    from simcore.turnout.catalogue import get_turnout

    entry, radius = argv[0], float(argv[1])
    w_as = [float(v) * 1e-3 for v in argv[2].split(",")]
    lengths = [float(v) for v in argv[3].split(",")]
    pos = [a for a in argv[4:] if not a.startswith("--")]
    w_b = float(pos[0]) * 1e-3 if pos else 0.080
    w_k = float(pos[1]) * 1e-3 if len(pos) > 1 else 0.020
    print(f"{entry}: S1002 R {radius} m, band of shifts {BAND_SHIFTS} m", flush=True)
    cache = next((a.split("=", 1)[1] for a in argv if a.startswith("--need-cache=")), None)
    approach = next((a.split("=", 1)[1] for a in argv if a.startswith("--approach=")), "hold")
    tab, info = band(entry, radius, w_as, lengths, w_b, w_k, need_cache=cache,
                     approach=approach)
    print(f"chosen W_A {info['w_a'] * 1e3:.0f} mm, L {info['length']:.2f} m "
          f"(worst |z''| {info['worst']:.4f} 1/m); grid CPU {info['cpu_s']:.0f} s")
    print("table:", json.dumps([[w, h] for w, h in tab]))
    x, win = info["x"], info["win"]
    labels = [("derived", get_turnout(entry, switch_height_reduction=tab))]
    if "--catalogue" in argv:
        labels.insert(0, ("catalogue", get_turnout(entry)))
    for label, t in labels:
        for y in BAND_SHIFTS:
            c, at = curvature(x[win], rigid_path(t, x[win], y=y, radius=radius))
            print(f"{label} y {y * 1e3:+.0f} mm: worst |z''| {c:.4f} 1/m at toe {at:+.2f} m",
                  flush=True)


def main(argv):
    if argv and argv[0] == "band":
        return main_band(argv[1:])
    from simcore.turnout.catalogue import get_turnout

    entry = argv[0] if argv else "cn_no12_movable"
    radius = float(argv[1]) if len(argv) > 1 else 0.43
    w_a = float(argv[2]) * 1e-3 if len(argv) > 2 else 0.039
    w_b = float(argv[3]) * 1e-3 if len(argv) > 3 else 0.080
    w_k = float(argv[4]) * 1e-3 if len(argv) > 4 else 0.020
    new, info = derive(entry, radius, w_a, w_b, w_k)
    x = np.arange(-0.5, 8.0, STEP)
    for label, t in (("catalogue", get_turnout(entry)),
                     ("derived", get_turnout(entry, switch_height_reduction=new))):
        for y in (-0.004, -0.002, 0.0, 0.002, 0.004):
            z = rigid_path(t, x, y=y, radius=radius)
            up, at_up, dn, at_dn = bends(x, z)
            m = x > 0.3   # past the toe's own step
            up2, at2, dn2, at_dn2 = bends(x[m], z[m])
            print(f"{label} y {y * 1e3:+.0f} mm: range {np.ptp(z) * 1e3:.3f} mm; bend up "
                  f"{up:.0f} m/s2 at {at_up:+.2f}, down {dn:.0f} at {at_dn:+.2f}; past toe + 0.3: "
                  f"up {up2:.0f} at {at2:+.2f}, down {dn2:.0f} at {at_dn2:+.2f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
