"""The ``wear_evolution`` scenario: turnout, traffic mix, wheels, wear law, step, horizon,
limits and maintenance events.

Every field is validated before any computation, so a bad input is a 422
naming its leaf field (pydantic's ``loc``).  Units are in the field names
(``_mm``, ``_kmh``, ``_mgt``) and ranges catch the usual unit slips (a limit
given in metres, a negative one).
"""

from __future__ import annotations

import datetime as _dt
import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from simcore.analyses.turnout_pass import (
    CreepLawChoice,
    NumericsChoice,
    TrackSpec,
    VehicleChoice,
    WheelOverride,
)
from simcore.evolution.plain import SPREAD_GAUGE, SPREAD_INCLINATION_1_IN, check_spread
from simcore.profiles.spec import ProfileSpec
from simcore.turnout.catalogue import TurnoutChoice

SCHEMA_IN = "turnout-wear/wear-evolution-case/1"
SCHEMA_OUT = "turnout-wear/wear-evolution-result/1"

#: Largest number of evolution steps a job may ask for.
MAX_STEPS = 400
#: Rail part names of the turnout model (simcore.turnout.sections) a limit may name.
RAIL_PARTS = ("rail", "stock", "switch", "closure", "wing", "nose", "check")


class TrafficItem(BaseModel):
    """One vehicle type of the mix, on its route and direction (default the turnout's)."""

    model_config = ConfigDict(extra="forbid")
    name: str | None = Field(None, max_length=80, description="Label; default vehicle id + "
                             "load state.")
    vehicle: VehicleChoice
    speed_kmh: float = Field(..., gt=0.0, le=250.0, description="Constant speed [km/h].")
    route: str | None = Field(None, max_length=40, description="Route of this item's passes "
                              "('through', 'diverging'); default the turnout's.")
    direction: Literal["facing", "trailing"] | None = Field(
        None, description="Direction of this item's passes; default the turnout's.")
    run_from: float | None = Field(None, description="Start of this item's passes [m], in "
                                   "its own route's coordinate (default the case's run_from; "
                                   "a trailing route's s runs from the crossing end).")
    run_to: float | None = Field(None, description="End of this item's passes [m] (default "
                                 "the case's run_to).")
    share: float | None = Field(None, ge=0.0, le=1.0, description="Share of the mix's "
                                "passes_per_day [-]; shares add up to 1.")
    passes_per_day: float | None = Field(None, gt=0.0, le=5000.0,
                                         description="Passes of this item per day [1/d].")
    fleet_size: int = Field(1, ge=1, le=100000, description="Vehicles of this item that share "
                            "its passes: a wheel sees passes_per_day / fleet_size passes a day. "
                            "Default 1 (one vehicle makes every pass: the fastest wheel wear).")
    wheels: list[WheelOverride] = Field(default_factory=list, max_length=60,
                                        description="Starting wheel profiles (standard or "
                                        "measured) per wheelset; default the vehicle's.")


