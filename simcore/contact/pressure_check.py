"""Kik-Piotrowski peak pressure of one contact patch at a given normal force.

Used by the quality check of a vehicle pass (:mod:`simcore.indices.quality`)
to look again at the patches whose Hertz peak pressure ``p0`` is above the
plausibility bound: Hertz takes the curvatures at the deepest point as if
they held over the whole patch, so a patch that spans a change of curvature
(a gauge-corner junction, a fillet narrower than the patch) gets a pressure
no real contact has.  The Kik-Piotrowski method
(:mod:`simcore.contact.non_hertz`, [PiotrowskiKik2008]) builds the patch from
the real undeformed distance between the two surfaces instead.

Method (per patch): the rigid quasi-static contact of the section at the
wheelset's lateral shift (:func:`simcore.contact.geometry.solve_rigid`); the
candidate on the same rail part whose wheel coordinate ``S`` is nearest the
dynamic patch's (within :data:`MATCH_TOLERANCE`); its undeformed-distance
profile (:func:`~simcore.contact.non_hertz.gap_profile`); the vertical
approach at which the Kik-Piotrowski normal force equals the patch's normal
force ``N`` from the dynamics (bisection); the peak pressure there.  The
area-matched virtual penetration (:func:`~simcore.contact.non_hertz.
area_matched_epsilon`) is used, so a Hertzian patch keeps (within 0.3-10 %,
ellipticity-dependent) its Hertz pressure and only a non-Hertzian one
changes.

Limitations: the rigid state at the shift stands for the dynamic one (roll
and height differ in the dynamics by the elastic approach, and by more where
the wheelset is lifted or in two-point contact); the normal force is the
dynamics' Hertz force, not re-solved.  SI units: m, N, Pa.
"""

from __future__ import annotations

import math

import numpy as np

from simcore.errors import ContactError

#: Largest distance [m] between the dynamic patch's wheel coordinate S and the
#: rigid candidate's for the two to be taken as the same contact.
MATCH_TOLERANCE = 3.0e-3
#: Largest vertical approach searched beyond the candidate's rigid gap [m].
_APPROACH_MAX = 5.0e-3
#: Relative tolerance on the normal force (pressure error about a third of it)
#: and most iterations of the approach.
_REL_TOL = 1.0e-4
_MAX_ITER = 60
#: Half-width [m] of the band of wheel circles around the seed given to the method.
PROFILE_WINDOW = 0.025


