"""Derive a fixed crossing's wing-to-nose transfer (wing raise + nose height reduction) by
the trace principle, and measure the rigid wheel path over it.

    nice -n 10 .venv/bin/python benchmarks/crossing_transfer.py derive ENTRY [ROUTE] [TIP_KEY] [RADIUS_M]
    nice -n 10 .venv/bin/python benchmarks/crossing_transfer.py measure ENTRY [ROUTE] [TIP_KEY] \
        [RADIUS_M] [OVERRIDES_JSON]

e.g.  crossing_transfer.py derive lrt_crossover_9_r180 crossover nose_tip_1 0.33
      crossing_transfer.py derive vampire_1_9_r190 diverging nose_tip 0.46
      crossing_transfer.py measure uk_56e1_r245_1_9_25 through nose_tip 0.46

Method (the trace principle, as a fixed crossing's wing and nose heights are designed: the
wheel's path over the transfer is traced for the design wheel at a band of lateral shifts,
and the wing raised/the nose lowered so that the path stays level).  An S1002 wheelset of
rolling radius ``RADIUS_M`` [m], no load, zero yaw, at lateral shifts ``y`` = -4, -2, 0, +2,
+4 mm (track frame, + to the left; :func:`simcore.contact.geometry.solve_rigid`, the contact
tables' rigid state), every 5 mm of route ``s`` from 0.15 m before the knuckle to 0.8 m past
the nose tip ``TIP_KEY`` of a *facing* crossing.  Two traces, both with the design's own
sections otherwise:

* ``z_w``: the wing alone (no wing raise, the nose lowered 20 mm out of reach);
* ``z_n``: the nose alone (no nose height reduction: the two-head shape with its planed
  crown, :func:`simcore.turnout.sections.nose_crown`; the wing rails lowered 20 mm from
  the knuckle on).

With ``z_0(y)`` the centre height at the knuckle (the wheel still on the closure rail), a
rail-level change on the crossing side moves the wheelset centre by about half of it (the
wheelset rests on both rails), so the wing's deficit is ``d_w = 2 (z_w - z_0)`` and the
nose's ``d_n = 2 (z_n - z_0)`` [m]; the band's middle is the median of ``d_w`` over the
shifts (a wheel that has run off the wing's edge must not pull it) and the middle of the
range of ``d_n``.  The path of every shift is, by superposition, ``z_0 + max(d_w + R,
d_n - H) / 2`` for a wing raise ``R`` and a nose lowering ``H``.  The design
(:meth:`Traces.design`), for a hand-over at ``x_T`` from the tip:

* a target path ``P`` for the middle wheel: level to the knuckle, a cubic from there that
  meets the unlowered nose's height and slope at ``x_T`` (C1), then the nose's own height
  where it is below the level (the dip of the design is the unlowered nose's at ``x_T``);
* the wing raise ``R = max(0, P - mid(d_w) - e_w)`` against ``u = s - s_TCP`` (the distance
  from the theoretical crossing point; the wing runs parallel to the other route, within
  1:n^2 of this), with a relief ``e_w`` that opens by a half-cosine from 0 at ``x_T`` to
  ``wing_relief`` over ``wing_relief_length`` (the band's wheels leave the wing one after
  the other, gently), then held ``OVERLAP`` and faded to zero over ``FADE`` (the wing is
  then below the wheels on the nose);
* the nose height reduction ``H = max(0, mid(d_n) - P + e_n)`` against the nose width
  ``w(x)`` (14 mm depth, as the design table), with a relief ``e_n`` of ``nose_relief``
  that closes by a half-cosine over ``nose_relief_length`` up to ``x_T`` (the narrow nose
  stays below the wheels that the raised wing carries, and meets them gently).

The five parameters are those with the smallest worst slope change over 30 mm of the
band's superposed paths from ``KNUCKLE_CLEAR`` past the knuckle (:func:`optimise`,
Nelder-Mead from 54 starts): a design choice of this model, scored on the geometry only.

Tables are sampled every ``STEP_U`` of ``u`` and ``STEP_W`` of ``w``, rounded to 1 um.
``derive`` prints them as JSON ready for the catalogue entry's ``design`` (``wing_raise``,
``nose_height_reduction``), then the measured path with them.  ``measure`` prints, per
shift, the path's *dip* (``z_0`` minus the lowest centre height from the knuckle to 0.8 m
past the tip) [mm], its height range there [mm], and the largest concave and convex change
of its slope over 0.03 m (:mod:`rigid_path_kinks`' measure) [mrad] with their positions
from the tip [m].  For the UK 56E1 1:9.25 crossing (slices measured from a real crossing,
`uk_crossing.slcs` [CONTACT2025]), the window starts 0.5 m before the tip (its slices
begin 0.7 m before it; the edge of the slice data is not the crossing).  That crossing is
the realistic target the derived transfers are bounded against (docs/turnouts.md); nothing
here is tuned to a published (seed) value.  Values: C (this model, the stand-in S1002
design wheel), not a manufacturer's drawing.
"""