class StepControl(BaseModel):
    """How the evolution steps are sized."""

    model_config = ConfigDict(extra="forbid")
    rail_max_depth_mm: float = Field(0.1, gt=0.0, le=1.0, description="Largest rail height "
                                     "loss per step [mm] (default 0.1 mm).")
    wheel_max_depth_mm: float = Field(0.1, gt=0.0, le=1.0, description="Largest wheel radius "
                                      "reduction per step [mm] (default 0.1 mm, as the rail: "
                                      "docs/wear-evolution.md).")
    smoothing_mm: float = Field(2.0, ge=0.0, le=10.0, description="Moving-average width of "
                                "the wear-depth smoothing [mm].")
    depth_mapping: Literal["linear", "histospline"] = Field(
        "linear", description="How a wheel's wear depth on the 0.5 mm grid is taken between "
        "its nodes: 'linear' (default; a kink at every node) or 'histospline' (smooth, C1, "
        "non-negative, keeping the linear mapping's area on every interval: "
        "simcore.evolution.profile_update.depth_at); not the default: the evidence is mixed "
        "(halving the step moved the 33-36 m real-pass first limit by 1.1 % with it against "
        "3.6 % linear at evo13b, 6.1 % against 3.3 % earlier; docs/wear-evolution.md, "
        "Method and Step convergence).")
    rail_smoothing_along_m: float = Field(0.0, ge=0.0, le=10.0, description="Width of the "
                                          "moving average of each step's rail wear along the "
                                          "route [m], rounded to an odd number of rail bins "
                                          "(numerics.rail_ds_bin); volume kept; 0: none "
                                          "(docs/wear-evolution.md, Step convergence).")
    rate_change_tolerance_mm: float = Field(0.0, ge=0.0, le=1.0, description="Step control "
                                            "on the change of the wear rate [mm]: a step is "
                                            "halved while dt/2 times the largest change of "
                                            "the rate over the step exceeds this; the trial "
                                            "passes serve as the next step's; 0: off "
                                            "(docs/wear-evolution.md, Step convergence).")
    integration: Literal["euler", "heun"] = Field(
        "euler", description="How a step integrates the wear rate: 'euler' (default; the "
        "rate of the passes at the step's start held over the step, first order) or 'heun' "
        "(trapezoidal: the mean of that rate and the rate of passes run at the end of the "
        "Euler step, second order where the rate is smooth; twice the passes per step; "
        "docs/wear-evolution.md, Step convergence).")
    max_steps: int = Field(60, ge=1, le=MAX_STEPS, description="Most steps; the job stops "
                           "there even before the horizon (reported).")
    table_tolerance_mm: float = Field(0.001, ge=0.0, le=0.1, description="A wheel profile "
                                      "or rail bin enters the contact tables again only once "
                                      "it differs by more than this from what the tables "
                                      "hold [mm]; 0: every change. The wear bookkeeping is "
                                      "exact either way, but a tolerance lags the contact "
                                      "geometry: with 0.02 mm halving the step changed the "
                                      "tonnage to the first limit by 9 %, with 0.001 mm "
                                      "(default) by 0.6 % (docs/wear-evolution.md).")


#: largest standard deviation of the lateral wander [mm]: its outermost quadrature node
#: (2.86 sd with 5 points) stays within the few millimetres of flangeway clearance of a
#: new wheelset on standard gauge (U: a bound chosen here, not a measured spread)
MAX_WANDER_SD_MM = 2.0


class LateralWander(BaseModel):
    """Spread of the wheelsets' lateral position at the start of each pass (a lateral
    wander): each traffic item's pass of a step is run at ``points`` initial lateral
    offsets of all its wheelsets, the nodes of a Gauss-Hermite quadrature of a normal
    distribution of standard deviation ``sd_mm`` (deterministic), and the loop integrates
    the weighted mean of their wear (docs/wear-evolution.md, Step convergence).  It stands
    for the spread of entry positions that track irregularities, wheel profile scatter and
    the hunting phase give real traffic; one deterministic pass is a poor sample of the
    expected wear where a flange contact grazes.  Costs ``points`` passes per item and step.
    """

    model_config = ConfigDict(extra="forbid")
    sd_mm: float = Field(..., gt=0.0, le=MAX_WANDER_SD_MM, description="Standard deviation "
                         "of the wheelsets' lateral position at the start of a pass [mm].")
    points: int = Field(3, ge=2, le=5, description="Passes per item and step (Gauss-Hermite "
                        "nodes of the normal distribution; 3 nodes at 0 and +-1.73 sd).")

    def nodes(self) -> tuple[list[float], list[float]]:
        """Initial lateral offsets [m] (the wheelsets' ``y`` of
        :func:`simcore.dynamics.integrate.run`'s ``initial_lateral``; the nodes are
        symmetric, so its sign does not matter) and their weights (adding up to 1):
        probabilists' Gauss-Hermite quadrature (``numpy.polynomial.hermite_e.hermegauss``),
        exact for polynomials of degree ``2 points - 1`` in the offset."""
        from numpy.polynomial.hermite_e import hermegauss

        x, w = hermegauss(self.points)
        return [float(v) * self.sd_mm * 1e-3 for v in x], [float(v) for v in w / w.sum()]


