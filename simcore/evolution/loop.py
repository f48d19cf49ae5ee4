"""The wear-evolution loop: passes -> wear distributions -> scaled step -> profile update.

One step ([Jendel2002]; the loop reviewed in [Bosso2022]):

1. every traffic item runs one pass with the current wheel and rail profiles
   (:func:`simcore.evolution.passes.run_pass`, or an injected ``runner``);
2. per day of traffic, the rails see the whole mix: rail height-loss rate
   ``R = sum_i n_i d_i`` (``n_i`` passes per day, ``d_i`` one pass's rail map);
   a wheel of item ``i`` sees only its own vehicle's passes,
   ``n_i / fleet_size_i`` a day, and only its wear *in the turnout*: the
   wheels' mileage outside the turnout is not counted (the wheel results are
   the turnout's share of the wheel wear, not the wheel's life);
3. the step length in days is the largest for which no rail cell loses more
   than ``step.rail_max_depth_mm`` and no wheel more than
   ``step.wheel_max_depth_mm`` (circumference-average radius reduction), cut
   at the horizon and at the next scheduled event; the step holds the rate of its
   start (explicit Euler) or, with ``step.integration: heun``, the mean of that rate and
   the rate of passes run at the end of the Euler step (trapezoidal, second order where
   the rate is smooth in the state; twice the passes);
4. rail maps accumulate the step's smoothed height loss (across the profile, and
   along the route when ``step.rail_smoothing_along_m`` is set:
   :func:`~simcore.evolution.profile_update.smooth_along_route`); wheel profiles move
   along their normals (:func:`~simcore.evolution.profile_update.remove_normal`);
5. measures (Sd, Sh, qR; rail vertical/lateral wear), limit crossings (a rail
   measure's found on the rail map within the step, which is linear in time there,
   :meth:`Evolution._rail_crossing_fraction`; a wheel measure's interpolated linearly
   in tonnage between the two steps), events.

Wheel step size: 0.1 mm of radius per step, as for the rails.  The wheel
limits (Sd, qR) move by millimetres over a wheel's life, so 0.1 mm keeps
tens of steps to a limit; it is also the order of the wear-depth step of the
published wheel-wear loops ([Jendel2002], [EnblomBerg2005]; U: value not
verified in the papers' text).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import time
from dataclasses import dataclass, field

import numpy as np

from simcore.analyses.base import checkpoint
from simcore.errors import SimcoreError
from simcore.evolution.limits import WHEEL_MEASURES, rail_measures, rail_normal_max, wheel_measures
from simcore.evolution.passes import RailWear
from simcore.evolution.plain import mean_outcome
from simcore.evolution.profile_update import (
    ProfileUpdateError,
    remove_normal,
    resample,
    smooth_along_route,
    smooth_depth,
    swept_area,
)

SIDES = ("left", "right")
DAYS_PER_YEAR = 365.25


class EvolutionFailed(SimcoreError):
    """A profile became invalid; ``step`` and ``part`` name where, ``history`` holds
    the steps computed before."""

    def __init__(self, message: str, step: int, part: str, history):
        super().__init__(message)
        self.step = step
        self.part = part
        self.history = history



def _patch_force_info(check: dict | None) -> dict | None:
    """The pass's ``patch_force`` check (:func:`simcore.indices.quality.patch_force`) as the
    step record keeps it: largest ``N / Q0`` [-], its limit, the wheel-samples and distance
    [m] over it, where the largest was."""
    if check is None:
        return None
    return {"value": check["value"], "limit": check["limit"], "count": check["count"],
            "over_distance_m_total": check["over_distance_m_total"],
            "largest_patch_force_N": check["largest_patch_force_N"],
            "where": check["where"]}

def wheel_label(item: int, w: int, sd: int) -> str:
    return f"t{item}.ws{w + 1}.{SIDES[sd]}"


@dataclass
class History:
    """Everything the loop records (the kind turns it into a result)."""

    steps: list[dict] = field(default_factory=list)
    wheel_profiles: dict[str, list] = field(default_factory=dict)      # label -> [Profile]
    rail_rows: dict[str, list] = field(default_factory=dict)           # "left.switch" -> rows
    rail_profiles: dict[str, list] = field(default_factory=dict)       # (step, s, design, worn)
    crossings: list[dict] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    conservation: dict = field(default_factory=dict)
    pass_info: list[dict] = field(default_factory=list)
    status: str = "completed"
    stop_reason: str = ""
    failure: dict | None = None


class Evolution:
    """State and loop of one wear evolution.

    Parameters
    ----------
    case : WearEvolutionCase
    runner : callable(item, profiles, worn) -> PassOutcome, optional
        Default: a full turnout pass (:func:`~simcore.evolution.passes.run_pass`).
    worn : WornRoute, optional
        Default built from the case's turnout.
    masses : list of float [kg], optional
        Vehicle mass per item (default from the vehicle models).
    initial_wheels : list of [[Profile, Profile], ...] per item, optional
    worns : list of WornRoute, optional
        The worn route of every item (over one shared rail map); default: ``worn``
        for every item when it is given, else one per (route, direction) of the mix.

    Rail wear is kept in the physical frame of :class:`~simcore.evolution.passes.WornRoute`
    (base ``s``, facing sides), so the items of a mix over several routes and
    directions wear the same rails.
    """

    def __init__(self, case, *, runner=None, worn=None, masses=None, initial_wheels=None,
                 positions=None, on_progress=None, should_stop=None, worns=None):
        self.case = case
        self.on_progress = on_progress or (lambda f, s: None)
        self.should_stop = should_stop
        self.ppd = case.daily_passes()
        self.fleet = [t.fleet_size for t in case.traffic]
        self.memo = None
        self.item_worn = list(worns) if worns is not None else None
        if worns is not None and worn is None:
            worn = worns[0]
        if worn is None or masses is None or initial_wheels is None or runner is None:
            self._build_default(worn, masses, initial_wheels, runner)
        else:
            self.worn, self.masses, self.wheels, self.runner = worn, masses, initial_wheels, runner
        if self.item_worn is None:
            self.item_worn = [self.worn] * len(self.ppd)
        #: the distinct worn routes and the table positions of each (route coordinates)
        self.worns = list({id(w): w for w in self.item_worn}.values())
        self.route_positions = {id(w): (np.asarray(positions, float) if positions is not None
                                        else w.table_positions()) for w in self.worns}
        self.positions = self.route_positions[id(self.worn)]
        self.design_wheels = [[list(p) for p in ws] for ws in self.wheels]
        #: the wheel profiles the passes (and their contact tables) use
        self.table_wheels = [[list(p) for p in ws] for ws in self.wheels]
        self.table_updates = {"wheels": 0, "rail_bins": 0}
        self.days = 0.0
        self.passes = [0.0] * len(self.ppd)
        self.history = History()
        self.seconds = {"passes": 0.0, "tables": 0.0, "profile_updates": 0.0, "measures": 0.0}
        self._crossed: set = set()
        #: steps halved by the rate-change control (step.rate_change_tolerance_mm)
        self.rate_halvings = 0
        #: steps where halving did not shrink the rate-change error (rate not smooth)
        self.rate_not_smooth = 0
        #: passes run for the trapezoidal step's predictor (step.integration: heun)
        self.heun_passes = 0
        #: passes run for the lateral wander (case.wander), all items and steps
        self.wander_passes = 0
        self._event_done: dict[int, float] = {}

    # ------------------------------------------------------------------ setup
    def _build_default(self, worn, masses, wheels, runner):
        from simcore.analyses.turnout_pass import RouteAdapter, wheel_choices
        from simcore.evolution.passes import TableMemo, WornRoute, run_pass
        from simcore.wear.pass_wear import PassWearOptions

        case = self.case
        n = len(case.traffic)
        self.pass_cases = [case.pass_case(i) for i in range(n)]
        if worn is None:
            # one worn route per (route, direction) of the mix, over one physical rail map
            pair = [(case.item_turnout(i).route, case.item_turnout(i).direction)
                    for i in range(n)]
            geos = {}
            for i, pr in enumerate(pair):
                if pr not in geos:
                    geos[pr] = case.item_turnout(i).build()
            split = len({r for r, _ in geos}) > 1
            y = PassWearOptions().rail_grid()
            length = max(g.length for g in geos.values())
            rail = RailWear.empty(length, case.numerics.rail_ds_bin, y)
            shared: dict = {"applied": None}
            wb = self._longest_wheelbase()
            by_pair = {}
            for pr, g in geos.items():
                items = [i for i in range(n) if pair[i] == pr]
                a = min(0.0 if self.pass_cases[i].run_from is None
                        else self.pass_cases[i].run_from for i in items)
                b = max(g.length if self.pass_cases[i].run_to is None
                        else self.pass_cases[i].run_to for i in items)
                by_pair[pr] = WornRoute(RouteAdapter(g, case.numerics.section_spacing), rail,
                                        window=(a - wb - 1.0, b + 1.0), shared=shared,
                                        split_rail=split)
            self.item_worn = [by_pair[pr] for pr in pair]
            worn = self.item_worn[0]
        if masses is None:
            masses = [pc.vehicle.build().total_mass for pc in self.pass_cases]
        if wheels is None:
            wheels = []
            for i, pc in enumerate(self.pass_cases):
                vehicle = pc.vehicle.build()
                w_route = self.item_worn[i].route if self.item_worn is not None else worn.route
                ch, _ = wheel_choices(vehicle, pc, w_route)
                wheels.append([[resample(c.profile_left), resample(c.profile_right)]
                               for c in ch])
        if runner is None:
            num = case.numerics
            self.memo = TableMemo(num.table_half_width, num.table_points)
            opts = PassWearOptions(rail_ds_bin=min(0.1, case.numerics.rail_ds_bin))
            if case.wear_law == "usfd":
                # the USFD function per FASTSIM cell (simcore.wear.usfd_local), on both
                # bodies (on the rail it is U: the law was fitted to wheel steel)
                from simcore.wear.usfd_local import USFDLocalMap

                law = USFDLocalMap(case.usfd_convention)
                opts = dataclasses.replace(opts, wheel_wear_map=law, rail_wear_map=law)

            def runner(i, profiles, worn_route, lateral=0.0):
                return run_pass(self.pass_cases[i], profiles, worn_route, self.memo,
                                should_stop=self.should_stop, wear_options=opts,
                                initial_lateral=lateral)
        self.worn, self.masses, self.wheels, self.runner = worn, masses, wheels, runner

    def _longest_wheelbase(self) -> float:
        """Distance from the first to the last wheelset of the longest vehicle [m]."""
        from simcore.analyses.turnout_pass import wheel_choices
        from simcore.dynamics.system import assemble

        route = self.case.turnout.build()
        out = 0.0
        for pc in self.pass_cases:
            vehicle = pc.vehicle.build()
            ch, _ = wheel_choices(vehicle, pc, route)
            system = assemble(vehicle, ch)
            x = np.array([system.pos0[b, 0] for b in system.ws_body])
            out = max(out, float(x.max() - x.min()))
        return out

    # --------------------------------------------------------------- counters
    @property
    def total_passes(self) -> float:
        return float(sum(self.passes))

    @property
    def mgt(self) -> float:
        return float(sum(p * m for p, m in zip(self.passes, self.masses))) / 1e9

    def mgt_per_day(self) -> float:
        return float(sum(n * m for n, m in zip(self.ppd, self.masses))) / 1e9

    def horizon_days(self) -> float:
        h = self.case.horizon
        if h.passes is not None:
            return h.passes / sum(self.ppd)
        if h.mgt is not None:
            return h.mgt / self.mgt_per_day()
        return h.years * DAYS_PER_YEAR

    def date_at(self, days: float) -> str:
        return (self.case.start_date + _dt.timedelta(days=float(days))).isoformat()

    # --------------------------------------------------------------- measures
    def _rail_measures(self) -> dict:
        """Rail measures of the current rail map, keyed ``"left.switch"`` etc."""
        acc: dict = {}
        for w in self.worns:
            rail_measures(w, self.route_positions[id(w)], out=acc)
        return {f"{SIDES[sd]}.{name}": v for (sd, name), v in acc.items()}

    #: bisection iterations of a rail limit crossing within a step (2**-30 of the step)
    CROSSING_ITERATIONS = 30

    def _rail_crossing_fraction(self, before, part: str, what: str, limit: float,
                                start_increment: dict | None = None) -> float:
        """Fraction ``f`` of the step at which the rail measure ``what`` of ``part``
        reaches ``limit`` [mm].

        Within a step the rail map is ``before + f (after - before)`` (the update is
        linear in time), so the crossing is found on that state, by bisection on ``f``,
        rather than by a straight line between the step's end values: the measure is a
        maximum over sections and points, and when the largest wear moves to another
        section within the step (the wear moving along the rail as the contact follows
        the worn surface) the straight line puts the crossing too early.  The measure is
        non-decreasing in ``f`` (the height-loss increment is non-negative).

        ``start_increment`` (the trapezoidal step, ``step.integration: heun``): the step's
        increment at its start rate, ``dt R0`` per rail key; the map within the step is
        then the trapezoidal path ``before + f dt R0 + f^2 (after - before - dt R0)``, the
        integral of a rate going linearly from ``R0`` to ``R1`` (``after - before =
        dt (R0 + R1) / 2``), non-decreasing in ``f`` as both rates are non-negative."""
        after = self.worn.rail.depth
        keys = set(after) | set(before.depth)
        inc0 = start_increment or {}

        def path(k, f):
            b = before.depth.get(k, 0.0)
            if k not in inc0:
                return b + f * (after[k] - b)
            return b + f * inc0[k] + f * f * (after[k] - b - inc0[k])

        def at(f):
            self.worn.rail.depth = {k: path(k, f) if k in after else before.depth[k]
                                    for k in keys}
            try:
                return self._rail_measures().get(part, {}).get(what, 0.0)
            finally:
                self.worn.rail.depth = after

        lo, hi = 0.0, 1.0
        for _ in range(self.CROSSING_ITERATIONS):
            mid = 0.5 * (lo + hi)
            if at(mid) > limit:
                hi = mid
            else:
                lo = mid
        return hi

    def measure(self) -> dict:
        t0 = time.perf_counter()
        wheels = {}
        for i, ws in enumerate(self.wheels):
            for w, pair in enumerate(ws):
                for sd in (0, 1):
                    wheels[wheel_label(i, w, sd)] = wheel_measures(pair[sd])
        rails = self._rail_measures()
        self.seconds["measures"] += time.perf_counter() - t0
        return {"wheels": wheels, "rails": rails}

    def _record(self, step: int, dt: float, m: dict, extra: dict):
        rec = {"step": step, "days": self.days, "date": self.date_at(self.days),
               "passes": self.total_passes, "passes_per_item": list(self.passes),
               "mgt": self.mgt, "dt_days": dt, **extra, "wheels": m["wheels"],
               "rails": m["rails"]}
        self.history.steps.append(rec)
        for i, ws in enumerate(self.wheels):
            for w, pair in enumerate(ws):
                for sd in (0, 1):
                    self.history.wheel_profiles.setdefault(wheel_label(i, w, sd), []).append(
                        pair[sd])
        for (sd, name), arr in self.worn.rail.depth.items():
            k = int(np.argmax(arr.max(axis=1)))
            s = 0.5 * (self.worn.rail.s_edges[k] + self.worn.rail.s_edges[k + 1])
            label = f"{SIDES[sd]}.{name}"
            self.history.rail_rows.setdefault(label, []).append(
                (step, float(s), arr[k].copy()))
            # the worn rail profile (own frame) at that bin, for the profile files
            design = self._design_part(sd, name, s)
            if design is not None:
                try:
                    worn = remove_normal(design, self.worn.rail.y, arr[k], window=0.0,
                                         part=f"rail {label}")
                except ProfileUpdateError as exc:
                    self.history.status = "failed"
                    self.history.failure = {"step": step, "part": f"rail {label}",
                                            "message": str(exc)}
                    raise EvolutionFailed(f"step {step}, rail {label}: {exc}", step,
                                          f"rail {label}", self.history) from None
                self.history.rail_profiles.setdefault(label, []).append(
                    (step, float(s), design, worn))

    def _design_part(self, sd: int, name: str, s: float):
        """The upright design profile of the physical part (facing side ``sd``, ``name``)
        at the tabulated section nearest to physical ``s`` that has it, on any route of
        the mix (None when no section has it)."""
        for w in self.worns:
            pos = self.route_positions[id(w)]
            order = np.argsort(np.abs(pos - float(w.phys_s(s))))
            for i in order[:6]:
                sr = float(pos[i])
                tr = w.base_section(sr)
                for vsd in (0, 1):
                    for p in (tr.left, tr.right)[vsd].parts:
                        if p.profile is not None and w.phys_key(vsd, p.name, sr) == (sd, name):
                            return p.profile
        return None

    def _run_passes(self) -> list:
        """One pass of every traffic item with the profiles the tables hold."""
        t0 = time.perf_counter()
        t_tab0 = self.memo.stats["seconds"] if self.memo else 0.0
        outs = [self._item_pass(i) for i in range(len(self.ppd))]
        t_tab = (self.memo.stats["seconds"] if self.memo else 0.0) - t_tab0
        self.seconds["tables"] += t_tab
        self.seconds["passes"] += time.perf_counter() - t0 - t_tab
        return outs

    def _item_pass(self, i: int):
        """Item ``i``'s pass: one, or with a lateral wander (``case.wander``) the weighted
        mean (:func:`~simcore.evolution.plain.mean_outcome`) of its passes at the wander's
        initial lateral offsets (the runner then takes ``lateral=`` [m])."""
        wander = self.case.wander
        if wander is None:
            return self.runner(i, self.table_wheels[i], self.item_worn[i])
        offsets, weights = wander.nodes()
        outs = [self.runner(i, self.table_wheels[i], self.item_worn[i], lateral=y)
                for y in offsets]
        self.wander_passes += len(outs)
        return mean_outcome(outs, weights)

    def _rates(self, outs, smooth: float, along_bins: int):
        """Wear rates per day of the passes ``outs``: the rail height-loss map
        (smoothed across the profile, and along the route when set), its largest
        normal depth [m/day], the wheels' radius-reduction rates and their largest."""
        rate = RailWear(self.worn.rail.s_edges, self.worn.rail.y)
        for i, o in enumerate(outs):
            rd = np.apply_along_axis(lambda r, y=o.rail_y: smooth_depth(y, r, smooth), -1,
                                     o.rail_depth) if smooth > 0 else o.rail_depth
            rate.add_pass(rd, o.rail_s_edges, o.part_names, self.ppd[i],
                          frame=self.item_worn[i])
        if along_bins > 1:
            support = self._rail_support()
            for key in list(rate.depth):
                rate.depth[key] = smooth_along_route(rate.depth[key], along_bins,
                                                     support.get(key))
        r_max = max(rail_normal_max(w, rate, self.route_positions[id(w)]) for w in self.worns)
        w_rates = []
        for i, o in enumerate(outs):
            per_day = self.ppd[i] / self.fleet[i]
            w_rates.append(np.array([[smooth_depth(o.wheel_S, o.wheel_depth[w, sd], smooth)
                                      for sd in (0, 1)] for w in range(o.wheel_depth.shape[0])])
                           * per_day)
        w_max = max((float(r.max()) for r in w_rates), default=0.0)
        return rate, r_max, w_rates, w_max

    #: most halvings of one step by the rate-change control
    MAX_RATE_HALVINGS = 5
    #: a halving that leaves the rate-change error above this fraction of the previous
    #: one shows a rate that is not smooth in the state (the step is then not shortened)
    NOT_SMOOTH_RATIO = 0.75

    def _control_rate_change(self, outs, rate, w_rates, dt, step, smooth, along_bins, tol):
        """Shorten ``dt`` until the wear rate at the end of the step is close to the rate
        the step used: the embedded error estimate of the explicit (Euler) step against
        the trapezoidal (Heun) one, ``err = dt / 2 * max |R(end) - R(start)|`` (normal
        depth for the rails, radius for the wheels) [m], must stay under ``tol`` [m];
        otherwise the step is halved (at most :attr:`MAX_RATE_HALVINGS` times; standard
        step control of explicit integrators, e.g. Hairer, Norsett, Wanner, *Solving
        Ordinary Differential Equations I*, section II.4).  The trial runs the passes at
        the end state; the state is then restored and the caller applies the accepted
        step itself, the same update, so the accepted trial's passes are returned to
        serve as the next step's (no extra passes when no step is halved).

        When a halving does not bring the error estimate down to
        :attr:`NOT_SMOOTH_RATIO` of the previous one (it falls to a quarter where the rate
        is smooth in the state, to a half at best where it jumps), the rate is not smooth
        at the scale of the step: shorter steps do not help, the step is taken at its
        first length (with that trial's passes) and counted in :attr:`rate_not_smooth`;
        so is a step whose :attr:`MAX_RATE_HALVINGS` halvings all miss the tolerance
        (before, the shortest step was taken, and such steps stalled the evolution)
        (issue 13: on the 34-40 m stretch of the seed-001 turnout the wear rate of one
        deterministic pass changes by a factor of up to three after 0.003 to 0.03 mm of
        wear, and the control halved every step the most times allowed).

        Returns (dt, the passes at the accepted end state, halvings), ``halvings`` the
        trials beyond the first."""
        halvings = 0
        first = None
        err_prev = None
        while True:
            trial, rate2, w_rates2 = self._trial_passes(outs, rate, w_rates, dt, step, smooth,
                                                        along_bins)
            diff = RailWear(rate.s_edges, rate.y)
            for key in set(rate.depth) | set(rate2.depth):
                a = rate.depth.get(key)
                b = rate2.depth.get(key)
                a = np.zeros_like(b) if a is None else a
                b = np.zeros_like(a) if b is None else b
                diff.depth[key] = np.abs(b - a)
            d_rail = max(rail_normal_max(w, diff, self.route_positions[id(w)])
                         for w in self.worns)
            d_wheel = max((float(np.max(np.abs(b - a))) for a, b in zip(w_rates, w_rates2)),
                          default=0.0)
            err = 0.5 * dt * max(d_rail, d_wheel)
            if err <= tol:
                return dt, trial, halvings
            if first is None:
                first = (dt, trial)
            elif err > self.NOT_SMOOTH_RATIO * err_prev:
                self.rate_not_smooth += 1
                return first[0], first[1], halvings
            if halvings >= self.MAX_RATE_HALVINGS:
                # even the shortest step misses the tolerance: not smooth either
                self.rate_not_smooth += 1
                return first[0], first[1], halvings
            err_prev = err
            dt *= 0.5
            halvings += 1

    def _trial_passes(self, outs, rate, w_rates, dt, step, smooth, along_bins):
        """The passes at the end of an explicit (Euler) step of ``dt`` days with the rates
        ``rate`` / ``w_rates`` of the passes ``outs``, and their rates; the state is
        restored afterwards (the rate-change control's trial, Heun's predictor)."""
        snap = self._snapshot()
        self.worn.rail.depth = {k: v.copy() for k, v in self.worn.rail.depth.items()}
        self._add_rail_wear(rate, dt)
        self._update_wheels(outs, w_rates, dt, step, cons=None)
        self._sync_tables()
        trial = self._run_passes()
        rate2, _, w_rates2, _ = self._rates(trial, smooth, along_bins)
        self._restore(snap)
        return trial, rate2, w_rates2

    def _heun_rates(self, rate, w_rates, rate2, w_rates2):
        """The trapezoidal (Heun) rates of a step: the mean of the rates at its start
        (``rate``, ``w_rates``) and at the end of its Euler predictor (``rate2``,
        ``w_rates2``), with their largest rail normal depth and wheel radius rates.
        Both are non-negative, so is their mean."""
        mean = RailWear(rate.s_edges, rate.y)
        for key in set(rate.depth) | set(rate2.depth):
            a, b = rate.depth.get(key), rate2.depth.get(key)
            a = np.zeros_like(b) if a is None else a
            b = np.zeros_like(a) if b is None else b
            mean.depth[key] = 0.5 * (a + b)
        w_mean = [0.5 * (a + b) for a, b in zip(w_rates, w_rates2)]
        r_max = max(rail_normal_max(w, mean, self.route_positions[id(w)]) for w in self.worns)
        w_max = max((float(r.max()) for r in w_mean), default=0.0)
        return mean, r_max, w_mean, w_max

    def _add_rail_wear(self, rate, dt: float) -> None:
        """Add ``dt`` days of the rail height-loss rate map ``rate`` to the rail map (the
        step's update, and the rate-change control's trial of it)."""
        for key, arr in rate.depth.items():
            self.worn.rail.depth.setdefault(key, np.zeros_like(arr))
            self.worn.rail.depth[key] += dt * arr
        self.worn.rail.version += 1

    def _update_wheels(self, outs, w_rates, dt: float, step: int, cons: dict | None) -> None:
        """Move every wheel profile along its normals by ``dt`` days of its radius rate
        ``w_rates`` (:func:`~simcore.evolution.profile_update.remove_normal`): the step's
        wheel update, and the rate-change control's trial of it.

        ``cons``: the step's conservation counters; the removed volume is added to
        ``cons["removed_wheel_m3"]`` and a profile the update makes invalid fails the
        evolution (:class:`EvolutionFailed`, naming the step and the wheel).  ``None``
        (the trial): neither; a wheel whose update fails keeps its profile (the step's own
        update, which follows, reports it)."""
        H = self.history
        for i, o in enumerate(outs):
            for w in range(o.wheel_depth.shape[0]):
                for sd in (0, 1):
                    old = self.wheels[i][w][sd]
                    d = w_rates[i][w, sd] * dt
                    if not np.any(d):
                        continue
                    label = wheel_label(i, w, sd)
                    try:
                        new = remove_normal(old, o.wheel_S, d, window=0.0, part=label,
                                            mapping=self.case.step.depth_mapping)
                    except ProfileUpdateError as exc:
                        if cons is None:
                            continue
                        H.status = "failed"
                        H.failure = {"step": step, "part": f"wheel {label}",
                                     "message": str(exc)}
                        H.conservation = dict(cons)
                        raise EvolutionFailed(f"step {step}, wheel {label}: {exc}", step,
                                              f"wheel {label}", H) from None
                    if cons is not None:
                        cons["removed_wheel_m3"] += 2 * np.pi * float(o.wheel_radius[w, sd]) \
                            * swept_area(old, new)
                    self.wheels[i][w][sd] = new

    def _snapshot(self):
        applied = self.worn.applied
        return ({k: v.copy() for k, v in self.worn.rail.depth.items()}, self.worn.rail.version,
                [[list(p) for p in ws] for ws in self.wheels],
                [[list(p) for p in ws] for ws in self.table_wheels],
                None if applied is None else applied.copy(), dict(self.table_updates))

    def _restore(self, snap):
        depth, version, wheels, table_wheels, applied, updates = snap
        self.worn.rail.depth, self.worn.rail.version = depth, version
        self.wheels, self.table_wheels = wheels, table_wheels
        self.worn.applied = applied
        self.table_updates = updates

    def along_route_bins(self) -> int:
        """Bins of the rail wear's moving average along the route: the odd number of
        rail bins nearest to ``step.rail_smoothing_along_m`` (1: no smoothing)."""
        width = self.case.step.rail_smoothing_along_m
        ds = float(self.worn.rail.s_edges[1] - self.worn.rail.s_edges[0])
        if width <= 0 or ds <= 0:
            return 1
        return 2 * max(int(round((width / ds - 1.0) / 2.0)), 0) + 1

    def _rail_support(self) -> dict:
        """Per physical rail part (facing side, name): the rail bins that hold a
        tabulated section carrying that part (on any route of the mix), so that the
        smoothing along the route keeps the wear on rail that exists and is seen."""
        if getattr(self, "_support", None) is not None:
            return self._support
        rail = self.worn.rail
        n = rail.s_edges.size - 1
        out: dict = {}
        for w in self.worns:
            for s in self.route_positions[id(w)]:
                s = float(s)
                k = int(np.clip(np.searchsorted(rail.s_edges, float(w.phys_s(s)),
                                                side="right") - 1, 0, n - 1))
                base = w.base_section(s)
                for vsd, side in enumerate((base.left, base.right)):
                    for p in side.parts:
                        if p.search == "vertical":
                            out.setdefault(w.phys_key(vsd, p.name, s), np.zeros(n, bool))[k] = True
        self._support = out
        return out

    def _sync_tables(self):
        """Hand the passes the profiles that moved by more than the table tolerance."""
        tol = self.case.step.table_tolerance_mm * 1e-3
        for i, ws in enumerate(self.wheels):
            for w, pair in enumerate(ws):
                for sd in (0, 1):
                    cur, seen = pair[sd], self.table_wheels[i][w][sd]
                    if cur is seen:
                        continue
                    if cur.n_points != seen.n_points or np.max(np.hypot(
                            cur.y - seen.y, cur.z - seen.z)) > tol:
                        self.table_wheels[i][w][sd] = cur
                        self.table_updates["wheels"] += 1
        if hasattr(self.worn, "sync"):
            self.table_updates["rail_bins"] += self.worn.sync(tol)

    # ------------------------------------------------------------------ limits
    def _limits(self, prev: dict, cur: dict, prev_state: tuple, step: int,
                rail_before=None, rail_start_increment=None):
        """The limits first crossed in this step, with the tonnage, passes and date of
        each crossing.  A wheel measure's crossing is interpolated linearly between the
        step's end values; a rail measure's is found on the rail map within the step
        (:meth:`_rail_crossing_fraction`) when ``rail_before``, the map at the start of
        the step, is given (linearly otherwise)."""
        lim = self.case.limits
        found = []
        p_pass, p_mgt, p_days = prev_state
        for label, meas in cur["wheels"].items():
            for name, (field_name, sign) in WHEEL_MEASURES.items():
                limit = getattr(lim.wheel, field_name)
                found.append((f"wheel {label}", (f"{name} {'<=' if sign > 0 else '>='} "
                              f"{limit:g} mm"), name, limit, sign,
                              prev["wheels"].get(label, {}).get(name), meas[name]))
        for part, meas in cur["rails"].items():
            name = part.split(".", 1)[1].split("(", 1)[0]
            if name not in lim.rail:
                continue
            rl = lim.rail[name]
            for what, limit in (("vertical_mm", rl.vertical_mm), ("lateral_mm", rl.lateral_mm)):
                found.append((f"rail {part}", (f"{what.replace('_mm', '')} wear <= {limit:g} "
                              "mm"), what, limit, +1,
                              prev["rails"].get(part, {}).get(what, 0.0), meas[what]))
        new = []
        for part, text, name, limit, sign, before, now in found:
            if now is None or not np.isfinite(now):
                continue
            key = (part, name)
            crossed = (now > limit) if sign > 0 else (now < limit)
            if not crossed:
                self._crossed.discard(key)
                continue
            if key in self._crossed:
                continue
            self._crossed.add(key)
            f = 1.0
            if before is not None and np.isfinite(before) and before != now:
                f = float(np.clip((limit - before) / (now - before), 0.0, 1.0))
                if rail_before is not None and part.startswith("rail ") and before < limit:
                    f = self._rail_crossing_fraction(rail_before, part[5:], name, limit,
                                                     rail_start_increment)
            days = p_days + f * (self.days - p_days)
            c = {"part": part, "limit": text, "measure": name, "limit_value": limit,
                 "value": now, "step": step,
                 "reached_at_passes": p_pass + f * (self.total_passes - p_pass),
                 "reached_at_mgt": p_mgt + f * (self.mgt - p_mgt),
                 "reached_on_date": self.date_at(days), "reached_after_days": days}
            self.history.crossings.append(c)
            new.append(c)
        return new

    # ------------------------------------------------------------------ events
    def _next_event_days(self) -> float:
        out = np.inf
        rate = self.mgt_per_day()
        for j, e in enumerate(self.case.events):
            at = self._event_due_mgt(j)
            if at is not None and at > self.mgt + 1e-12:
                out = min(out, self.days + (at - self.mgt) / rate)
        return out

    def _event_due_mgt(self, j: int):
        e = self.case.events[j]
        if e.at_mgt is None:
            return None
        last = self._event_done.get(j)
        if last is None:
            return e.at_mgt
        return last + e.every_mgt if e.every_mgt else None

    def _events(self, step: int, m: dict) -> bool:
        changed = False
        for j, e in enumerate(self.case.events):
            due = self._event_due_mgt(j)
            if e.action == "grind":
                if due is not None and self.mgt >= due - 1e-9:
                    for key in list(self.worn.rail.depth):
                        if key[1].split("(", 1)[0] == e.part:
                            self.worn.rail.depth[key][:] = 0.0
                    self.worn.rail.version += 1
                    self._event_done[j] = due
                    self.history.events.append({"action": "grind", "part": e.part,
                                                "step": step, "mgt": self.mgt,
                                                "date": self.date_at(self.days)})
                    changed = True
                continue
            items = range(len(self.wheels)) if e.traffic is None else [e.traffic]
            target = resample(e.profile.load("wheel")) if e.profile is not None else None
            by_time = due is not None and self.mgt >= due - 1e-9
            for i in items:
                for w, pair in enumerate(self.wheels[i]):
                    sh = max(m["wheels"][wheel_label(i, w, sd)]["Sh"] for sd in (0, 1))
                    if by_time or (e.when_sh_above_mm is not None and np.isfinite(sh)
                                   and sh > e.when_sh_above_mm):
                        for sd in (0, 1):
                            pair[sd] = target if target is not None else \
                                self.design_wheels[i][w][sd]
                        self.history.events.append({
                            "action": "reprofile", "wheelset": f"t{i}.ws{w + 1}",
                            "step": step, "mgt": self.mgt, "date": self.date_at(self.days),
                            "Sh_before_mm": sh})
                        changed = True
            if by_time:
                self._event_done[j] = due
        return changed

    # -------------------------------------------------------------------- run
    def run(self) -> History:
        case = self.case
        H = self.history
        horizon = self.horizon_days()
        smooth = case.step.smoothing_mm * 1e-3
        along_bins = self.along_route_bins()
        rate_tol = case.step.rate_change_tolerance_mm * 1e-3
        pending = None
        m_prev = self.measure()
        self._record(0, 0.0, m_prev, {})
        cons = {"archard_rail_m3": 0.0, "map_rail_m3": 0.0, "archard_wheel_m3": 0.0,
                "removed_wheel_m3": 0.0}
        for step in range(1, case.step.max_steps + 1):
            checkpoint(self.should_stop)
            self.on_progress((step - 1) / case.step.max_steps, f"step {step}: passes")
            outs, pending = (pending if pending is not None else self._run_passes()), None
            H.pass_info.append({"step": step, "items": [
                {"T_gamma_tread_mean_N": o.T_gamma_tread_mean.tolist(),
                 "contact_band_m": o.contact_band.tolist(), "seconds": o.seconds,
                 "rail_volume_m3": o.rail_volume, "wheel_volume_m3": o.wheel_volume.tolist(),
                 "patch_force": _patch_force_info(getattr(o, "patch_force", None))}
                for o in outs]})
            t1 = time.perf_counter()
            rate, r_max, w_rates, w_max = self._rates(outs, smooth, along_bins)
            dt = horizon - self.days
            if r_max > 0:
                dt = min(dt, case.step.rail_max_depth_mm * 1e-3 / r_max)
            if w_max > 0:
                dt = min(dt, case.step.wheel_max_depth_mm * 1e-3 / w_max)
            dt = min(dt, self._next_event_days() - self.days)
            if not (dt > 0 and np.isfinite(dt)):
                H.stop_reason = "no wear: the passes wore nothing" if r_max == w_max == 0 \
                    else "horizon reached"
                break
            if rate_tol > 0:
                dt, pending, halvings = self._control_rate_change(outs, rate, w_rates, dt, step,
                                                                  smooth, along_bins, rate_tol)
                self.rate_halvings += halvings
            volume_outs = [outs]
            rate_start = None
            if case.step.integration == "heun":
                # the predictor's passes: the control's accepted trial when it ran (the same
                # Euler end state), else run here; the corrected end state differs from it,
                # so they cannot serve as the next step's
                trial = pending if pending is not None else self._trial_passes(
                    outs, rate, w_rates, dt, step, smooth, along_bins)[0]
                rate2, _, w_rates2, _ = self._rates(trial, smooth, along_bins)
                rate_start = rate
                rate, r_max, w_rates, w_max = self._heun_rates(rate, w_rates, rate2, w_rates2)
                volume_outs, pending = [outs, trial], None
                self.heun_passes += len(trial)
            # --- updates
            for outs_k in volume_outs:
                for i, o in enumerate(outs_k):
                    cons["archard_rail_m3"] += o.rail_volume * self.ppd[i] * dt \
                        / len(volume_outs)
                    cons["archard_wheel_m3"] += float(o.wheel_volume.sum()) * self.ppd[i] / \
                        self.fleet[i] * dt / len(volume_outs)
            before = self.worn.rail.copy()
            self._add_rail_wear(rate, dt)
            dy_r = float(self.worn.rail.y[1] - self.worn.rail.y[0])
            ds_r = np.diff(self.worn.rail.s_edges)
            cons["map_rail_m3"] += sum(
                float(np.sum((self.worn.rail.depth[k] - before.depth.get(k, 0.0))
                             * ds_r[:, None]) * dy_r) for k in self.worn.rail.depth)
            self._update_wheels(outs, w_rates, dt, step, cons=cons)
            self.days += dt
            for i in range(len(self.ppd)):
                self.passes[i] += self.ppd[i] * dt
            self.seconds["profile_updates"] += time.perf_counter() - t1
            prev_state = (H.steps[-1]["passes"], H.steps[-1]["mgt"], H.steps[-1]["days"])
            m = self.measure()
            new = self._limits(m_prev, m, prev_state, step, rail_before=before,
                               rail_start_increment=None if rate_start is None else
                               {k: dt * v for k, v in rate_start.depth.items()})
            if self._events(step, m):
                m = self.measure()       # the step's record shows the state after its events
                pending = None           # the trial's passes ran on the state before them
            self._sync_tables()
            self._record(step, dt, m, {"rail_max_step_mm": 1e3 * r_max * dt,
                                       "wheel_max_step_mm": 1e3 * w_max * dt})
            m_prev = m
            if new and case.limits.stop_at == "first":
                H.stop_reason = "first limit reached"
                break
            if self.days >= horizon * (1 - 1e-12):
                H.stop_reason = "horizon reached"
                break
        else:
            H.stop_reason = f"max_steps ({case.step.max_steps}) reached before the horizon"
        H.conservation = cons
        self.on_progress(1.0, "done")
        return H
