"""Time integration of a vehicle over a route: static start, chunked run, failure reports.

:func:`run` finds the static equilibrium on the route at the start (the
approach must be straight there), then advances the compiled step function in
chunks of simulated time, reporting progress and polling for cancellation
between chunks, and returns every recorded output sample.  A step that fails
ends the run with :class:`~simcore.errors.OffTableError` (wheelset off the
contact table's lateral range: the model's limit, not a derailment),
:class:`~simcore.errors.DerailmentError` (wheel lift beyond the flange height) or
:class:`~simcore.errors.DivergenceError` (NaN, runaway displacement), naming
the distance along the route and carrying the state at that moment.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simcore.constants import STEEL_E, STEEL_NU
from simcore.contact.tables import JUMP_TOLERANCE
from simcore.dynamics import kernels as kn
from simcore.dynamics.creep_kernels import LAW_CODES, kalker_table
from simcore.dynamics.patch_record import NPR
from simcore.dynamics.peak_record import NPK, new_peak_state, run_extremes
from simcore.dynamics.route import PlanGrid
from simcore.dynamics.step_control import StepControl, run_adaptive
from simcore.dynamics.system import System
from simcore.errors import DerailmentError, DivergenceError, ScenarioError, SimcoreError
from simcore.hooks import checkpoint


#: Rail parts held laterally by the bearers on the flexible tracks, not by the
#: running rail's deflection (:class:`TrackModel` ``bearer_parts``; the part names
#: of :data:`simcore.turnout.design.PART_NAMES`).
BEARER_PARTS = ("check", "wing", "nose")


def on_bearers(name: str, parts=BEARER_PARTS) -> bool:
    """Whether a rail part named ``name`` is one of ``parts``: the name itself, or
    with a sliced turnout's ``_<n>`` track suffix (``"check_1"``)."""
    base, sep, tail = name.rpartition("_")
    if sep and tail.isdigit():
        name = base
    return name in parts