class Horizon(BaseModel):
    """Where the evolution ends: exactly one of passes, MGT or years."""

    model_config = ConfigDict(extra="forbid")
    passes: float | None = Field(None, gt=0.0, le=1e9, description="Total passes of the mix.")
    mgt: float | None = Field(None, gt=0.0, le=5000.0, description="Million gross tonnes.")
    years: float | None = Field(None, gt=0.0, le=100.0, description="Years of the mix's "
                                "traffic per day.")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("passes", "mgt", "years") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of passes, mgt or years")
        return self


class WheelLimits(BaseModel):
    """Wheel flange limits, EN 15313 measures ([EN15313], TSI; D >= 840 mm defaults)."""

    model_config = ConfigDict(extra="forbid")
    sd_min_mm: float = Field(22.0, ge=15.0, le=35.0, description="Least flange thickness Sd "
                             "[mm].")
    sh_max_mm: float = Field(36.0, ge=26.0, le=45.0, description="Largest flange height Sh "
                             "[mm].")
    qr_min_mm: float = Field(6.5, ge=2.0, le=12.0, description="Least flange slope qR [mm].")


class RailLimit(BaseModel):
    """Head-wear limits of one rail part [mm]."""

    model_config = ConfigDict(extra="forbid")
    vertical_mm: float = Field(..., gt=0.0, le=30.0, description="Vertical head wear [mm].")
    lateral_mm: float = Field(..., gt=0.0, le=30.0, description="Lateral (gauge-face) wear "
                              "[mm].")


def default_rail_limits() -> dict[str, RailLimit]:
    """Defaults of :data:`simcore.evolution.limits.RAIL_LIMIT_DEFAULTS` (U)."""
    from simcore.evolution.limits import RAIL_LIMIT_DEFAULTS

    return {k: RailLimit(vertical_mm=v, lateral_mm=lat)
            for k, (v, lat) in RAIL_LIMIT_DEFAULTS.items()}


class Limits(BaseModel):
    model_config = ConfigDict(extra="forbid")
    wheel: WheelLimits = Field(default_factory=WheelLimits)
    rail: dict[str, RailLimit] = Field(default_factory=default_rail_limits,
                                       description="Per rail part: stock, switch, closure, "
                                       "wing, nose, rail.")
    stop_at: Literal["first", "horizon"] = Field("first", description="Stop at the first limit "
                                                 "reached, or run to the horizon and report "
                                                 "every crossing.")

    @field_validator("rail")
    @classmethod
    def _known_parts(cls, v):
        bad = sorted(set(v) - set(RAIL_PARTS))
        if bad:
            raise ValueError(f"unknown rail part(s) {bad}; parts: {list(RAIL_PARTS)}")
        return v


class Event(BaseModel):
    """A maintenance action: reprofile wheels or grind a rail part.

    ``reprofile``: the wheels of ``traffic`` (index, from 0; all when None)
    get ``profile`` (default S1002) when their flange height exceeds
    ``when_sh_above_mm`` or at ``at_mgt``.  ``grind``: rail part ``part`` gets
    back its design profile at ``at_mgt`` (every ``every_mgt`` after that when
    given).
    """

    model_config = ConfigDict(extra="forbid")
    action: Literal["reprofile", "grind"]
    traffic: int | None = Field(None, ge=0, le=100, description="Traffic item (reprofile).")
    profile: ProfileSpec | None = Field(None, description="Reprofiling target wheel profile.")
    part: str | None = Field(None, max_length=20, description="Rail part (grind).")
    when_sh_above_mm: float | None = Field(None, ge=26.0, le=45.0, description="Reprofile "
                                           "when Sh exceeds this [mm].")
    at_mgt: float | None = Field(None, gt=0.0, le=5000.0, description="At this tonnage [MGT].")
    every_mgt: float | None = Field(None, gt=0.0, le=5000.0, description="Repeat interval.")

    @field_validator("profile")
    @classmethod
    def _wheel(cls, v):
        if v is not None:
            v.check("wheel")     # ValueError naming the profile's problem
        return v

    @model_validator(mode="after")
    def _check(self):
        if self.action == "reprofile":
            if self.part is not None:
                raise ValueError("part belongs to a grind event")
            if (self.when_sh_above_mm is None) == (self.at_mgt is None):
                raise ValueError("a reprofile event needs exactly one of when_sh_above_mm "
                                 "or at_mgt")
        else:
            if self.part not in RAIL_PARTS:
                raise ValueError(f"a grind event needs part, one of {list(RAIL_PARTS)}")
            if self.at_mgt is None:
                raise ValueError("a grind event needs at_mgt")
            if self.profile is not None or self.when_sh_above_mm is not None:
                raise ValueError("profile and when_sh_above_mm belong to reprofile events")
        return self


