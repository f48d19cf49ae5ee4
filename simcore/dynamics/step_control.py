"""Adaptive step size control of the pass integration (opt-in; the fixed step is the default).

The step of :func:`simcore.dynamics.kernels.step` is first order: backward
Euler for the wheelsets (linearly implicit start, Newton with exact Hertz
forces) and semi-implicit Euler for the other bodies.  Its local error over a
step ``h`` from ``t_n`` is ``le = -(h^2 / 2) y'' + O(h^3)`` for every state
component ``y`` (displacements ``q`` [m, rad], velocities ``v`` [m/s, rad/s],
rail and track-piece deflections [m]).

Error estimate (explicit-Euler predictor against the implicit corrector, the
first-order case of the predictor-corrector estimate of the BDF codes,
[HW1996]; [HNW1993] §II.4 for the norm and the controller below).  The
step's slope is ``d_{n+1} = (y_{n+1} - y_n) / h`` and the previous step's
``d_n = (y_n - y_{n-1}) / h_prev``, the derivative at ``t_n``; so
``y'' ~ (d_{n+1} - d_n) / h`` and::

    est_i = 0.5 |(y_{n+1} - y_n) - (h / h_prev) (y_n - y_{n-1})|

which is half the distance between the step's result and the explicit-Euler
prediction ``y_n + h d_n``.  It costs no extra force evaluation.  The error
norm is the maximum over the components (a maximum, not the root mean square
of [HNW1993] §II.4, so that one wheel's impact is not
averaged away over the quiet bodies)::

    err = max_i est_i / (atol_i + rtol max(|y_{n,i}|, |y_{n+1,i}|))

with ``atol_i`` = ``atol_displacement`` [m] (rotations [rad] alike) for
displacements and deflections, ``atol_velocity`` [m/s] ([rad/s]) for
velocities; the spin angle of a wheelset (its unbounded rotation) is left out,
its spin velocity is in.  A step with ``err > 1`` is rejected and repeated
from its saved start state (unless it is already ``dt_min``); a step whose
kernel status is a failure (NaN, runaway, off table, wheel lift) above
``dt_min`` is rejected the same way with a quarter of its step.  The next step
([HNW1993] §II.4, exponent ``1 / (p + 1)`` with ``p = 1``)::

    h_new = h min(facmax, max(facmin, 0.9 err^(-1/2))),  dt_min <= h_new <= dt_max

with ``facmax = 2`` (1 right after a rejection) and ``facmin = 0.2``.  The first
step of a run is ``numerics.time_step`` and is accepted as it is (no previous
slope).

Contact force (the force lag).  The step's implicit solve
(:func:`simcore.dynamics.kernels.local_newton`) takes each contact
candidate's penetration linear in the wheelset's and rails' increments from
the start of the step, at the start's position along the track: the rail's
change along ``s`` over the step (``V h dpen/ds``: a check rail's or wing
rail's flare, a switch blade's rise, the nose ramp) is seen only at the next
step's start.  That is an error of first order in ``h`` in the normal force,
not in the states' second derivative: where a rail guides the wheelset, the
wheelset's path is smooth (``y'' ~ 0``, the estimate above sees nothing) while
its penetration sits ``V h dpen/ds`` deeper than the solve assumed.  Measured
(``benchmarks/bench_step_control.py --diagnose``, 20 km/h, the first
wheelset's right wheel on the check rail, a contact at 81 deg): at 1 ms steps
the penetration 17 um against 8 um of the fixed 0.125 ms run with the
wheelset's lateral position 0.01 mm apart, the check-rail force 98 against
33 kN, the filtered Y +62 %.  The estimate: after a step, the penetration the
solve ended with (:func:`predict_penetrations`, from the candidates of the
step's start and the step's increments) against the one the contact
evaluation at the next step's start finds (``cg``), as Hertz forces::

    e_lag = max_candidates |C pen_true^1.5 - C pen_solved^1.5|
            / (force_atol + force_rtol max(N_true, N_solved))  *  h / h_prev

scaled from the previous step ``h_prev`` (whose lag it is) to this step ``h``
(first order).  It is known when the step's own contact evaluation is done,
so a step with ``e_lag > 1`` is rejected like one with ``err > 1`` and the
controller takes the smaller of ``err^(-1/2)`` and ``e_lag^(-1)`` (exponent
``1 / p`` of a first-order error).  A landing (a candidate the solve left
open that the next position closes) is the same estimate with
``N_solved = 0``; a lift-off the reverse.  Candidates are matched by their
table slot; a slot whose rail part changes reads as a force jump (a shorter
step, never a longer one).  Defaults ``force_rtol = 0.1``, ``force_atol =
5 kN`` (about 5 % of a loaded wheel's static 110 kN; our choice: the order of
the fixed 0.125 ms path's own lag on the check rail, not tuned towards the
benchmark's numbers); ``force_rtol = 0`` leaves the estimate out.  With
``substeps = True`` a split step is not estimated (its last substep's
candidates are not the step's start).

Outputs: the sample instants are those of the fixed-step run
(``output_every`` steps of ``numerics.time_step``): a step that would pass a
sample instant is shortened, and the steps before it evened out, so that one
lands on it.  The peak hold (:mod:`simcore.dynamics.peak_record`) folds in
every accepted step (and every substep of it); the interval means of the wheel
forces are weighted by the step length.

The contact-period rule.  The fixed path splits a step into substeps where it
is longer than 1/12 of a wheel's oscillation period on its contact stiffness
(:func:`simcore.dynamics.kernels.substeps_needed`); on a loaded tread that is
about 0.32 ms everywhere (measured: the adaptive step held to it never went
above 0.321 ms on the [VAMPIRE-Turnout] benchmark pass), so an adaptive step held to the rule
saves nothing.  By default (``substeps = False``) the error control alone sets
the step: backward Euler is L-stable, so the unexcited contact oscillation is
damped, not amplified, at a longer step, and where it is excited (a landing, a
jump of the contact) the wheelset's vertical and roll velocities set the step
(``limited_by`` in the run's ``step_control`` block).  The quality block's
``step_size`` check counted every step under its 10 steps per period and
flagged them; it now judges the adaptive step by what its control
guarantees (:func:`simcore.indices.quality.step_size_adaptive`): every
accepted step has ``max(err, e_lag) <= 1`` except where the step is already
``dt_min``, and those sample intervals (``RunRecord.step_error`` > 1: a
landing or force jump not resolved even at ``dt_min``) are flagged; the
count under the contact-period rule is reported beside it, not flagged.
With ``substeps = True`` the step is held to the rule
(:func:`contact_step_limit`) and split at ``dt_min`` beyond it, as in the
fixed path.

Whose error: by default the wheelsets' states and the track's
(``norm_bodies = "wheelsets"``: the track piece's and rails' deflections and, on
the track with rail masses, the sleepers' and the rails' and sleepers'
vertical velocities, which are states of their own there); with ``"all"`` every body's, but then the fast
pitch of a three-piece bogie's bolster (32.7 kg m^2 on its wedges) holds the step
near 0.25 ms on plain track (measured on the approach of the [VAMPIRE-Turnout] benchmark pass).  The other
bodies are integrated explicitly (semi-implicit Euler) at the wheelsets' step;
their stability is not error-controlled, only guarded by the runaway check.

The estimate is asymptotic: where the contact force jumps (a candidate
change, a nose or switch-tip landing) ``y''`` is not bounded and the estimate
only says "large"; the controller then goes down to ``dt_min``.  The evidence
that the defaults are accurate enough is measured, not implied:
``benchmarks/bench_step_control.py`` and ``docs/turnout-pass.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from simcore.dynamics import kernels as kn
from simcore.errors import ScenarioError

#: a wheelset's track states (kernels.step's ``tr`` columns): track piece, four rail
#: deflections, two sleepers (rail masses only)
N_TRACK_STATES = 7

#: controller constants ([HNW1993] §II.4)
SAFETY = 0.9
FAC_MAX = 2.0
FAC_MIN = 0.2

# the controller's state between compiled calls (``ctrl`` array)
C_T, C_H, C_HPREV, C_HAVE_PREV, C_NEXT, C_ACCEPTED, C_REJECTED, C_REJECTED_LAST, \
    C_HMIN, C_HMAX, C_ERRMAX, C_CALLS, C_HAVE_PRED, C_REJ_LAG, C_REJ_FAIL = range(15)
NCTRL = 15


@dataclass
class StepControl:
    """How the pass integration chooses its step.

    ``mode`` ``"fixed"``: every step is ``RunSettings.dt`` (the default, and
    the path of every run before this option).  ``"adaptive"``: the step
    control of this module between ``dt_min`` and ``dt_max`` [s] with the
    tolerances ``rtol`` [-], ``atol_displacement`` [m] and ``atol_velocity``
    [m/s]; ``dt_min``/``dt_max`` None: ``dt / 4`` and ``4 dt``.
    """

    mode: str = "fixed"
    rtol: float = 1e-3
    atol_displacement: float = 1e-6
    atol_velocity: float = 1e-3
    dt_min: float | None = None
    dt_max: float | None = None
    #: whose states enter the error norm: "all" bodies, or the "wheelsets" (and
    #: the track states) only
    norm_bodies: str = "wheelsets"
    #: hold the step to the fixed path's contact-period rule
    #: (:func:`simcore.dynamics.kernels.substeps_needed`): no longer than it leaves
    #: unsplit (:func:`contact_step_limit`), split beyond it at ``dt_min``; off by
    #: default (the rule sets about 0.32 ms on a loaded tread everywhere)
    substeps: bool = False
    #: tolerances of the contact-force estimate (module docstring, "Contact force"):
    #: relative [-] and absolute [N] on each candidate's Hertz normal force; a
    #: ``force_rtol`` of 0 leaves the estimate out
    force_rtol: float = 0.1
    force_atol: float = 5e3

    def bounds(self, dt: float) -> tuple[float, float]:
        """(dt_min, dt_max) [s] for the nominal step ``dt`` [s], validated."""
        lo = dt / 4.0 if self.dt_min is None else float(self.dt_min)
        hi = 4.0 * dt if self.dt_max is None else float(self.dt_max)
        if not (lo > 0.0 and np.isfinite(hi) and lo <= dt <= hi):
            raise ScenarioError(f"step control: need 0 < dt_min <= time_step <= dt_max "
                                f"(dt_min {lo:g} s, time_step {dt:g} s, dt_max {hi:g} s)")
        return lo, hi

    def validate(self) -> None:
        if self.norm_bodies not in ("all", "wheelsets"):
            raise ScenarioError(f"step control norm_bodies {self.norm_bodies!r}: use 'all' or "
                                "'wheelsets'")
        if self.mode not in ("fixed", "adaptive"):
            raise ScenarioError(f"step control mode {self.mode!r}: use 'fixed' or 'adaptive'")
        for name in ("rtol", "atol_displacement", "atol_velocity", "force_atol"):
            x = getattr(self, name)
            if not (np.isfinite(x) and x > 0.0):
                raise ScenarioError(f"step control: {name} must be a finite number > 0")
        if not (np.isfinite(self.force_rtol) and self.force_rtol >= 0.0):
            raise ScenarioError("step control: force_rtol must be a finite number >= 0")


@njit(cache=True, inline="always")
def _err_component(new, old, dprev, ratio, have_prev, atol, rtol):
    """Scaled error estimate of one component (module docstring)."""
    if have_prev < 0.5:
        return 0.0
    est = 0.5 * abs((new - old) - ratio * dprev)
    sc = atol + rtol * max(abs(new), abs(old))
    return est / sc


@njit(cache=True, inline="always")
def _shrink(err, e_lag):
    """The controller's factor before safety and bounds: ``err^(-1/2)`` for the
    second-order local error of the states, ``e_lag^(-1)`` for the first-order
    force lag (module docstring), the smaller; ``inf`` when both are 0."""
    f = np.inf
    if err > 0.0:
        f = 1.0 / math.sqrt(err)
    if e_lag > 0.0:
        f = min(f, 1.0 / e_lag)
    return f


@njit(cache=True)
def contact_step_limit(rec, ws_body, mass, m_rail=0.0, k_pad=0.0):
    """Longest step [s] that :func:`simcore.dynamics.kernels.substeps_needed` would not
    split: the shortest wheel-on-contact period
    (:func:`simcore.dynamics.kernels.shortest_contact_period`, with the rail mass
    ``m_rail`` [kg] on its pad ``k_pad`` [N/m] of the ``moving_mass`` track, 0 otherwise)
    over :data:`simcore.dynamics.kernels.SUBSTEP_STEPS_PER_PERIOD`; ``inf`` without
    contact."""
    return kn.shortest_contact_period(rec, ws_body, mass, m_rail, k_pad) \
        / kn.SUBSTEP_STEPS_PER_PERIOD


@njit(cache=True)
def predict_penetrations(cg, q, sq, tr, st, ws_body, flexible, pen_pred, c_pred):
    """The penetration [m] (``pen_pred``) and Hertz constant (``c_pred``) each
    candidate near contact ends the step with in the wheelsets' implicit solve
    (:func:`simcore.dynamics.kernels.local_newton`: linear in the increments of
    the wheelset's y, z, roll and of its rails, from the start of the step ``sq``,
    ``st`` to its end ``q``, ``tr``), from the candidates ``cg`` of the step's
    start; NaN where no candidate was near contact.  A candidate on a part held by
    the bearers (``CG_BEAR``) moves with the track piece only (its ``CG_GT``)."""
    NW = ws_body.size
    K2 = cg.shape[2]
    for w in range(NW):
        b = ws_body[w]
        dy = q[b, 1] - sq[b, 1]
        dz = q[b, 2] - sq[b, 2]
        dr = q[b, 3] - sq[b, 3]
        for side in range(2):
            sgn = 1.0 if side == 0 else -1.0
            for k in range(K2):
                c = cg[w, side, k]
                if c[kn.CG_ON] < 0.5:
                    pen_pred[w, side, k] = np.nan
                    continue
                dg = c[kn.CG_GY] * dy + c[kn.CG_GZ] * dz + c[kn.CG_GR] * dr
                if flexible:
                    # over the track piece: a candidate on a part held by the bearers
                    # has no rail-deflection gradient but its own (kernels._on_bearers)
                    gt = c[kn.CG_GT] if c[kn.CG_BEAR] > 0.5 else c[kn.CG_GLAT] * sgn
                    dg += c[kn.CG_GLAT] * (tr[w, 1 + side] - st[w, 1 + side]) \
                        + c[kn.CG_GVERT] * (tr[w, 3 + side] - st[w, 3 + side]) \
                        + gt * (tr[w, 0] - st[w, 0])
                pen_pred[w, side, k] = c[kn.CG_PEN] - c[kn.CG_PROJ] * dg
                c_pred[w, side, k] = c[kn.CG_C]


@njit(cache=True)
def force_lag_error(cg, pen_pred, c_pred, rtol, atol, worst):
    """Scaled error of the normal forces the last accepted step left (module
    docstring, "Contact force"): per candidate, the Hertz force ``C pen^1.5``
    [N] of the contact evaluated at the step's end (``cg``, the table at the new
    position along the track) against the one the implicit step solved for
    (:func:`predict_penetrations`), over ``atol + rtol max(N_true, N_solved)``;
    the maximum over the candidates, its wheelset in ``worst[0]``."""
    NW = cg.shape[0]
    K2 = cg.shape[2]
    err = 0.0
    for w in range(NW):
        for side in range(2):
            for k in range(K2):
                c = cg[w, side, k]
                n_true = 0.0
                if c[kn.CG_ON] > 0.5 and c[kn.CG_PEN] > 0.0:
                    n_true = c[kn.CG_C] * c[kn.CG_PEN] ** 1.5
                pp = pen_pred[w, side, k]
                n_solved = c_pred[w, side, k] * pp ** 1.5 if pp > 0.0 else 0.0
                if n_true == 0.0 and n_solved == 0.0:
                    continue
                e = abs(n_true - n_solved) / (atol + rtol * max(n_true, n_solved))
                if e > err:
                    err = e
                    worst[0] = w
    return err


# nogil: the job's monitor thread runs while a chunk is being integrated
@njit(cache=True, nogil=True)
def run_chunk_adaptive(t_stop, t_sample, i_out, q, v, tr, trd, estate, s_start, V, pos0, mass,
                       inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb,
                       eparam, ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy, t_fields,
                       t_part, t_sec, t_zc, t_roll, tol, law, ktab, mu, G, lp0, lp1, lp2, lp3,
                       track, carbodies, lift_limit, F, Fr, Cw, Kw, kfac, rec, cg, ok,
                       out_t, out_ws, out_wheel, out_patch, out_acc, out_body, out_sub, wsum,
                       out_peak, wpeak, wlast, ctrl, tolv, dprev_q, dprev_v, dprev_tr, dprev_trd,
                       out_hmin, out_nstep, out_emax, max_steps, who, in_norm, pen_pred,
                       c_pred):
    """Integrate from ``ctrl[C_T]`` to ``t_stop`` [s] with the adaptive step.

    Arguments as :func:`simcore.dynamics.kernels.run_chunk`, but the call runs
    to a time, not a step count: ``t_sample`` [s] is the output period (a
    sample is recorded at every multiple of it, ``ctrl[C_NEXT]`` the index of
    the next), ``ctrl`` (:data:`NCTRL`) the controller state carried between
    calls, ``tolv`` = (rtol, atol_displacement [m], atol_velocity [m/s],
    dt_min [s], dt_max [s], substeps, force_rtol [-], force_atol [N]),
    ``dprev_*`` the previous accepted step's increments of ``q``, ``v``,
    ``tr`` and ``trd``, ``out_hmin`` (n,) the shortest accepted step [s] of
    each sample interval, ``out_nstep`` (n,) its accepted steps and
    ``out_emax`` (n,) their largest scaled error [-], ``who`` (NB + NW,
    N_TRACK_STATES + 1, 2) counts, per component (bodies' displacement ``[i,
    r, 0]`` and velocity ``[i, r, 1]``, track states ``[NB + w, r, 0]`` and
    their velocities ``[NB + w, r, 1]``, a wheelset's contact normal force
    ``[NB + w, N_TRACK_STATES, 1]``), the accepted steps whose error it set
    (where the control is limited); ``pen_pred``, ``c_pred`` (NW, 2, 2K) the
    penetrations the last accepted step solved for
    (:func:`predict_penetrations`), carried between calls.  At most
    ``max_steps`` step attempts per call.  Returns
    ``(status, attempts, i_out)``; on a failure at ``dt_min`` the state is the
    one of the failing step.
    """
    NW = ws_body.size
    NB = mass.size
    NC = carbodies.size
    rtol = tolv[0]
    atol_q = tolv[1]
    atol_v = tolv[2]
    dt_min = tolv[3]
    dt_max = tolv[4]
    force_rtol = tolv[6]
    force_atol = tolv[7]
    worst = np.zeros(1, np.int64)
    flexible = track[6] < 0.5
    # the rail mass and pad the contact period sees (0: rigid or massless rails), as
    # in kernels.run_chunk
    m_rail = track[9] if (flexible and track[8] > 0.5) else 0.0
    k_pad = track[10] if m_rail > 0.0 else 0.0
    massive = flexible and track[8] > 0.5
    # track states in the norm: the track piece and four rail deflections, and with
    # rail masses the two sleepers (kernels.step)
    n_track = N_TRACK_STATES if massive else 5
    vprev = np.empty((NC, 6))
    wnow = np.empty((NW, 2, 3))
    sq = np.empty_like(q)
    sv = np.empty_like(v)
    st = np.empty_like(tr)
    std = np.empty_like(trd)
    se = np.empty_like(estate)
    spk = np.empty_like(wpeak)
    slast = np.empty_like(wlast)
    status = kn.ST_OK
    attempts = 0
    most_sub = 1
    while attempts < max_steps:
        t = ctrl[C_T]
        if t >= t_stop * (1.0 - 1e-12):
            break
        k_next = ctrl[C_NEXT]
        t_b = min(k_next * t_sample, t_stop)
        rem = t_b - t
        h_prop = ctrl[C_H]
        if tolv[5] > 0.5:
            # with the substep rule: no longer than the rule would leave unsplit
            # (a longer step would be split into as many calls), not below dt_min
            h_c = contact_step_limit(rec, ws_body, mass, m_rail, k_pad) * (1.0 - 1e-9)
            if h_c < h_prop:
                h_prop = max(dt_min, h_c)
        # land on the next sample instant (or the end): even out the steps before it
        n_to = math.ceil(rem / h_prop * (1.0 - 1e-9))
        if n_to < 1:
            n_to = 1
        h = rem / n_to
        lands = n_to == 1
        attempts += 1
        # the start state, for a rejection
        kn._save_step_state(q, v, tr, trd, estate, wpeak, wlast, sq, sv, st, std, se, spk,
                            slast)
        for c in range(NC):
            for r in range(6):
                vprev[c, r] = v[carbodies[c], r]
        s_ref = s_start + V * t
        nsub = kn.substeps_needed(rec, ws_body, mass, h, m_rail, k_pad) if tolv[5] > 0.5 else 1
        hs = h / nsub
        for m in range(nsub):
            status = kn.step(q, v, tr, trd, estate, s_ref + V * m * hs, hs, V, pos0, mass,
                             inertia, geo, ws_of_body, fixed_x, etype, ea, eb, epoint, eda, edb,
                             eparam, ws_body, ws_table, ws_dr, ws_r0, a0, t_s, t_y0, t_dy,
                             t_fields, t_part, t_sec, t_zc, t_roll, tol, law, ktab, mu, G, lp0,
                             lp1, lp2, lp3, track, F, Fr, Cw, Kw, kfac, rec, cg, ok)
            ctrl[C_CALLS] += 1.0
            if status != kn.ST_OK:
                break
            if m < nsub - 1:
                kn._hold_substep_peaks(wpeak, wlast, rec, q, pos0, mass, ws_body,
                                       s_ref + V * m * hs, hs, m_rail, k_pad)
        if status == kn.ST_OK and kn._wheel_lifted(rec, q, tr, ws_body, lift_limit):
            status = kn.ST_LIFT
        # error estimate
        err = 0.0
        e_lag = 0.0
        wi, wr, wk = 0, 0, 0
        if status == kn.ST_OK and force_rtol > 0.0 and nsub == 1 \
                and ctrl[C_HAVE_PRED] > 0.5:
            # the contact forces the last step left at this step's start (cg), scaled
            # to this step's length: the lag is first order in h
            e_lag = force_lag_error(cg, pen_pred, c_pred, force_rtol, force_atol, worst) \
                * h / ctrl[C_HPREV]
        if status == kn.ST_OK:
            hp = ctrl[C_HPREV]
            have = ctrl[C_HAVE_PREV]
            ratio = h / hp if hp > 0.0 else 0.0
            for i in range(NB):
                if not in_norm[i]:
                    continue
                wsb = ws_of_body[i] >= 0
                for r in range(6):
                    if not (wsb and r == 4):
                        e = _err_component(q[i, r], sq[i, r], dprev_q[i, r], ratio, have,
                                           atol_q, rtol)
                        if e > err:
                            err = e
                            wi, wr, wk = i, r, 0
                    e = _err_component(v[i, r], sv[i, r], dprev_v[i, r], ratio, have,
                                       atol_v, rtol)
                    if e > err:
                        err = e
                        wi, wr, wk = i, r, 1
            if flexible:
                for w in range(NW):
                    for r in range(n_track):
                        e = _err_component(tr[w, r], st[w, r], dprev_tr[w, r], ratio, have,
                                           atol_q, rtol)
                        if e > err:
                            err = e
                            wi, wr, wk = NB + w, r, 0
                    # with rail masses the rails' and sleepers' vertical velocities
                    # are states of their own (massless rails: trd is the increment)
                    for r in range(3 if massive else n_track, n_track):
                        e = _err_component(trd[w, r], std[w, r], dprev_trd[w, r], ratio,
                                           have, atol_v, rtol)
                        if e > err:
                            err = e
                            wi, wr, wk = NB + w, r, 1
        reject = False
        h_new = h
        if status != kn.ST_OK:
            if h > dt_min * (1.0 + 1e-9):
                reject = True
                h_new = max(dt_min, 0.25 * h)
                ctrl[C_REJ_FAIL] += 1.0
            else:
                return status, attempts, i_out
        elif (err > 1.0 or e_lag > 1.0) and h > dt_min * (1.0 + 1e-9):
            reject = True
            h_new = max(dt_min, h * max(FAC_MIN, SAFETY * _shrink(err, e_lag)))
            if e_lag > 1.0 and e_lag * e_lag >= err:
                ctrl[C_REJ_LAG] += 1.0
        if reject:
            kn._save_step_state(sq, sv, st, std, se, spk, slast, q, v, tr, trd, estate, wpeak,
                                wlast)
            ctrl[C_H] = h_new
            ctrl[C_REJECTED] += 1.0
            ctrl[C_REJECTED_LAST] = 1.0
            status = kn.ST_OK
            continue
        # accepted
        if e_lag > err:
            who[NB + worst[0], N_TRACK_STATES, 1] += 1
        elif err > 0.0:
            who[wi, wr, wk] += 1
        if max(err, e_lag) > ctrl[C_ERRMAX]:
            ctrl[C_ERRMAX] = max(err, e_lag)
        fmax = 1.0 if ctrl[C_REJECTED_LAST] > 0.5 else FAC_MAX
        fac = FAC_MAX if err <= 0.0 and e_lag <= 0.0 else \
            min(fmax, max(FAC_MIN, SAFETY * _shrink(err, e_lag)))
        h_next = h * fac
        if lands and h < h_prop:
            # a step shortened to land on a sample: do not let the shortening shrink the next
            h_next = min(max(h_next, h_prop), h_prop * fmax) if err <= 1.0 else h_next
        ctrl[C_H] = min(dt_max, max(dt_min, h_next))
        ctrl[C_REJECTED_LAST] = 0.0
        for i in range(NB):
            for r in range(6):
                dprev_q[i, r] = q[i, r] - sq[i, r]
                dprev_v[i, r] = v[i, r] - sv[i, r]
        for w in range(NW):
            for r in range(N_TRACK_STATES):
                dprev_tr[w, r] = tr[w, r] - st[w, r]
                dprev_trd[w, r] = trd[w, r] - std[w, r]
        ctrl[C_HPREV] = h
        ctrl[C_HAVE_PREV] = 1.0
        if force_rtol > 0.0 and nsub == 1:
            # cg still holds this step's start: what its implicit solve assumed
            predict_penetrations(cg, q, sq, tr, st, ws_body, flexible, pen_pred, c_pred)
            ctrl[C_HAVE_PRED] = 1.0
        else:
            ctrl[C_HAVE_PRED] = 0.0
        ctrl[C_ACCEPTED] += 1.0
        if h < ctrl[C_HMIN]:
            ctrl[C_HMIN] = h
        if h > ctrl[C_HMAX]:
            ctrl[C_HMAX] = h
        if nsub > most_sub:
            most_sub = nsub
        t_new = t_b if lands else t + h
        ctrl[C_T] = t_new
        # interval means weighted by the step length
        kn._fold_step_forces(wpeak, wlast, rec, q, pos0, mass, ws_body,
                             s_ref + V * (nsub - 1) * hs, hs, m_rail, k_pad, wnow, wsum, h)
        if i_out < out_hmin.size:
            if h < out_hmin[i_out]:
                out_hmin[i_out] = h
            out_nstep[i_out] += 1
            if max(err, e_lag) > out_emax[i_out]:
                out_emax[i_out] = max(err, e_lag)
        if lands and t_b == k_next * t_sample and i_out < out_t.size:
            out_t[i_out] = t_b
            out_sub[i_out] = most_sub
            most_sub = 1
            s_next = s_start + V * t_b
            for w in range(NW):
                kn._record_wheelset(out_ws, i_out, w, ws_body[w], q, v, tr, s_next, pos0)
                for side in range(2):
                    kn._record_wheel(out_wheel, wsum, i_out, w, side, wnow[w, side, 0],
                                     wnow[w, side, 1], wnow[w, side, 2])
                    kn._record_peaks(out_peak, wpeak, i_out, w, side)
                    kn._record_patches(out_patch, rec, i_out, w, side)
            for c in range(NC):
                kn._record_carbody_acc(out_acc, i_out, c, carbodies[c], v, vprev, q, s_next,
                                       pos0, geo, V, h)
            for i in range(NB):
                for r in range(6):
                    out_body[i_out, i, r] = q[i, r]
            i_out += 1
            ctrl[C_NEXT] = k_next + 1.0
    return status, attempts, i_out


DOF_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
TRACK_NAMES = ("track_y", "rail_y_left", "rail_y_right", "rail_z_left", "rail_z_right",
               "sleeper_z_left", "sleeper_z_right")


def _limited_by(who: np.ndarray, system) -> dict:
    """{component: share of the accepted steps whose error it set}, the five largest."""
    total = who.sum()
    if total == 0:
        return {}
    names = list(system.body_names) + [f"wheelset {w + 1}" for w in range(system.n_wheelsets)]
    out = {}
    for flat in np.argsort(who, axis=None)[::-1][:5]:
        i, r, k = np.unravel_index(flat, who.shape)
        if who[i, r, k] == 0:
            break
        if i >= system.n_bodies and r == N_TRACK_STATES:
            label = f"{names[i]} contact normal force"
        elif i >= system.n_bodies:
            label = f"{names[i]} {TRACK_NAMES[r]}{' velocity' if k else ''}"
        else:
            label = f"{names[i]} {DOF_NAMES[r]}{' velocity' if k else ''}"
        out[label] = round(float(who[i, r, k] / total), 4)
    return out


def run_adaptive(model, control: StepControl, settings, q, v, tr, trd, estate, s_start: float,
                 n_total: int, outs: dict, wsum, wpeak, wlast, report, should_stop, fail,
                 judge, progress: dict) -> tuple[int, int, dict]:
    """The chunked driver of :func:`simcore.dynamics.integrate.run` for the adaptive step.

    Runs to the time of the fixed path's ``n_total`` steps of ``settings.dt``,
    recording at the same instants (every ``settings.output_every`` steps of
    ``settings.dt``).  Returns ``(accepted steps, i_out, stats)``; ``stats``
    the controller's counts.  ``judge(t, status)`` and ``fail(status, t)`` raise
    the run's failure for a failed step (they are the fixed path's);
    ``progress`` gets ``i_out`` and ``done`` (accepted steps) after every call,
    for the partial record of a failed or cancelled run.
    """
    from simcore.contact.tables import JUMP_TOLERANCE
    from simcore.hooks import checkpoint

    control.validate()
    dt = settings.dt
    dt_min, dt_max = control.bounds(dt)
    s = model.sys
    t_end = n_total * dt
    t_sample = settings.output_every * dt
    ctrl = np.zeros(NCTRL)
    ctrl[C_H] = dt
    ctrl[C_NEXT] = 1.0
    ctrl[C_HMIN] = np.inf
    tolv = np.array([control.rtol, control.atol_displacement, control.atol_velocity,
                     dt_min, dt_max, 1.0 if control.substeps else 0.0, control.force_rtol,
                     control.force_atol])
    pen_pred = np.full(model.cg.shape[:3], np.nan)
    c_pred = np.zeros(model.cg.shape[:3])
    dq = np.zeros_like(q)
    dv = np.zeros_like(v)
    dtr = np.zeros_like(tr)
    dtrd = np.zeros_like(trd)
    who = np.zeros((s.n_bodies + s.n_wheelsets, N_TRACK_STATES + 1, 2), np.int64)
    in_norm = np.ones(s.n_bodies, np.bool_)
    if control.norm_bodies == "wheelsets":
        in_norm[:] = s.ws_of_body >= 0
    i_out = 0
    # a call covers about chunk_time of simulated time, in whole sample periods,
    # and at most max_chunk_steps attempts (the wall-time bound of the fixed path)
    per_call = max(1, int(round(settings.chunk_time / t_sample)))
    while ctrl[C_T] < t_end * (1.0 - 1e-12):
        checkpoint(should_stop)
        k = int(ctrl[C_NEXT])
        t_stop = min(t_end, (k - 1 + per_call) * t_sample)
        status, _, i_out = run_chunk_adaptive(
            t_stop, t_sample, i_out, q, v, tr, trd, estate, s_start, model.V, s.pos0, s.mass,
            s.inertia, model.geo, s.ws_of_body, s.fixed_x, s.etype, s.ea, s.eb, s.epoint,
            s.eda, s.edb, s.eparam, s.ws_body, s.ws_table, s.ws_dr, s.ws_r0, model.a0,
            model.t_s, model.t_y0, model.t_dy, model.t_fields, model.t_part, model.t_sec,
            model.t_zc, model.t_roll, JUMP_TOLERANCE, model.law, model.ktab, model.mu,
            model.G, *model.lp, model.track, s.carbodies, settings.lift_limit, model.F,
            model.Fr, model.Cw, model.Kw, model.kfac, model.rec, model.cg, model.ok,
            outs["t"], outs["ws"], outs["wheel"], outs["patch"], outs["acc"], outs["body"],
            outs["sub"], wsum, outs["peak"], wpeak, wlast, ctrl, tolv, dq, dv, dtr, dtrd,
            outs["hmin"], outs["nstep"], outs["emax"], settings.max_chunk_steps, who, in_norm,
            pen_pred, c_pred)
        progress["i_out"] = i_out
        progress["done"] = int(ctrl[C_ACCEPTED])
        if status != kn.ST_OK:
            judge(float(ctrl[C_T]), status)
            fail(status, float(ctrl[C_T]))
        report(min(1.0, ctrl[C_T] / t_end), "time integration")
    stats = {"mode": "adaptive", "rtol": control.rtol,
             "atol_displacement": control.atol_displacement,
             "atol_velocity": control.atol_velocity, "force_rtol": control.force_rtol,
             "force_atol": control.force_atol, "dt_min": dt_min, "dt_max": dt_max,
             "accepted_steps": int(ctrl[C_ACCEPTED]), "rejected_steps": int(ctrl[C_REJECTED]),
             # of those: the force lag set the shorter step / the kernel failed
             "rejected_by_force_lag": int(ctrl[C_REJ_LAG]),
             "rejected_by_failure": int(ctrl[C_REJ_FAIL]),
             "step_calls": int(ctrl[C_CALLS]), "substeps": control.substeps,
             "error_bodies": control.norm_bodies,
             "smallest_step": float(ctrl[C_HMIN]) if np.isfinite(ctrl[C_HMIN]) else None,
             "largest_step": float(ctrl[C_HMAX]) if ctrl[C_HMAX] > 0 else None,
             "largest_accepted_error": float(ctrl[C_ERRMAX]),
             "limited_by": _limited_by(who, s)}
    return int(ctrl[C_ACCEPTED]), i_out, stats
