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
nose's ``d_n = 2 (z_n - z_0)`` [m].  For each ``x`` the band's middle
``m(x) = (max_y d + min_y d) / 2`` is what a level path needs (it halves the band's spread):

* nose height reduction ``H(w) = max(0, m_n(x))`` against the nose width ``w(x)`` (at 14 mm
  depth, as the design table): the nose is lowered exactly onto the running level where its
  two-head shape would stand above it, and left as it is where it is lower (0 there);
* wing raise ``R(u) = max(0, -m_w(x))`` against ``u = s - s_TCP`` (the distance from the
  theoretical crossing point; the wing runs parallel to the other route, within 1:n^2 of
  this) up to ``x_T``, where ``m_n`` first reaches 0 (the unlowered nose at the running
  level: from there it carries the band's middle wheel), held on ``OVERLAP`` past it (both
  rails at the level, no gap at the hand-over) and faded to zero over ``FADE`` with a
  half-cosine (the wing is then below the wheel on the nose).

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
OUT_OF_REACH = 0.02  # lowering of the rail left out of a trace [m]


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
        ss = np.arange(kn - BEFORE, tip + AFTER + 1e-9, STEP)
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
    return metrics(ss, z, tip, start)


def derive(entry: str, route: str, tip_key: str, radius: float) -> dict:
    """The wing raise and nose height tables (see the module docstring)."""
    from simcore.turnout.catalogue import get_turnout

    kp = get_turnout(entry).route(route).key_points
    tip = kp[tip_key]
    kn = kp[tip_key.replace("nose_tip", "knuckle")]
    tcp = kp[tip_key.replace("nose_tip", "theoretical_crossing_point")]
    if not kn < tip:
        raise SystemExit(f"{tip_key} of {route} is met trailing: derive on a facing crossing")
    wing_alone = {"nose_height_reduction": [(0.0, OUT_OF_REACH), (0.2, OUT_OF_REACH)],
                  "wing_raise": []}
    u_kn = kn - tcp
    nose_alone = {"nose_height_reduction": [(0.0, 0.0), (0.2, 0.0)],
                  "wing_raise": [(u_kn - 0.02, 0.0), (u_kn, -OUT_OF_REACH),
                                 (10.0, -OUT_OF_REACH)]}
    ss, zw, _, _ = trace(entry, route, tip_key, radius, wing_alone)
    _, zn, w, _ = trace(entry, route, tip_key, radius, nose_alone, ss=ss)
    i0 = int(np.argmin(np.abs(ss - kn)))
    z0 = zw[i0]
    dw, dn = 2.0 * (zw - z0), 2.0 * (zn - z0)
    mid_w = 0.5 * (dw.max(axis=1) + dw.min(axis=1))
    mid_n = 0.5 * (dn.max(axis=1) + dn.min(axis=1))
    on_nose = np.isfinite(w)
    k_T = int(np.argmax(on_nose & (mid_n >= 0.0)))
    if not (on_nose[k_T] and mid_n[k_T] >= 0.0):
        raise SystemExit("the unlowered nose never reaches the running level in the window")
    u = ss - tcp
    u_T = float(u[k_T])
    # wing raise: the band's middle kept level on the wing up to the hand-over
    raise_u = np.maximum(0.0, -mid_w)
    u_rows = np.round(np.arange(u[i0], u_T + 1e-9, STEP_U), 6)
    r_rows = [(round(float(u[i0]) - STEP_U, 6), 0.0)]
    r_rows += [(float(v), float(np.interp(v, u, raise_u))) for v in u_rows]
    r_T = float(raise_u[k_T])
    r_rows.append((round(u_T, 6), r_T))
    r_rows.append((round(u_T + OVERLAP, 6), r_T))
    for f in np.linspace(0.0, 1.0, 11)[1:]:
        r_rows.append((round(u_T + OVERLAP + f * FADE, 6), r_T * 0.5 * (1.0 + np.cos(np.pi * f))))
    r_rows = _monotone_rows(r_rows)
    # nose height reduction against width: the two-head nose lowered onto the running level
    low_x = np.maximum(0.0, mid_n)
    wv, lv = w[on_nose], low_x[on_nose]
    order = np.argsort(wv)
    wv, lv = wv[order], lv[order]
    w_rows = np.round(np.arange(np.ceil(wv[0] / STEP_W) * STEP_W, wv[-1] + 1e-9, STEP_W), 6)
    h_rows = [(0.0, float(lv[0]))] + [(float(v), float(np.interp(v, wv, lv))) for v in w_rows]
    h_rows.append((round(float(w_rows[-1]) + 0.02, 6), 0.0))
    h_rows = _monotone_rows(h_rows)
    return {"wing_raise": [[a, round(b, 6)] for a, b in r_rows],
            "nose_height_reduction": [[a, round(max(0.0, b), 6)] for a, b in h_rows],
            "hand_over": {"u_m": u_T, "x_from_tip_m": float(ss[k_T] - tip),
                          "nose_width_m": float(w[k_T]), "raise_m": r_T}}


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