@dataclass
class TrackModel:
    """Moving track per wheelset (GENSYS type, [Doulgerakis2013] §4.2); ``rigid`` switches it off.

    Defaults from [Doulgerakis2013] §4.2: track piece lateral 30 MN/m, 300 kN s/m;
    rail lateral 42 MN/m, 400 kN s/m; rail vertical 75 MN/m, 1600 kN s/m;
    rails and track piece massless.

    ``with_mass`` (the ``moving_mass`` track of
    :class:`simcore.analyses.turnout_pass.TrackSpec`) gives each wheel's rail a
    vertical mass: the rail's effective mass ``m_rail`` [kg] on a pad
    (``k_pad`` [N/m], ``c_pad`` [N s/m]) over a sleeper mass ``m_sleeper`` [kg]
    on the ballast (``k_ballast`` [N/m], ``c_ballast`` [N s/m]), all reduced to
    the wheel's point and moving with it (the two-layer discrete support of
    [KnotheGrassie1993] and [Zhai2009] lumped at the wheel; displacements up
    positive, from the track's unloaded position: the track's own weight is not
    in them).  ``k_rail_vert``/``c_rail_vert`` are then unused; the lateral
    rails and track piece stay as above.  The defaults and their sources are
    :class:`simcore.analyses.turnout_pass.TrackSpec`'s.

    Per-part lateral support (``bearer_parts``): the running rails (plain, stock,
    switch and closure rails) deflect laterally on ``k_rail_lat`` over the track
    piece, one deflection per side.  The rail parts named in ``bearer_parts``
    (default the check rail, the wing rails and the crossing nose) are held by the
    bearers instead: laterally they move with the track piece (the bearers and
    sleepers on the ballast, ``k_track_lat``), not with their side's running rail,
    and their lateral contact forces load the track piece directly
    (:func:`simcore.dynamics.kernels.contact_forces`).  The part is taken as rigid
    on the bearers (U: no published lateral stiffness of a check rail on its
    blocks or chairs, or of a cast crossing on its bearers, was found; a crossing
    and its check rails are fastened to the same bearers, so what matters for the
    flangeway and check gauge is that they do not move against each other).
    Vertically every part stays on its side's rail deflection.  Without this
    (``bearer_parts=()``, the model before issue 8's per-part support) a check
    rail moved with the opposite running rail's lateral deflection: under its
    flange-back force it gave way some 3 mm while the nose moved 0.5 mm, and the
    flange struck the nose tip.  A part name counts with a ``_<n>`` suffix of a
    sliced turnout's extra tracks (``check_1``).  The rigid track ignores it.
    """

    rigid: bool = False
    k_track_lat: float = 30e6
    c_track_lat: float = 300e3
    k_rail_lat: float = 42e6
    c_rail_lat: float = 400e3
    k_rail_vert: float = 75e6
    c_rail_vert: float = 1600e3
    with_mass: bool = False
    m_rail: float = 60.0
    k_pad: float = 156e6
    c_pad: float = 100e3
    m_sleeper: float = 237.0
    k_ballast: float = 360e6
    c_ballast: float = 117.6e3
    bearer_parts: tuple = BEARER_PARTS

    def array(self) -> np.ndarray:
        return np.array([self.k_track_lat, self.c_track_lat, self.k_rail_lat, self.c_rail_lat,
                         self.k_rail_vert, self.c_rail_vert, 1.0 if self.rigid else 0.0])

    def mass_array(self) -> np.ndarray:
        """The rail-mass parameters as the kernels read them (``track[8:15]`` of
        :class:`_Model`): the switch (1: rail mass on), ``m_rail, k_pad, c_pad,
        m_sleeper, k_ballast, c_ballast``."""
        on = self.with_mass and not self.rigid
        if on:
            for name in ("m_rail", "k_pad", "c_pad", "m_sleeper", "k_ballast", "c_ballast"):
                val = getattr(self, name)
                low = 0.0 if name.startswith("c_") else np.nextafter(0.0, 1.0)
                if not (np.isfinite(val) and val >= low):
                    raise ScenarioError(f"track {name} must be a finite number "
                                        f"{'>= 0' if low == 0.0 else '> 0'}, got {val!r}")
        return np.array([1.0 if on else 0.0, self.m_rail, self.k_pad, self.c_pad,
                         self.m_sleeper, self.k_ballast, self.c_ballast])

    def bearer_array(self, part_names) -> np.ndarray:
        """The per-part lateral support table as the kernels read it (``track[15:]`` of
        :class:`_Model`, :func:`simcore.dynamics.kernels._on_bearers`).

        Parameters
        ----------
        part_names : sequence over tables of (left names, right names)
            Each wheelset table's rail part names per side
            (:attr:`simcore.contact.track_tables.TrackContactTables.part_names`).

        Returns
        -------
        ndarray
            ``[NP, flags...]``: ``NP`` the most parts of a side, then per table and
            side ``NP`` flags, 1 for a part held by the bearers (:func:`on_bearers`).
            ``[0]`` on the rigid track or with no ``bearer_parts`` (no distinction).
        """
        if self.rigid or not self.bearer_parts:
            return np.zeros(1)
        n_p = max([len(n) for names in part_names for n in names] + [0])
        flags = np.zeros((len(part_names), 2, n_p))
        for ti, names in enumerate(part_names):
            for side in range(2):
                for p, name in enumerate(names[side]):
                    flags[ti, side, p] = 1.0 if on_bearers(name, self.bearer_parts) else 0.0
        if not flags.any():
            return np.zeros(1)
        return np.concatenate([[float(n_p)], flags.ravel()])

    def vertical_stiffness(self) -> float:
        """Static vertical stiffness of a wheel's rail support [N/m]: ``k_rail_vert``,
        or with the rail mass the pad and ballast in series ``1 / (1/k_pad +
        1/k_ballast)``."""
        if self.with_mass:
            return 1.0 / (1.0 / self.k_pad + 1.0 / self.k_ballast)
        return self.k_rail_vert


@dataclass
class RunSettings:
    """Numerical and contact settings of a run."""

    #: Step [s].  A flange impact at an abrupt curve entry converges to first
    #: order in the step: peak wheel load within 4 % at 0.25 ms against the
    #: 0.0625 ms solution (13 % at 0.5 ms); the quasi-static state at any step.
    dt: float = 2.5e-4
    output_every: int = 20
    creep_law: str = "polach"
    friction: float = 0.3
    law_params: tuple = (1.0, 1.0, 1.0, 0.0)
    E: float = STEEL_E
    nu: float = STEEL_NU
    patches_per_wheel: int = 3
    lift_limit: float = 0.028
    chunk_time: float = 0.1
    #: Longest compiled call [steps]: should_stop and progress are looked at
    #: between chunks, so a chunk must stay short in wall time whatever
    #: ``dt`` and ``output_every`` are (a few ms per step at most, so about a
    #: second or two per chunk).
    max_chunk_steps: int = 2000
    track: TrackModel = field(default_factory=TrackModel)
    #: Hunt-Crossley damping factor ``alpha`` [s/m] of the wheel-rail normal
    #: contact, ``N = C pen^1.5 (1 + 1.5 alpha dpen/dt)`` ([HuntCrossley1975];
    #: :func:`simcore.dynamics.kernels.hunt_crossley_force`); 0: an undamped
    #: Hertz spring (the default; bit-identical to the runs before the option).
    contact_damping: float = 0.0
    #: How the step is chosen (:mod:`simcore.dynamics.step_control`): the fixed
    #: ``dt`` (default) or the adaptive step control, whose sample instants stay
    #: those of ``output_every`` steps of ``dt``.
    step_control: StepControl = field(default_factory=StepControl)