#: Rail part of a plain line (simcore.contact.wheelset.plain_track): one rail per side.
LINE_PARTS = ("rail",)
#: Smallest curve radius of a plain line [m] (tighter than any 60E1 main line).
MIN_LINE_RADIUS = 50.0


class LineIrregularity(BaseModel):
    """ERRI B176 lateral alignment of both rails together [Lei2017]
    (:class:`simcore.dynamics.irregularity.Alignment`; no gauge, cross-level or vertical
    irregularity)."""

    model_config = ConfigDict(extra="forbid")
    level: Literal["low", "high"] = Field("low", description="ERRI B176 level: 'low' (good "
                                          "track, 1.39 mm std over 3-70 m) or 'high' "
                                          "(2.37 mm).")
    scale: float = Field(1.0, gt=0.0, le=10.0, description="Amplitude factor on the "
                         "spectrum [-].")


class TrackCondition(BaseModel):
    """One track condition of a plain line's spread (:class:`LineSpec` ``spread``): its
    share of the line's traffic, its rail inclination and its track gauge
    (:func:`simcore.evolution.plain.check_spread`)."""

    model_config = ConfigDict(extra="forbid")
    share: float = Field(gt=0.0, le=1.0, description="Share of the passes on this "
                         "condition [-] (the shares add up to 1).")
    inclination_1_in: float | None = Field(40.0, ge=SPREAD_INCLINATION_1_IN[0],
                                           le=SPREAD_INCLINATION_1_IN[1], description="Rail "
                                           "inclination 1:n; null for upright rails.")
    gauge: float = Field(1.435, ge=SPREAD_GAUGE[0], le=SPREAD_GAUGE[1],
                         description="Track gauge [m].")