def kp_pressure_at_load(wheelset, track, side: str, y: float, N: float, y_wheel: float,
                        part_name: str, *, E: float, nu: float, geometry=None) -> dict:
    """Kik-Piotrowski peak pressure [Pa] of the patch of normal force ``N`` [N].

    Parameters
    ----------
    wheelset : simcore.contact.wheelset.Wheelset
    track : simcore.contact.wheelset.Track
        The cross-section at the patch's position.
    side : {"left", "right"}
    y : float [m]
        Lateral shift of the wheelset relative to the rails (track frame, + left).
    N : float [N]
        Normal force of the patch (> 0).
    y_wheel : float [m]
        Wheel profile coordinate S of the dynamic patch.
    part_name : str
        Rail part of the patch (e.g. ``"nose"``).
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio (identical bodies).
    geometry : tuple of SideGeometry, optional
        ``(left, right)`` search geometry of ``wheelset`` on ``track``, to reuse.

    Returns
    -------
    dict
        ``p_max`` [Pa] (None when the patch could not be matched), ``a``, ``b``
        [m] (equivalent semi-axes), ``N`` [N] (the solved patch's force), ``d_S`` [m] (distance of the matched
        candidate from the patch), ``reason`` (why there is no value, or None).
    """
    from simcore.contact.geometry import side_geometry, side_params, solve_rigid
    from simcore.contact.hertz import hertz_exact
    from simcore.contact.non_hertz import (GapProfile, area_matched_epsilon, gap_profile,
                                           kik_piotrowski)

    none = {"p_max": None, "a": None, "b": None, "N": None, "d_S": None, "part": part_name}
    if not (math.isfinite(N) and N > 0 and math.isfinite(y) and math.isfinite(y_wheel)):
        return {**none, "reason": "no load or position"}
    if geometry is None:
        geometry = (side_geometry(wheelset, track, "left"),
                    side_geometry(wheelset, track, "right"))
    try:
        rig = solve_rigid(wheelset, track, np.array([float(y)]), geometry=geometry,
                          check_clearance=False)
    except ContactError as exc:
        return {**none, "reason": f"no rigid contact at the shift ({exc})"}
    sg = geometry[0 if side == "left" else 1]
    c = rig.side(side)
    names = [p.name for p in sg.parts]
    ok = c.valid[0] & ~c.lateral[0] & np.array([0 <= int(p) < len(names)
                                                and names[int(p)] == part_name
                                                for p in c.part[0]])
    if not ok.any():
        return {**none, "reason": f"no rigid candidate on {part_name} at the shift"}
    d = np.where(ok, np.abs(c.y_wheel[0] - y_wheel), np.inf)
    k = int(np.argmin(d))
    if d[k] > MATCH_TOLERANCE:
        return {**none, "d_S": float(d[k]),
                "reason": f"the rigid contact on {part_name} is {d[k] * 1e3:.1f} mm away on "
                          "the wheel"}
    ys, ph, ps = side_params(side, rig.y, rig.roll, rig.yaw)
    # only the circles within PROFILE_WINDOW of the seed: a patch is at most about
    # 20 mm wide, and the method's cost grows with the circles it is given
    j_seed = int(c.circle[0, k])
    circles = sg.circles
    cols = np.flatnonzero(np.abs(circles.S - circles.S[j_seed]) <= PROFILE_WINDOW)
    full = gap_profile(circles, sg.parts[int(c.part[0, k])], ys, rig.zc, ph, ps)
    prof = GapProfile(*(getattr(full, f)[..., cols] for f in ("S", "gap", "X", "Y", "Z",
                                                                "slope", "A")))
    # the other candidates on this part are seeds too, at no approach: they bound
    # this patch's region at the ridge toward their valleys (watershed), so a
    # second patch with a rigid gap does not spread into the first one's valley
    others = [m for m in np.flatnonzero(c.valid[0] & ~c.lateral[0]
                                        & (c.part[0] == c.part[0, k])) if m != k]
    j_all = [j_seed] + [int(c.circle[0, m]) for m in others]
    inside = [j for j in j_all if abs(circles.S[j] - circles.S[j_seed]) <= PROFILE_WINDOW]
    seed = np.array([[int(np.searchsorted(cols, j)) for j in inside]])
    g_seeds = prof.gap[0, seed[0]]
    g0 = float(g_seeds[0])
    eps = area_matched_epsilon(0.5 * c.k_wheel_long[0, k],
                               0.5 * (c.k_wheel_lat[0, k] + c.k_rail_lat[0, k]), E, nu)
    eps_all = np.full(seed.shape, float(eps))

    def solve(D):
        approach = g_seeds.copy()
        approach[0] = g0 + D
        return kik_piotrowski(prof, seed, approach[None, :], E, nu, eps=eps_all)

    # N grows about as approach^1.5 (exactly so for a Hertzian gap): the step
    # D <- D (N / N(D))^(2/3) converges in a few iterations; it is kept inside the
    # bracket found so far (geometric bisection otherwise), so it always converges
    lo, hi = 0.0, math.inf
    # start from Hertz's approach for N (normal -> vertical): two or three steps
    h = hertz_exact(np.array([0.5 * c.k_wheel_long[0, k]]),
                    np.array([0.5 * (c.k_wheel_lat[0, k] + c.k_rail_lat[0, k])]),
                    np.array([float(N)]), E, nu)
    cos0 = math.cos(math.atan(float(prof.slope[0, seed[0, 0]])))
    D = float(h.delta[0]) / max(cos0, 0.05)
    if not (math.isfinite(D) and D > 0.0):
        D = 1.0e-4
    r = None
    for _ in range(_MAX_ITER):
        r = solve(D)
        n_d = float(r.N[0, 0])
        if n_d > 0.0 and abs(N / n_d - 1.0) < _REL_TOL:
            break
        if n_d < N:
            lo = D
        else:
            hi = D
        if hi <= lo * (1.0 + 1e-12):
            break
        nxt = D * (N / n_d) ** (2.0 / 3.0) if n_d > 0.0 else D * 10.0
        if not (lo < nxt < hi):
            nxt = math.sqrt(lo * hi) if (lo > 0 and math.isfinite(hi)) else \
                (10.0 * D if not math.isfinite(hi) else 0.1 * D)
        if nxt > _APPROACH_MAX:
            if D >= _APPROACH_MAX:
                return {**none, "reason": "the patch needs an approach beyond 5 mm"}
            nxt = _APPROACH_MAX
        D = nxt
    else:
        return {**none, "reason": "the approach for the normal force did not converge"}
    return {"p_max": float(r.p_max[0, 0]), "a": float(r.a_eq[0, 0]),
            "b": float(r.b_eq[0, 0]), "N": float(r.N[0, 0]), "d_S": float(d[k]),
            "part": part_name, "reason": None}