@dataclass
class RunRecord:
    """Everything recorded at the output samples (arrays over samples first)."""

    t: np.ndarray           # (n,) time [s]
    s_ref: np.ndarray       # (n,) position of the vehicle reference [m]
    ws: np.ndarray          # (n, NW, 11) y, z, roll, yaw, spin, s, track y_t, yrL, yrR, zrL, zrR
    #: (n, NW, 2, 6): Y (on rail, outward), Q (on rail, down) [N], patches at the
    #: sample; then Y, Q [N] averaged over the sample interval's steps (anti-aliasing)
    #: and the fraction of its steps the wheel carried no load
    #: (:func:`simcore.dynamics.kernels.run_chunk`)
    wheel: np.ndarray
    patch: np.ndarray       # (n, NW, 2, K, NPR)
    acc: np.ndarray         # (n, NC, 5) carbody accelerations: lat, vert, roll, yaw, pitch
    body: np.ndarray        # (n, NB, 6) body displacements
    q_static: np.ndarray
    dt: float
    steps: int
    wheel_static: np.ndarray | None = None   # (NW, 2) vertical wheel forces at rest [N]
    #: (n,) most substeps a step of each sample interval was split into
    #: (:func:`simcore.dynamics.kernels.substeps_needed`); None: no split
    substeps: np.ndarray | None = None
    #: (n, NW, 2, NPK) each wheel's extremes over every step of each sample
    #: interval, with positions (peak hold, :mod:`simcore.dynamics.peak_record`)
    peak: np.ndarray | None = None
    #: (NW, 2, NPK) the same over the steps after the last sample
    peak_open: np.ndarray | None = None
    #: steps after the last sample [-]
    steps_open: int = 0
    #: adaptive step control only (None with the fixed step): (n,) the shortest
    #: accepted step [s] and the accepted steps [-] of each sample interval, and
    #: the controller's counts (:func:`simcore.dynamics.step_control.run_adaptive`)
    step_min: np.ndarray | None = None
    step_count: np.ndarray | None = None
    #: (n,) the largest scaled error estimate [-] of the accepted steps of each
    #: sample interval (above 1: accepted at the shortest step all the same); the
    #: quality block's ``step_size`` check judges it
    step_error: np.ndarray | None = None
    step_stats: dict | None = None

    def extremes(self) -> np.ndarray | None:
        """(NW, 2, NPK) each wheel's extremes over every step of the run
        (:func:`simcore.dynamics.peak_record.run_extremes`); None without a
        peak record."""
        if self.peak is None:
            return None
        return run_extremes(self.peak, self.peak_open, self.steps_open)


def _pack_tables(tables):
    """Stack the wheelsets' tables for the kernels (rows padded to the largest table)."""
    NT = len(tables)
    K = max(t.n_slots for t in tables)
    Ns = tables[0].s.size
    Ny = tables[0].y.size
    Nu = max(t.fields.shape[1] for t in tables)
    for t in tables:
        if t.s.size != Ns or t.y.size != Ny or not np.allclose(t.y, tables[0].y):
            raise ScenarioError("contact tables of one route must share their grids")
    t0 = tables[0]
    if NT == 1 and t0.fields.shape[3] == K and t0.part.dtype == np.int16 and all(
            a.flags.c_contiguous for a in (t0.fields, t0.part, t0.zc, t0.roll)):
        # one table (one wheel-profile pair): the stack is the table itself, a view;
        # copying its 160 MB took 0.2-0.4 s CPU of every run
        fields, part = t0.fields[None], t0.part[None]
        zc, roll = (np.asarray(a, dtype=np.float64)[None] for a in (t0.zc, t0.roll))
    else:
        fields = np.full((NT, 2, Nu, Ny, K, t0.fields.shape[-1]), np.nan, t0.fields.dtype)
        part = np.full((NT, 2, Nu, Ny, K), -1, np.int16)
        zc = np.zeros((NT, Nu, Ny))
        roll = np.zeros((NT, Nu, Ny))
        for i, t in enumerate(tables):
            n = t.fields.shape[1]
            fields[i, :, :n, :, :t.n_slots] = t.fields
            part[i, :, :n, :, :t.n_slots] = t.part
            zc[i, :n] = t.zc
            roll[i, :n] = t.roll
    t_s = np.stack([t.s for t in tables])
    sec = np.stack([t.sec for t in tables]).astype(np.int32)
    y = tables[0].y
    return (t_s, float(y[0]), float(y[1] - y[0]), fields, part, sec, zc, roll,
            kn.CANDIDATE_ROWS_PER_SLOT * K)