from __future__ import annotations

import json
import sys

import numpy as np

SHIFTS = (-0.004, -0.002, 0.0, 0.002, 0.004)   # lateral shifts of the band [m]
STEP = 0.005        # path sampled every [m]
BEFORE = 0.15       # from this far before the knuckle [m]
AFTER = 0.8         # to this far past the nose tip [m]
WINDOW = 0.03       # slope change measured over this length [m]
OVERLAP = 0.10      # the raise held past the hand-over [m]
FADE = 1.0          # then faded to zero over [m]
STEP_U = 0.02       # wing-raise table spacing [m]
STEP_W = 0.002      # nose-height table spacing [m]
KNUCKLE_CLEAR = 0.06  # the score starts this far past the knuckle [m]
OUT_OF_REACH = 0.02  # lowering of the rail left out of a trace [m]
HAND_OVER_DIP = 0.0005  # the nose takes the wheel within this of the level (rail) [m]


def _wheelset(radius: float):
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile

    wheel = make_wheel(get_profile("S1002"), radius)
    return Wheelset(wheel, wheel)


def trace(entry: str, route: str, tip_key: str, radius: float, overrides: dict,
          ss: np.ndarray | None = None, ys=SHIFTS):
    """Centre heights [m], shape (len(ss), len(ys)), of the wheelset over ``ss`` [m] of the
    route, the nose width [m] at each ``s`` (NaN before the nose) and the key points."""
    from simcore.contact.geometry import solve_rigid
    from simcore.turnout.catalogue import get_turnout

    ws = _wheelset(radius)
    r = get_turnout(entry, **overrides).route(route)
    kp = r.key_points
    tip = kp[tip_key]
    kn = kp.get(tip_key.replace("nose_tip", "knuckle"), tip - 0.5)
    if ss is None:
        # a trailing move meets the nose before the knuckle: the window is mirrored
        ss = (np.arange(kn - BEFORE, tip + AFTER + 1e-9, STEP) if kn < tip
              else np.arange(tip - AFTER, kn + BEFORE + 1e-9, STEP))
    z = np.empty((len(ss), len(ys)))
    w = np.full(len(ss), np.nan)
    for i, s in enumerate(ss):
        sec = r.section(float(s))
        z[i] = solve_rigid(ws, sec, list(ys), check_clearance=False).zc
        for side in (sec.left, sec.right):
            for p in side.parts:
                meta = p.profile.meta if p.profile is not None else {}
                if p.name == "nose" and "nose_width" in meta:
                    w[i] = meta["nose_width"]
    return ss, z, w, kp