class LineSpec(BaseModel):
    """A plain line instead of a turnout: one rail profile, both sides, at one inclination.

    ``layout``: ``straight``; ``curve`` (``radius`` [m], ``curve_side``), reached from
    straight track at s = 0 over a linear curvature ramp of ``transition_m`` [m] (a
    clothoid; 0: the curve from the start); or ``knots`` ((s [m], curvature [1/m]), ...,
    curvature > 0 to the left, linear between knots, constant outside them).  No cant, as
    in every route of the dynamics (simcore.dynamics.route).  Coordinates s [m] from 0 to
    ``length``; the case's ``run_from``/``run_to`` must lie in it.  The rail part is
    ``rail`` on both sides (:data:`LINE_PARTS`).  With ``irregularity`` every pass runs on
    its own realisation, seeded by (``seed``, item, step, pass), and a step's wear is the
    mean of ``realisations`` passes (:func:`simcore.evolution.plain.plain_evolution`).
    With ``spread`` (track conditions, :class:`TrackCondition`) every step runs the passes
    on each condition's inclination and gauge and takes their share-weighted mean; the
    rails are one wear map (the same rails at each condition's placing); ``inclination_1_in``
    is then not used.
    """

    model_config = ConfigDict(extra="forbid")
    name: str = Field("plain line", max_length=40, description="Label (the route name in "
                      "the outputs).")
    layout: Literal["straight", "curve", "knots"] = "straight"
    length: float = Field(120.0, ge=20.0, le=2000.0, description="Line length [m].")
    radius: float | None = Field(None, ge=MIN_LINE_RADIUS, le=1e5, description="Curve radius "
                                 "[m] (layout curve; > 0, the side is curve_side).")
    curve_side: Literal["left", "right"] = Field("left", description="Side the curve turns "
                                                 "to (layout curve).")
    transition_m: float = Field(0.0, ge=0.0, description="Length of the linear curvature "
                                "ramp from straight to the radius [m] (layout curve).")
    knots: list[tuple[float, float]] | None = Field(
        None, min_length=2, max_length=50, description="(s [m], curvature [1/m]) pairs, s "
        "increasing in [0, length] (layout knots).")
    rail: str = Field("60E1", max_length=40, description="Catalogue rail profile of both "
                      "rails (see /catalogue/profiles).")
    inclination_1_in: float | None = Field(40.0, ge=5.0, le=200.0, description="Rail "
                                           "inclination 1:n (40: the plain-line standard "
                                           "[EN13674]); null for upright rails.")
    irregularity: LineIrregularity | None = None
    seed: int = Field(0, ge=0, le=2**31 - 1, description="Seed of the irregularity "
                      "realisations.")
    realisations: int = Field(1, ge=1, le=8, description="Passes per item and step, each on "
                              "its own realisation, averaged (with irregularity).")
    spread: list[TrackCondition] | None = Field(
        None, min_length=1, max_length=8, description="Track conditions (share, rail "
        "inclination, gauge) the line's traffic runs on, shares adding up to 1; every step "
        "runs on each, weighted by its share.")

    @field_validator("rail")
    @classmethod
    def _rail(cls, v):
        from simcore.profiles.catalogue import get_profile

        try:
            prof = get_profile(v)
        except Exception as exc:  # the catalogue's own error names what exists
            raise ValueError(f"unknown rail profile {v!r}: {exc}") from None
        if prof.kind != "rail":
            raise ValueError(f"{v!r} is a {prof.kind} profile, not a rail")
        return v

    @model_validator(mode="after")
    def _layout(self):
        given = self.model_fields_set
        if self.layout != "curve":
            bad = sorted({"radius", "curve_side", "transition_m"} & given)
            if bad:
                raise ValueError(f"{bad[0]}: belongs to layout 'curve', not "
                                 f"{self.layout!r}")
        if self.layout != "knots" and self.knots is not None:
            raise ValueError(f"knots: belong to layout 'knots', not {self.layout!r}")
        if self.layout == "curve":
            if self.radius is None:
                raise ValueError("radius: layout 'curve' needs radius [m]")
            if self.transition_m >= self.length:
                raise ValueError(f"transition_m: the curve ramp ({self.transition_m:g} m) is "
                                 f"not shorter than the line ({self.length:g} m)")
        if self.layout == "knots":
            if self.knots is None:
                raise ValueError("knots: layout 'knots' needs knots")
            s = [k[0] for k in self.knots]
            if any(b <= a for a, b in zip(s, s[1:])):
                raise ValueError("knots: s must increase strictly")
            if s[0] < 0.0 or s[-1] > self.length:
                raise ValueError(f"knots: s must lie in [0, length = {self.length:g}] m")
            worst = max(abs(k[1]) for k in self.knots)
            if worst > 1.0 / MIN_LINE_RADIUS:
                raise ValueError(f"knots: curvature {worst:g} 1/m is tighter than radius "
                                 f"{MIN_LINE_RADIUS:g} m")
        if self.spread is not None:
            # the geometry's own check (shares positive, adding up to 1; ValueError naming
            # the field), here so that a scenario is refused before it runs
            check_spread([c.model_dump() for c in self.spread])
            if "inclination_1_in" in given:
                raise ValueError("inclination_1_in: give each spread condition its own "
                                 "inclination instead")
        if self.realisations > 1 and self.irregularity is None:
            raise ValueError("realisations: more than 1 needs an irregularity (without one "
                             "every pass is the same)")
        return self

    def geometry(self):
        """The :class:`~simcore.evolution.plain.PlainGeometry` of the line."""
        from simcore.evolution.plain import PlainGeometry

        knots, radius = None, None
        if self.layout == "curve":
            k = (1.0 if self.curve_side == "left" else -1.0) / self.radius
            if self.transition_m > 0.0:
                knots = [(0.0, 0.0), (self.transition_m, k), (self.length, k)]
            else:
                radius = 1.0 / k
        elif self.layout == "knots":
            knots = list(self.knots)
        incl = 0.0 if self.inclination_1_in is None else math.atan(1.0 / self.inclination_1_in)
        irr = None if self.irregularity is None else self.irregularity.model_dump()
        spread = None if self.spread is None else [c.model_dump() for c in self.spread]
        return PlainGeometry(self.length, radius, rail=self.rail, inclination=incl,
                             name=self.name, knots=knots, irregularity=irr, seed=self.seed,
                             spread=spread)