class _Model:
    """Arguments of the kernels bundled once."""

    def __init__(self, system: System, geo: PlanGrid, tables, settings: RunSettings,
                 V: float):
        if not (settings.contact_damping >= 0.0 and np.isfinite(settings.contact_damping)):
            raise ScenarioError("contact_damping must be a finite number >= 0 [s/m]")
        if settings.creep_law not in LAW_CODES:
            raise ScenarioError(f"unknown creep law {settings.creep_law!r}; use one of "
                                f"{sorted(LAW_CODES)}")
        self.sys = system
        self.V = float(V)
        self.geo = (geo.s0, geo.ds, geo.heading, geo.X, geo.Y, geo.kappa)
        (self.t_s, self.t_y0, self.t_dy, self.t_fields, self.t_part, self.t_sec, self.t_zc,
         self.t_roll,
         self.K2) = _pack_tables(tables)
        self.a0 = float(system.wheelsets[0].a0)
        self.law = LAW_CODES[settings.creep_law]
        self.ktab = kalker_table(settings.nu)
        self.G = settings.E / (2 * (1 + settings.nu))
        self.mu = settings.friction
        self.lp = tuple(float(x) for x in settings.law_params)
        NW = system.n_wheelsets
        NB = system.n_bodies
        self.F = np.zeros((NB, 6))
        self.Fr = np.zeros((NW, 2, 2))
        # creep damping over the wheelset's rates, on a flexible track also the
        # rails' and track piece's (kernels._add_creep_damping)
        self.Cw = np.zeros((NW, 6, 6) if settings.track.rigid else (NW, 11, 11))
        self.Kw = np.zeros((NW, 10, 10))
        self.kfac = np.ones((NW, 2))
        self.rec = np.zeros((NW, 2, self.K2, NPR))
        self.cg = np.zeros((NW, 2, self.K2, kn.NCG))
        self.ok = np.ones(NW, np.int64)
        # the step's numeric parameters: the track model's, then the contact
        # damping 1.5 alpha [s/m] (kernels.step reads track[7]), then the rail-mass
        # parameters (track[8:15], TrackModel.mass_array), then the per-part lateral
        # support (track[15:], TrackModel.bearer_array)
        self.track = np.concatenate([settings.track.array(),
                                     [1.5 * float(settings.contact_damping)],
                                     settings.track.mass_array(),
                                     settings.track.bearer_array(
                                         [getattr(t, "part_names", ((), ())) for t in tables])])
        self.lift_limit = float(settings.lift_limit)
        #: a wheel's static vertical support stiffness [N/m] (TrackModel.vertical_stiffness)
        self.k_support = settings.track.vertical_stiffness()

    def static_residual(self, q, tr, s_ref, estate):
        s = self.sys
        kn.static_forces(q, s_ref, self.V, s.pos0, s.mass, s.inertia, self.geo, s.ws_of_body,
                         s.etype, s.ea, s.eb, s.epoint, s.eda, s.edb, s.eparam, estate,
                         s.ws_body, s.ws_table, s.ws_dr, s.ws_r0, self.a0, self.t_s, self.t_y0,
                         self.t_dy, self.t_fields, self.t_part, self.t_sec, self.t_zc,
                         self.t_roll,
                         JUMP_TOLERANCE, self.law, self.ktab, self.mu, self.G, *self.lp,
                         tr, self.F, self.Fr, self.Cw, self.Kw, self.kfac, self.rec, self.cg,
                         self.ok)
        return self.F.copy(), self.Fr.copy(), bool(self.ok.min())


#: DOFs solved in the static equilibrium (per body): x, z, roll, pitch; lateral
#: and yaw stay zero on straight, symmetric track (yaw would be singular
#: without creep).  Wheelset pitch is its spin and is not a static unknown.
STATIC_DOFS = (0, 1, 2, 3, 4, 5)


def _linear_sag(system: System) -> np.ndarray:
    """(NB, 6) linear static displacement of the bodies with the wheelsets held
    (:func:`simcore.vehicle.catalogue.static_equilibrium`); zeros if unavailable."""
    from simcore.vehicle.catalogue import static_equilibrium as vehicle_static

    out = np.zeros((system.n_bodies, 6))
    try:
        eq = vehicle_static(system.vehicle)
    except Exception:  # a singular or unusual model: start from the positions
        return out
    for i, name in enumerate(system.body_names):
        out[i] = eq.displacement.get(name, np.zeros(6))
    return out