def metrics(ss: np.ndarray, z: np.ndarray, tip: float, start: float) -> list[dict]:
    """Per shift (columns of ``z``): dip below the height at ``start`` [m], height range
    [m], the largest concave / convex slope change over WINDOW [rad] and where (from the
    tip) [m], over ``start .. tip + AFTER``."""
    if start > tip:   # trailing: measured in the mirrored direction (the same path)
        ss, z, tip, start = -ss[::-1], z[::-1], -tip, -start
    keep = ss >= start - 1e-9
    ss, z = ss[keep], z[keep]
    w = max(1, int(round(WINDOW / STEP)))
    out = []
    for j in range(z.shape[1]):
        sl = np.gradient(z[:, j], ss)
        d = sl[w:] - sl[:-w]
        iu, idn = int(np.argmax(d)), int(np.argmin(d))
        out.append({"dip": float(z[0, j] - z[:, j].min()), "range": float(np.ptp(z[:, j])),
                    "concave": float(d[iu]), "at_concave": float(ss[iu + w // 2] - tip),
                    "convex": float(d[idn]), "at_convex": float(ss[idn + w // 2] - tip)})
    return out


def print_metrics(title: str, ys, ms: list[dict]) -> None:
    print(title)
    print("| y mm | dip mm | range mm | concave mrad (from tip m) | convex mrad (from tip m) |")
    print("|---|---|---|---|---|")
    for y, m in zip(ys, ms):
        print(f"| {y * 1e3:+.0f} | {m['dip'] * 1e3:.2f} | {m['range'] * 1e3:.2f} | "
              f"{m['concave'] * 1e3:.1f} ({m['at_concave']:+.3f}) | "
              f"{m['convex'] * 1e3:.1f} ({m['at_convex']:+.3f}) |")


def measure(entry, route, tip_key, radius, overrides, ys=SHIFTS):
    ss, z, _, kp = trace(entry, route, tip_key, radius, overrides, ys=ys)
    tip = kp[tip_key]
    kn = kp.get(tip_key.replace("nose_tip", "knuckle"))
    start = kn if kn is not None else tip - 0.5
    ms = metrics(ss, z, tip, start)
    if start > tip:   # positions from the tip in the direction of travel of the route
        for m in ms:
            m["at_concave"], m["at_convex"] = -m["at_concave"], -m["at_convex"]
    return ms


def derive(entry: str, route: str, tip_key: str, radius: float) -> dict:
    """The wing raise and nose height tables (see the module docstring)."""
    from simcore.turnout.catalogue import get_turnout

    kp = get_turnout(entry).route(route).key_points
    tip = kp[tip_key]
    kn = kp[tip_key.replace("nose_tip", "knuckle")]
    tcp = kp[tip_key.replace("nose_tip", "theoretical_crossing_point")]
    if not kn < tip:
        raise SystemExit(f"{tip_key} of {route} is met trailing: derive on a facing crossing")
    u_kn = kn - tcp
    wing_alone = {"nose_height_reduction": [(0.0, OUT_OF_REACH), (0.2, OUT_OF_REACH)],
                  "wing_raise": []}
    nose_alone = {"nose_height_reduction": [(0.0, 0.0), (0.2, 0.0)],
                  "wing_raise": [(u_kn - 0.02, 0.0), (u_kn, -OUT_OF_REACH),
                                 (10.0, -OUT_OF_REACH)]}
    ss, zw, _, _ = trace(entry, route, tip_key, radius, wing_alone)
    _, zn, w, _ = trace(entry, route, tip_key, radius, nose_alone, ss=ss)
    return transfer_tables(ss, zw, zn, w, tip, kn, tcp)


def _ramp(x, a, b):
    """0 at ``x <= a``, 1 at ``x >= b``, a half-cosine between."""
    f = np.clip((x - a) / max(b - a, 1e-9), 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * f))


class Traces:
    """The two traces of a facing crossing in rail-level terms (module docstring)."""

    def __init__(self, ss, zw, zn, w, tip, kn, tcp):
        self.ss, self.w, self.tip, self.kn, self.tcp = ss, w, tip, kn, tcp
        self.x = ss - tip
        self.i0 = int(np.argmin(np.abs(ss - kn)))
        z0 = zw[self.i0]
        self.on = np.isfinite(w)
        self.dw = 2.0 * (zw - z0)
        self.dn = np.where(self.on[:, None], 2.0 * (zn - z0), -1.0)
        self.z0 = z0
        # the band's middle: the median on the wing (a wheel that has run off the wing's
        # edge must not pull it), the middle of the range on the nose
        self.mid_w = np.median(self.dw, axis=1)
        self.mid_n = 0.5 * (self.dn.max(axis=1) + self.dn.min(axis=1))

    def design(self, x_T, nose_relief, nose_relief_length, wing_relief, wing_relief_length):
        """Wing raise ``R`` and nose lowering ``H`` [m] at each sample, and the target path
        ``P`` (rail level, [m]) for a hand-over at ``x_T`` [m from the tip]."""
        ss, x, i0 = self.ss, self.x, self.i0
        k_T = int(np.argmin(np.abs(x - x_T)))
        p_T = min(0.0, float(self.mid_n[k_T]))
        g_T = (float((self.mid_n[k_T + 2] - self.mid_n[k_T - 2]) / (ss[k_T + 2] - ss[k_T - 2]))
               if p_T < 0.0 else 0.0)
        # level to the knuckle, a cubic to the hand-over meeting the unlowered nose's height
        # and slope there (C1), then the nose's own height where it is below the level
        x_a = float(ss[i0])
        L = float(ss[k_T]) - x_a
        t = np.clip((ss - x_a) / L, 0.0, 1.0)
        P = np.where(ss < x_a, 0.0, p_T * (3 * t ** 2 - 2 * t ** 3) + g_T * L * (t ** 3 - t ** 2))
        P = np.where(ss > ss[k_T], np.minimum(0.0, self.mid_n), P)
        # the nose kept below the path by a relief that closes at the hand-over, the wing
        # on it by a raise whose relief opens after it; then the raise is held and faded
        e_n = nose_relief * (1.0 - _ramp(x, x[k_T] - nose_relief_length, x[k_T]))
        e_w = wing_relief * _ramp(x, x[k_T], x[k_T] + wing_relief_length)
        H = np.where(self.on, np.maximum(0.0, self.mid_n - P + e_n), 0.0)
        R = np.maximum(0.0, P - self.mid_w - e_w)
        k_2 = int(np.argmin(np.abs(x - (x[k_T] + wing_relief_length))))
        R = np.where(x > x[k_2], R[k_2] * (1.0 - _ramp(x, x[k_2] + OVERLAP, x[k_2] + OVERLAP
                                                         + FADE)), R)
        return R, H, P, k_T, k_2

    def paths(self, R, H):
        """Centre heights [m] of the band by superposition: the higher of wing and nose."""
        return self.z0 + 0.5 * np.maximum(self.dw + R[:, None], self.dn - H[:, None])


def _score(tr: Traces, params) -> float:
    """The band's worst slope change over WINDOW [rad] of the superposed paths from
    KNUCKLE_CLEAR past the knuckle on (the knuckle's own kink is the plan's, not the
    transfer's), plus a tenth of the band's mean (so that equal worst cases are told apart
    by the others); 1 outside the parameters' range."""
    x_T, rn, ln, rw, lw = params
    if not (0.0 < x_T < 0.3 and 0.0 <= rn < 0.005 and 0.02 <= ln < 0.3
            and 0.0 <= rw < 0.005 and 0.02 <= lw < 0.2):
        return 1.0
    R, H, _, _, _ = tr.design(*params)
    z = tr.paths(R, H)
    ms = metrics(tr.ss, z, tr.tip, tr.kn + KNUCKLE_CLEAR)
    worst = [max(m["concave"], -m["convex"]) for m in ms]
    return max(worst) + 0.1 * float(np.mean(worst))


def optimise(tr: Traces):
    """The hand-over parameters (x_T, nose relief, its length, wing relief, its length)
    [m] with the smallest worst slope change of the band (Nelder-Mead from 54 starts; the
    first of equal optima is kept)."""
    from scipy.optimize import minimize

    best = None
    for x_T in (0.06, 0.08, 0.10, 0.12, 0.14, 0.16):
        for rn, ln in ((0.0015, 0.10), (0.0025, 0.15), (0.003, 0.25)):
            for rw, lw in ((0.001, 0.06), (0.002, 0.10), (0.0005, 0.04)):
                r = minimize(lambda p: _score(tr, p), np.array((x_T, rn, ln, rw, lw)),
                             method="Nelder-Mead",
                             options={"xatol": 1e-4, "fatol": 1e-5, "maxiter": 400})
                if best is None or r.fun < best.fun - 1e-9:
                    best = r
    return tuple(float(v) for v in best.x), float(best.fun)


def transfer_tables(ss, zw, zn, w, tip, kn, tcp) -> dict:
    """The tables from the two traces (module docstring): ``ss`` [m], centre heights
    ``zw``, ``zn`` [m] (rows: ``ss``, columns: the shifts), nose width ``w`` [m] (NaN before
    the nose), the tip, knuckle and theoretical crossing point [m of route s]."""
    tr = Traces(ss, zw, zn, w, tip, kn, tcp)
    params, score = optimise(tr)
    R, H, P, k_T, k_2 = tr.design(*params)
    u = ss - tcp
    i0 = tr.i0
    # the raise against u up to its release, then held over OVERLAP and faded over FADE
    u_2, r_2 = float(u[k_2]), float(R[k_2])
    u_rows = np.round(np.arange(u[i0], u_2 - 0.25 * STEP_U, STEP_U), 6)
    r_rows = [(round(float(u[i0]) - STEP_U, 6), 0.0)]
    r_rows += [(float(v), float(np.interp(v, u, R))) for v in u_rows]
    r_rows += [(u_2, r_2), (u_2 + OVERLAP, r_2)]
    r_rows += [(u_2 + OVERLAP + f * FADE, r_2 * 0.5 * (1.0 + np.cos(np.pi * f)))
               for f in np.linspace(0.0, 1.0, 11)[1:]]
    r_rows = _monotone_rows(r_rows)
    on = tr.on
    wv, lv = w[on], H[on]
    order = np.argsort(wv)
    wv, lv = wv[order], lv[order]
    # from the tip width (rounded down to the grid) on: a fixed nose's table is read as a
    # monotone C1 interpolant (design.smooth_table_function), constant beyond its ends; a
    # row far below the tip would flatten its slope at the first knot and bend the nose
    # top there
    w_rows = np.round(np.arange(np.floor(wv[0] / STEP_W + 1e-6) * STEP_W, wv[-1] + 1e-9,
                                STEP_W), 6)
    h_rows = [(float(v), float(np.interp(v, wv, lv))) for v in w_rows]
    h_rows.append((round(float(w_rows[-1]) + 0.02, 6), 0.0))
    h_rows = _monotone_rows(h_rows)
    # drop the trailing zero rows but one
    while len(h_rows) > 2 and h_rows[-2][1] <= 0.0 and h_rows[-1][1] <= 0.0:
        h_rows.pop(-2)
    return {"wing_raise": [[a, round(max(0.0, b), 6)] for a, b in r_rows],
            "nose_height_reduction": [[a, round(max(0.0, b), 6)] for a, b in h_rows],
            "hand_over": {"x_from_tip_m": round(float(tr.x[k_T]), 4),
                          "nose_width_m": round(float(w[k_T]), 5),
                          "raise_m": round(float(R[k_T]), 6),
                          "path_at_rail_m": round(float(P[k_T]), 6),
                          "params": [round(v, 5) for v in params],
                          "superposed_worst_kink_rad": round(score, 5)}}


def _monotone_rows(rows):
    """Rows with strictly increasing x (a later duplicate x replaces the earlier)."""
    out: list[tuple[float, float]] = []
    for x, v in rows:
        x = round(float(x), 6)
        while out and out[-1][0] >= x - 1e-9:
            out.pop()
        out.append((x, float(v)))
    return out


def main(argv):
    cmd = argv[0] if argv else "measure"
    entry = argv[1] if len(argv) > 1 else "lrt_crossover_9_r180"
    route = argv[2] if len(argv) > 2 else "crossover"
    tip_key = argv[3] if len(argv) > 3 else "nose_tip_1"
    radius = float(argv[4]) if len(argv) > 4 else 0.46
    if cmd == "derive":
        res = derive(entry, route, tip_key, radius)
        print(f"# {entry} {route} {tip_key}: S1002 r = {radius} m, shifts "
              f"{[round(y * 1e3) for y in SHIFTS]} mm; hand-over {res['hand_over']}")
        print(json.dumps({k: res[k] for k in ("wing_raise", "nose_height_reduction")}))
        ov = {k: res[k] for k in ("wing_raise", "nose_height_reduction")}
        print_metrics(f"{entry} {route} {tip_key} with the derived transfer:", SHIFTS,
                      measure(entry, route, tip_key, radius, ov))
    else:
        ov = json.loads(argv[5]) if len(argv) > 5 else {}
        print_metrics(f"{entry} {route} {tip_key} r = {radius} m {ov or ''}:", SHIFTS,
                      measure(entry, route, tip_key, radius, ov))


if __name__ == "__main__":
    main(sys.argv[1:])