class EvolutionNumerics(NumericsChoice):
    """Numerics of every pass (coarser defaults than a single turnout pass)."""

    section_spacing: float = Field(2.0, ge=0.05, le=5.0, description="Largest spacing of the "
                                   "tabulated cross-sections [m].")
    table_points: int = Field(241, ge=41, le=2001, description="Lateral grid points.")
    rail_ds_bin: float = Field(0.5, ge=0.05, le=5.0, description="Bin length of the rail wear "
                               "along the route [m].")


class WearEvolutionCase(BaseModel):
    """Profiles that wear pass by pass until their maintenance limits."""

    model_config = ConfigDict(extra="forbid")
    schema_: Literal["turnout-wear/wear-evolution-case/1"] = Field(SCHEMA_IN, alias="schema")
    name: str = Field("wear evolution", max_length=200)
    turnout: TurnoutChoice | None = Field(None, description="The turnout (give this or "
                                          "line).")
    line: LineSpec | None = Field(None, validate_default=True, description="A plain line "
                                  "instead of a turnout (docs/wear-evolution.md, *Plain line*).")
    traffic: list[TrafficItem] = Field(..., min_length=1, max_length=8)
    passes_per_day: float | None = Field(None, gt=0.0, le=5000.0, validate_default=True,
                                         description="Passes per day of the whole mix, when "
                                         "the items give shares.")
    wear_law: Literal["archard_kth", "usfd"] = Field(
        "archard_kth", description="Archard with the KTH map [Jendel2002], or the USFD "
        "function [LewisDwyerJoyce2004] applied per FASTSIM cell (simcore.wear.usfd_local).")
    usfd_convention: Literal["published", "continuous"] = Field(
        "published", description="USFD catastrophic branch (simcore.wear.usfd).")
    friction: float = Field(0.3, gt=0.0, le=1.0)
    creep_law: CreepLawChoice = Field(default_factory=CreepLawChoice)
    track: TrackSpec = Field(default_factory=TrackSpec)
    step: StepControl = Field(default_factory=StepControl)
    wander: LateralWander | None = Field(None, description="Lateral wander of the passes "
                                         "(several passes per item and step at spread "
                                         "initial lateral positions, averaged); default "
                                         "none: one pass (docs/wear-evolution.md).")
    horizon: Horizon
    limits: Limits = Field(default_factory=Limits, validate_default=True)
    events: list[Event] = Field(default_factory=list, max_length=20)
    start_date: _dt.date = Field(_dt.date(2027, 1, 1), description="Date of the first pass "
                                 "(for reached_on_date).")
    run_from: float | None = Field(None, description="Start of each pass [m] (leading wheelset).")
    run_to: float | None = Field(None, description="End of each pass [m].")
    numerics: EvolutionNumerics = Field(default_factory=EvolutionNumerics)
    output_steps: list[int] = Field(default_factory=list, max_length=20, description="Steps "
                                    "whose profiles the overlay figures draw; default first, "
                                    "middle, last.")
    figures: bool = True

    @field_validator("line")
    @classmethod
    def _turnout_or_line(cls, line, info: ValidationInfo):
        if "turnout" not in info.data:       # the turnout itself failed: said there
            return line
        if (info.data["turnout"] is None) == (line is None):
            raise ValueError("give a turnout or a plain line, exactly one of them")
        return line

    @field_validator("traffic")
    @classmethod
    def _mix(cls, traffic, info: ValidationInfo):
        shares = [t.share for t in traffic]
        ppd = [t.passes_per_day for t in traffic]
        if all(x is not None for x in shares):
            if any(p is not None for p in ppd):
                raise ValueError("give shares (with passes_per_day of the mix) or "
                                 "passes_per_day per item, not both")
            total = math.fsum(shares)
            if abs(total - 1.0) > 1e-6:
                raise ValueError(f"traffic shares add up to {total:g}, not 1")
        elif all(p is not None for p in ppd):
            if any(x is not None for x in shares):
                raise ValueError("give shares or passes_per_day per item, not both")
        else:
            raise ValueError("every item needs a share, or every item passes_per_day")
        if info.data.get("line") is not None:
            for i, t in enumerate(traffic):
                if t.route is not None:
                    raise ValueError(f"traffic[{i}].route: a plain line has no routes "
                                     f"(route {t.route!r} is a turnout option)")
                if t.direction == "trailing":
                    raise ValueError(f"traffic[{i}].direction: a plain line is run in one "
                                     "direction (trailing is a turnout option)")
        turnout = info.data.get("turnout")
        if turnout is not None:
            routes = {t.route or turnout.route for t in traffic}
            for i, t in enumerate(traffic):
                r = t.route or turnout.route
                if turnout.catalogue is not None:
                    from simcore.turnout.catalogue import ENTRIES

                    have = ENTRIES[turnout.catalogue].routes
                    if r not in have:
                        raise ValueError(f"traffic[{i}].route: turnout {turnout.catalogue!r} "
                                         f"has the routes {', '.join(have)}, not {r!r}")
                elif r != turnout.route:
                    raise ValueError(f"traffic[{i}].route: the imported geometry defines "
                                     f"only route {turnout.route!r}")
                if len(routes) > 1 and r == "crossover":
                    raise ValueError(f"traffic[{i}].route: a crossover is two turnouts and a "
                                     "track between; it cannot share a mix with the "
                                     "single turnout's routes")
        return traffic

    @field_validator("passes_per_day")
    @classmethod
    def _mix_total(cls, v, info: ValidationInfo):
        traffic = info.data.get("traffic")
        if traffic and traffic[0].share is not None and v is None:
            raise ValueError("passes_per_day (of the whole mix) is needed with shares")
        if traffic and traffic[0].share is None and v is not None:
            raise ValueError("passes_per_day of the mix goes with shares; the items give "
                             "their own passes_per_day")
        return v

    @field_validator("wander")
    @classmethod
    def _wander_turnout(cls, wander, info: ValidationInfo):
        if wander is not None and info.data.get("line") is not None:
            raise ValueError("a plain line spreads its passes with irregularity "
                             "realisations (line.realisations), not a lateral wander")
        return wander

    @field_validator("limits")
    @classmethod
    def _line_limits(cls, limits, info: ValidationInfo):
        if info.data.get("line") is None:
            return limits
        if "rail" in limits.model_fields_set:
            bad = sorted(set(limits.rail) - set(LINE_PARTS))
            if bad:
                raise ValueError(f"rail: a plain line has only the rail part(s) "
                                 f"{list(LINE_PARTS)}; {bad} are turnout parts")
            return limits
        # the defaults of the parts a plain line has, so that limits and outputs agree
        return limits.model_copy(update={"rail": {k: v for k, v in limits.rail.items()
                                                  if k in LINE_PARTS}})

    @field_validator("events")
    @classmethod
    def _line_events(cls, events, info: ValidationInfo):
        if info.data.get("line") is not None:
            for j, e in enumerate(events):
                if e.action == "grind" and e.part not in LINE_PARTS:
                    raise ValueError(f"events[{j}].part: a plain line has only the rail "
                                     f"part(s) {list(LINE_PARTS)}, not {e.part!r}")
        return events

    @field_validator("run_from", "run_to")
    @classmethod
    def _in_line(cls, v, info: ValidationInfo):
        line = info.data.get("line")
        if line is None or v is None:
            return v
        if not 0.0 <= v <= line.length:
            raise ValueError(f"{v:g} m is outside the line (0 to {line.length:g} m)")
        a = info.data.get("run_from")
        if info.field_name == "run_to" and a is not None and v <= a:
            raise ValueError(f"run_to ({v:g} m) must be after run_from ({a:g} m)")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        for j, e in enumerate(self.events):
            if e.traffic is not None and e.traffic >= len(self.traffic):
                raise ValueError(f"events.{j}.traffic: there are {len(self.traffic)} traffic "
                                 "items (counted from 0)")
        if self.line is not None:
            for i, t in enumerate(self.traffic):
                for k in ("run_from", "run_to"):
                    v = getattr(t, k)
                    if v is not None and not 0.0 <= v <= self.line.length:
                        raise ValueError(f"traffic.{i}.{k}: {v:g} m is outside the line "
                                         f"(0 to {self.line.length:g} m)")
                a, b = self.item_window(i)
                if b <= a:
                    raise ValueError(f"traffic.{i}: run_to ({b:g} m) must be after run_from "
                                     f"({a:g} m)")
        # each item must make a valid single pass (route range, sample count, wheels)
        for i in range(len(self.traffic)):
            try:
                self.pass_case(i)
            except ValueError as exc:
                raise ValueError(f"traffic.{i}: {exc}") from None
        return self

    def daily_passes(self) -> list[float]:
        """Passes per day of each traffic item [1/d]."""
        if self.traffic[0].share is not None:
            return [t.share * self.passes_per_day for t in self.traffic]
        return [float(t.passes_per_day) for t in self.traffic]

    def item_window(self, i: int) -> tuple[float, float]:
        """Run window of item ``i`` on the plain line [m] (defaults 0 and its length)."""
        t = self.traffic[i]
        a = t.run_from if t.run_from is not None else self.run_from
        b = t.run_to if t.run_to is not None else self.run_to
        return (0.0 if a is None else a, self.line.length if b is None else b)

    def item_route(self, i: int) -> tuple[str, str]:
        """(route, direction) of item ``i``: the turnout's route, or the line's name."""
        if self.line is not None:
            return self.line.name, "facing"
        tc = self.item_turnout(i)
        return tc.route, tc.direction

    def item_turnout(self, i: int) -> TurnoutChoice:
        """The turnout of item ``i``: the case's, on the item's route and direction."""
        if self.turnout is None:
            raise ValueError("a plain-line case has no turnout")
        t = self.traffic[i]
        return self.turnout.model_copy(update={"route": t.route or self.turnout.route,
                                               "direction": t.direction
                                               or self.turnout.direction})

    def routes(self) -> list[tuple[str, str]]:
        """The distinct (route, direction) pairs of the mix, in item order."""
        out = []
        for i in range(len(self.traffic)):
            pair = self.item_route(i)
            if pair not in out:
                out.append(pair)
        return out

    def pass_case(self, i: int):
        """The :class:`~simcore.analyses.turnout_pass.TurnoutPassCase` of item ``i``."""
        from simcore.analyses.turnout_pass import TurnoutPassCase

        t = self.traffic[i]
        d = {"name": t.name or f"traffic {i}",
             "vehicle": t.vehicle.model_dump(exclude_none=True),
             "speed_kmh": t.speed_kmh, "friction": self.friction,
             "creep_law": self.creep_law.model_dump(), "track": self.track.model_dump(),
             "wheels": [w.model_dump(exclude_none=True) for w in t.wheels],
             "numerics": self.numerics.model_dump(exclude={"rail_ds_bin"}),
             "output": {"figures": False, "distributions": False}}
        if self.line is not None:
            # the pass parameters (vehicle, speed, wheels, numerics) of a turnout pass; its
            # turnout is a stand-in that no pass reads (the route is the line's
            # geometry, plain.plain_evolution), its window the line's (checked above)
            pc = TurnoutPassCase.model_validate({**d, "turnout": {"catalogue": "uic60_760_1_15"}})
            a, b = self.item_window(i)
            return pc.model_copy(update={"run_from": a, "run_to": b})
        return TurnoutPassCase.model_validate({
            **d, "turnout": self.item_turnout(i).model_dump(),
            "run_from": self.run_from if t.run_from is None else t.run_from,
            "run_to": self.run_to if t.run_to is None else t.run_to})

EXAMPLE = {
    "schema": SCHEMA_IN,
    "name": "timber wagon laden/tare, UIC60-760-1:15 diverging, 40 km/h",
    "turnout": {"catalogue": "uic60_760_1_15", "route": "diverging", "hand": "right",
                "direction": "facing"},
    "traffic": [
        {"vehicle": {"catalogue": "timber_wagon_2axle", "load_state": "laden"},
         "speed_kmh": 40.0, "share": 0.5},
        {"vehicle": {"catalogue": "timber_wagon_2axle", "load_state": "tare"},
         "speed_kmh": 40.0, "share": 0.5},
    ],
    "passes_per_day": 40,
    "horizon": {"years": 10},
    "step": {"max_steps": 10},
    "run_from": 20.0,
    "run_to": 60.0,
    "numerics": {"section_spacing": 2.0, "table_points": 241},
}