def rolling_equilibrium_shift(model: _Model, s_ref: float) -> np.ndarray:
    """(NW,) lateral shift [m] at which each wheelset rolls without creep at ``s_ref``.

    On straight track a wheelset whose wheels differ in radius (``ws_dr``, a
    wheel diameter difference) rolls freely only where its rolling radii are
    equal: ``r_L(y) + dr_L = r_R(y) + dr_R``, with ``r(y)`` the rolling
    radius of the rigid contact point of each wheel at shift ``y`` (the
    lowest-gap candidate of the contact table).  Started centred, it runs
    there in a transient whose flange impact at speed grows with the
    difference (a 4 mm in-phase difference at 200 km/h lifted a wheel off
    the rail within the first 7 m).  The shift nearest zero where the radius
    difference changes sign; where it never does within the table, the shift
    of the smallest difference (flange contact).  Wheelsets with equal
    wheels: 0 (exactly, so that nominal runs are unchanged).
    """
    sysm = model.sys
    NW = sysm.n_wheelsets
    out = np.zeros(NW)
    ny = model.t_zc.shape[2]
    ys = model.t_y0 + model.t_dy * np.arange(ny)
    cand = np.empty((model.K2, kn.NFIELD))
    cpart = np.empty(model.K2, np.int16)
    cwt = np.empty(model.K2)
    # the look-up's work arrays (kn.lookup_faded_with: the specialisation the time
    # step compiles, so that the warm-up covers this call too)
    K = model.t_fields.shape[4]
    lk_ab = np.empty((2, K, kn.NFIELD))
    lk_pab = np.empty((2, K), np.int16)
    lk_match = np.empty(K, np.int64)
    lk_used = np.empty(K, np.bool_)
    for w in range(NW):
        dr = sysm.ws_dr[w]
        if abs(dr[0] - dr[1]) < 1e-9:
            continue
        b = sysm.ws_body[w]
        ti = sysm.ws_table[w]
        sw = s_ref + sysm.pos0[b, 0]
        diff = np.full(ny, np.nan)
        for j, y in enumerate(ys):
            r = [np.nan, np.nan]
            for side in range(2):
                sg = 1.0 if side == 0 else -1.0
                zc, roll, inside = kn.lookup_faded_with(
                    model.t_s[ti], model.t_y0, model.t_dy, model.t_fields[ti], model.t_part[ti],
                    model.t_sec[ti], model.t_zc[ti], model.t_roll[ti], side, sw, float(y),
                    JUMP_TOLERANCE, cand, cpart, cwt, lk_ab, lk_pab, lk_match, lk_used)
                if not inside:
                    continue
                best = np.inf
                for k in range(model.K2):
                    if cpart[k] < 0 or cwt[k] <= 0.0 or cand[k, kn.F_LAT] > 0.5:
                        continue
                    g = cand[k, kn.F_GAP] + zc + cand[k, kn.F_LEVER] * sg * roll
                    if g < best:
                        best = g
                        r[side] = cand[k, kn.F_R] + dr[side]
            diff[j] = r[0] - r[1]
        ok = np.isfinite(diff)
        if not ok.any():
            continue
        sign = np.sign(diff)
        roots = [j for j in range(ny - 1) if ok[j] and ok[j + 1] and sign[j] != sign[j + 1]]
        if roots:
            j = min(roots, key=lambda j: abs(ys[j]))
            f = diff[j] / (diff[j] - diff[j + 1]) if diff[j] != diff[j + 1] else 0.0
            out[w] = ys[j] + f * (ys[j + 1] - ys[j])
        else:
            out[w] = ys[np.nanargmin(np.where(ok, np.abs(diff), np.nan))]
    return out


def static_equilibrium(model: _Model, s_ref: float, tol: float = 1e-6, max_iter: int = 60,
                       lateral: np.ndarray | None = None):
    """Bodies and rails at rest under gravity: Newton with a finite-difference Jacobian.

    ``lateral`` (NB,) [m] holds the bodies' lateral positions fixed (default 0).
    """
    s = model.sys
    NB = s.n_bodies
    NW = s.n_wheelsets
    q = np.zeros((NB, 6))
    if lateral is not None:
        q[:, 1] = lateral
    # track states: y_t, yrL, yrR, zrL, zrR and, with the rail mass, the
    # sleepers' zsL, zsR [m] (up)
    tr = np.zeros((NW, 7))
    estate = s.new_element_state()
    free = []
    for i in range(NB):
        for d in (0, 2, 3, 4):
            if d == 0 and s.fixed_x[i]:
                continue
            if d == 4 and s.ws_of_body[i] >= 0:
                continue
            free.append((i, d))
    track = model.track
    rigid = track[6] > 0.5
    massive = not rigid and track[8] > 0.5
    # a wheel's static support stiffness [N/m]: the rail spring, or with the rail
    # mass its pad and ballast in series (the masses carry no static load)
    k_vert = model.k_support
    weight = float(np.sum(s.mass)) * kn.GRAVITY

    def residual(x):
        qq = q.copy()
        for k, (i, d) in enumerate(free):
            qq[i, d] = x[k]
        tt = tr.copy()
        if not rigid:
            tt[:, 3:5] = x[len(free):].reshape(NW, 2)
        F, Fr, ok = model.static_residual(qq, tt, s_ref, estate)
        if not ok:
            raise DivergenceError("static equilibrium: a wheelset is outside the contact table "
                                  f"at s = {s_ref:.2f} m")
        r = [F[i, d] for (i, d) in free]
        if not rigid:
            kz = k_vert * model.kfac
            r.extend((Fr[:, :, 1] - kz * tt[:, 3:5]).ravel())
        return np.array(r)

    n = len(free) + (0 if rigid else 2 * NW)
    x = np.zeros(n)
    # start with the wheelsets just pressed into the rails at the table's rigid
    # height, and every other body lowered by the same amount
    z0 = []
    for w in range(NW):
        b = s.ws_body[w]
        k = np.searchsorted(model.t_s[s.ws_table[w]], s_ref + s.pos0[b, 0])
        k = min(max(k, 0), model.t_s.shape[1] - 1)
        j = model.t_zc.shape[2] // 2
        ti = s.ws_table[w]
        z0.append(model.t_zc[ti, model.t_sec[ti, k], j] - s.pos0[b, 2] - 2e-5)
    # the other bodies start from the vehicle's linear static sag (soft air
    # springs sag decimetres from the undeflected positions: beyond what the
    # damped Newton steps below would cover)
    sag = _linear_sag(s)
    for k, (i, d) in enumerate(free):
        w = s.ws_of_body[i]
        if d == 2:
            x[k] = z0[w] if w >= 0 else float(np.mean(z0))
        if w < 0:
            x[k] += sag[i, d]
    scale = np.array([1e-6 if d in (0, 1, 2) else 1e-7 for (_, d) in free] + [1e-7] * (n - len(free)))
    r = residual(x)
    for it in range(max_iter):
        if np.max(np.abs(r)) < tol * weight:
            break
        Jm = np.empty((n, n))
        for k in range(n):
            xp = x.copy()
            xp[k] += scale[k]
            Jm[:, k] = (residual(xp) - r) / scale[k]
        dx = np.linalg.lstsq(Jm, -r, rcond=1e-12)[0]
        # damped step: never move a body by more than 5 mm per iteration
        lim = 5e-3
        big = np.max(np.abs(dx))
        if big > lim:
            dx *= lim / big
        x_new = x + dx
        r_new = residual(x_new)
        if np.max(np.abs(r_new)) > np.max(np.abs(r)) and big <= lim:
            dx *= 0.5
            x_new = x + dx
            r_new = residual(x_new)
        x, r = x_new, r_new
    else:
        raise DivergenceError(f"static equilibrium not found at s = {s_ref:.2f} m (residual "
                              f"{np.max(np.abs(r)):.3g} N)")
    for k, (i, d) in enumerate(free):
        q[i, d] = x[k]
    if not rigid:
        tr[:, 3:5] = x[len(free):].reshape(NW, 2)
    if massive:
        # the sleeper carries the pad force on the ballast: z_s = F / k_b, with
        # z_r = F (1/k_p + 1/k_b) (the support factor scales both layers)
        tr[:, 5:7] = tr[:, 3:5] * k_vert / track[13]
    return q, tr, float(np.max(np.abs(r)))


def run(system: System, geo: PlanGrid, tables, V: float, s_start: float, s_end: float,
        settings: RunSettings, on_progress=None, should_stop=None,
        initial_lateral: float = 0.0, initial_lift: float = 0.0) -> RunRecord:
    """Run the vehicle from ``s_start`` until its last wheelset passes ``s_end``.

    ``s_start`` and ``s_end`` are positions of the vehicle reference (x = 0 of
    the vehicle frame) [m]; ``V`` [m/s] > 0.  ``initial_lateral`` [m] shifts
    the wheelsets sideways at the start (a disturbance for stability studies);
    ``initial_lift`` [m] raises them off the rails, so that they drop (the
    contact damping test).
    A :class:`~simcore.errors.SimcoreError` raised during the integration
    (derailment, divergence, cancellation) carries ``record``: the
    :class:`RunRecord` of the samples written before it.
    """
    if not V > 0:
        raise ScenarioError("speed must be positive")
    model = _Model(system, geo, tables, settings, V)
    s = system
    # wheels of unequal radii start where they roll freely, bodies on their mean
    y_eq = rolling_equilibrium_shift(model, s_start)
    lateral = None
    if np.any(y_eq != 0.0):
        lateral = np.full(s.n_bodies, float(np.mean(y_eq)))
        lateral[s.ws_body] = y_eq
    q, tr, _ = static_equilibrium(model, s_start, lateral=lateral)
    q_static = q.copy()
    _, Fr_static, _ = model.static_residual(q, tr, s_start, s.new_element_state())
    wheel_static = -Fr_static[:, :, 1].copy()
    q[s.ws_body, 1] += initial_lateral
    q[s.ws_body, 2] += initial_lift
    v = np.zeros_like(q)
    trd = np.zeros_like(tr)
    estate = s.new_element_state()
    kn.init_element_states(q, s_start, model.V, s.pos0, model.geo, s.etype, s.ea, s.eb,
                           s.epoint, s.eda, s.edb, s.eparam, estate)
    x_min = float(np.min(s.pos0[s.ws_body, 0]))
    T = (s_end - x_min - s_start) / V
    if T <= 0:
        raise ScenarioError("the run has no length: s_end must lie beyond s_start")
    dt = settings.dt
    n_total = int(np.ceil(T / dt))
    n_out = n_total // settings.output_every + 2
    NW, NB, NC = s.n_wheelsets, s.n_bodies, s.carbodies.size
    K = settings.patches_per_wheel
    out_t = np.zeros(n_out)
    out_ws = np.zeros((n_out, NW, 11))
    out_wheel = np.zeros((n_out, NW, 2, 6))
    wsum = np.zeros((NW, 2, 4))
    out_patch = np.zeros((n_out, NW, 2, K, NPR))
    out_acc = np.zeros((n_out, NC, 5))
    out_body = np.zeros((n_out, NB, 6))
    out_sub = np.ones(n_out, np.int64)
    out_peak = np.zeros((n_out, NW, 2, NPK))
    wpeak = new_peak_state(NW)
    wlast = np.full((NW, 2, 2), np.nan)
    done = 0
    i_out = 0
    report = on_progress or (lambda f, st: None)
    adaptive = settings.step_control.mode == "adaptive"
    out_hmin = np.full(n_out + 1, np.inf)
    out_nstep = np.zeros(n_out + 1, np.int64)
    out_emax = np.zeros(n_out + 1)
    stats = {"mode": "adaptive"} if adaptive else None
    progress = {"i_out": 0, "done": 0}

    def record() -> RunRecord:
        sl = slice(0, i_out)
        # the adaptive step also records each interval's shortest step, step count and
        # largest accepted error
        steps = dict(step_min=out_hmin[sl].copy(), step_count=out_nstep[sl].copy(),
                     step_error=out_emax[sl].copy(), step_stats=stats) if adaptive else {}
        steps_open = int(out_nstep[i_out]) if adaptive else done - i_out * settings.output_every
        return RunRecord(out_t[sl], s_start + V * out_t[sl], out_ws[sl], out_wheel[sl],
                         out_patch[sl], out_acc[sl], out_body[sl], q_static, dt, done,
                         wheel_static, out_sub[sl], out_peak[sl], wpeak.copy(), steps_open,
                         **steps)

    if adaptive:
        outs = {"t": out_t, "ws": out_ws, "wheel": out_wheel, "patch": out_patch,
                "acc": out_acc, "body": out_body, "sub": out_sub, "peak": out_peak,
                "hmin": out_hmin, "nstep": out_nstep, "emax": out_emax}

        def judge(t, status):
            nonlocal i_out, done
            i_out, done = progress["i_out"], progress["done"]
            if status == kn.ST_OFF_TABLE:
                _judge_derailment(record(), settings.lift_limit, s_start + V * t, model.a0,
                                  int(np.argmin(model.ok)))

        def fail(status, t):
            _fail(status, system, q, v, tr, s_start + V * t, t, model)

        try:
            done, i_out, stats = run_adaptive(model, settings.step_control, settings, q, v,
                                              tr, trd, estate, s_start, n_total, outs, wsum,
                                              wpeak, wlast, report, should_stop, fail, judge,
                                              progress)
        except SimcoreError as exc:
            i_out, done = progress["i_out"], progress["done"]
            exc.record = record()
            raise
        return record()

    try:
        while done < n_total:
            checkpoint(should_stop)
            n, rec_every = chunk_plan(done, n_total, settings.output_every,
                                      int(settings.chunk_time / dt), settings.max_chunk_steps)
            status, steps, i_out = kn.run_chunk(
                n, rec_every, i_out, q, v, tr, trd, estate, done * dt, s_start, dt,
                model.V, s.pos0, s.mass, s.inertia, model.geo, s.ws_of_body, s.fixed_x,
                s.etype, s.ea, s.eb, s.epoint, s.eda, s.edb, s.eparam, s.ws_body, s.ws_table,
                s.ws_dr, s.ws_r0, model.a0, model.t_s, model.t_y0, model.t_dy, model.t_fields,
                model.t_part, model.t_sec, model.t_zc, model.t_roll, JUMP_TOLERANCE, model.law,
                model.ktab, model.mu, model.G, *model.lp, model.track, s.carbodies,
                settings.lift_limit, model.F, model.Fr, model.Cw, model.Kw, model.kfac,
                model.rec, model.cg, model.ok,
                out_t, out_ws, out_wheel, out_patch, out_acc, out_body, out_sub, wsum,
                out_peak, wpeak, wlast)
            done += steps
            if status != kn.ST_OK:
                if status == kn.ST_OFF_TABLE:
                    _judge_derailment(record(), settings.lift_limit, s_start + V * done * dt,
                                      model.a0, int(np.argmin(model.ok)))
                _fail(status, system, q, v, tr, s_start + V * done * dt, done * dt, model)
            report(done / n_total, "time integration")
    except SimcoreError as exc:
        # a failed or cancelled run keeps what it recorded, for partial results
        exc.record = record()
        raise
    return record()


def chunk_plan(done: int, n_total: int, every: int, chunk_steps: int,
               max_steps: int) -> tuple[int, int]:
    """Steps of the next compiled call and the recording period to pass it.

    The kernel records after each ``rec_every``-th step of a call, counted
    from the call's start, so a call that starts on a sample boundary with
    ``rec_every = every`` records on the run's sampling grid.  A call is at
    most ``max_steps`` long; when the sampling period itself is longer, one
    sample interval is split into calls that record nothing
    (``rec_every = n + 1``) and a last one that records at its end
    (``rec_every = n``).

    Parameters
    ----------
    done, n_total : int
        Steps done so far and in the whole run.
    every : int
        Output sampling period [steps].
    chunk_steps : int
        Wanted call length [steps] (``chunk_time / dt``).
    max_steps : int
        Longest call [steps].
    """
    left = n_total - done
    if every <= max_steps:
        whole = max(every, min(chunk_steps, max_steps) // every * every)
        return min(whole, left), every
    to_sample = every - done % every
    n = min(max_steps, to_sample, left)
    return n, (n if n == to_sample else n + 1)


def _judge_derailment(rec: RunRecord, lift_limit: float, s_ref: float, a0: float,
                      wheelset: int) -> None:
    """DerailmentError naming the EN 14363 criterion when the record of the
    wheelset that left the contact table exceeds one up to the stop
    (:func:`simcore.dynamics.derailment.judge`); else nothing (the stop is then
    reported as what it is: the model's lateral range)."""
    from simcore.dynamics.derailment import judge

    verdict = judge(rec, lift_limit, a0=a0, wheelsets=(wheelset,))
    if verdict is not None:
        raise DerailmentError(f"derailment indicated at s = {verdict.s:.2f} m: {verdict.text()}",
                              verdict.s, {"criterion": verdict.criterion,
                                          "wheel": verdict.wheel, "value": verdict.value,
                                          "limit": verdict.limit, "s": s_ref})


def _fail(status, system, q, v, tr, s_ref, t, model):
    ws = system.ws_body
    state = {"t": t, "s": s_ref,
             "wheelset_lateral_m": [float(q[b, 1]) for b in ws],
             "wheelset_vertical_m": [float(q[b, 2]) for b in ws],
             "wheelset_yaw_rad": [float(q[b, 5]) for b in ws],
             "track_lateral_m": tr[:, 0].tolist()}
    if status == kn.ST_OFF_TABLE:
        # leaving the tables' lateral range is the model's limit, not a derailment
        from simcore.errors import OffTableError

        w = int(np.argmin(model.ok))
        s_w = s_ref + system.pos0[ws[w], 0] + q[ws[w], 0]
        half = -float(model.t_y0)
        raise OffTableError(float(q[ws[w], 1]), half, s_w, wheelset=w + 1, state=state)
    if status == kn.ST_LIFT:
        raise DerailmentError(f"derailment indicated at s = {s_ref:.2f} m: EN 14363 criterion "
                              "wheel lift: a wheel lifted off its rail by more than the flange "
                              f"height ({model.lift_limit * 1e3:.1f} mm)", s_ref, state)
    what = "NaN in the state" if status == kn.ST_NAN else "runaway displacement"
    raise DivergenceError(f"integration diverged at s = {s_ref:.2f} m (t = {t:.3f} s): {what}",
                          s_ref, state)
