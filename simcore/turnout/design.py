"""Parametric turnout design: every parameter named, with unit, default and source.

One pydantic model, :class:`TurnoutDesign`, holds everything that defines a
turnout: the layout (lead radius, crossing angle, lengths), the switch rails
(top width from the layout, height reduction against top width, opening), the
crossing (nose tip width, nose height against nose width, flangeways, wing
rails) and the check rails, plus measured-section and support-stiffness
modifications.  :mod:`simcore.turnout.sections` evaluates these functions
directly at any ``s`` (no interpolation between sampled sections, so that
edges never smear).

Provenance marks as in docs/sources.md: **V** read in a public source (named),
**C** computed from V values, **U** assumed (general knowledge, not verified;
replace when a drawing is available).  Every field's ``json_schema_extra``
carries ``unit`` and ``source``; :func:`parameter_table` lists them and
``docs/turnouts.md`` documents them (a test checks that every field is
documented there).

Tables (``list[[x, value], ...]``) are piecewise linear in ``x`` and constant
beyond their ends.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from simcore.datafiles import read_catalogue_document
from simcore.errors import ProfileError, TurnoutDataError
from simcore.profiles.spec import ProfileSpec
from simcore.profiles.standard.inclination import parse_inclination
from simcore.profiles.standard.rails import canonical_rail_name
from simcore.turnout.errors import TurnoutError

#: The rail ids of the physical rails of a turnout (right- or left-hand alike).
RAIL_IDS = (
    "straight_stock",    # stock rail on the straight side (the through route's outer rail)
    "curved_stock",      # stock rail bent to the diverging route
    "curved_switch",     # switch rail of the diverging route (lies against straight_stock)
    "straight_switch",   # switch rail of the through route (lies against curved_stock)
    "curved_closure",    # continuation of curved_switch to the crossing
    "straight_closure",  # continuation of straight_switch to the crossing
    "curved_wing",       # curved_closure bent outward at the knuckle: wing rail
    "straight_wing",     # straight_closure bent outward at the knuckle: wing rail
    "nose",              # crossing nose (fixed or movable)
    "through_leg",       # through-route leg of the crossing after its end
    "diverging_leg",     # diverging-route leg of the crossing after its end
    "check_through",     # check rail opposite the crossing on the through route
    "check_diverging",   # check rail opposite the crossing on the diverging route
)

#: Part names (``RailPart.name``) the sections use.
PART_NAMES = ("rail", "stock", "switch", "closure", "wing", "nose", "check")


def _f(default, unit: str, source: str, description: str, **kw):
    return Field(default, description=description,
                 json_schema_extra={"unit": unit, "source": source}, **kw)


Table = list[tuple[float, float]]

#: Folder of the turnout design tables kept as data (``<id>.json``, format
#: :data:`TABLE_FORMAT`): the wing raises below.
TABLES_DIR = Path(__file__).resolve().parent / "tables"
TABLE_FORMAT = "turnout-wear/turnout-table/1"
_TABLE_KEYS = ("format", "id", "description", "source", "unit", "crossing_ratio", "rows")
_WING_TABLE_RATIOS: dict[str, float] = {}


def _wing_table_file(name: str) -> Table:
    """The rows ``(u [m], raise [m])`` of the wing-raise table ``TABLES_DIR/<name>.json``
    (read through :func:`simcore.datafiles.read_catalogue_document`); its crossing ratio
    goes to ``_WING_TABLE_RATIOS``.  Raises TurnoutDataError for a malformed file."""
    path = TABLES_DIR / f"{name}.json"

    def fail(where: str, reason: str):
        raise TurnoutDataError(path.name, where, reason)

    doc = read_catalogue_document(path, _TABLE_KEYS, TABLE_FORMAT, fail)
    rows = doc["rows"]
    if (not isinstance(rows, list) or len(rows) < 2
            or not all(isinstance(r, list) and len(r) == 2 for r in rows)):
        fail("rows", "must be a list of at least two [u, raise] pairs")
    try:
        table = [(float(u), float(v)) for u, v in rows]
    except (TypeError, ValueError):
        fail("rows", "must hold numbers")
    if any(b[0] <= a[0] for a, b in zip(table, table[1:])):
        fail("rows", "u must increase strictly")
    ratio = doc["crossing_ratio"]
    if not isinstance(ratio, (int, float)) or isinstance(ratio, bool) or ratio <= 0:
        fail("crossing_ratio", "must be a positive number")
    _WING_TABLE_RATIOS[name] = float(ratio)
    return table


# -- default tables (U unless marked) ------------------------------------------

#: Switch-rail height reduction [m] against top width [m] (U).  Load transfer
#: from stock to switch rail should start at 15..20 mm and complete by
#: 40..50 mm top width (U rule of thumb; no table of height reductions was
#: found); a too small reduction makes the transfer early and abrupt (V as
#: cited, [Tongji2020]).  Shape: 23 mm at the tip (U, common 60 kg/m designs),
#: falling to 0 at 50 mm; with it a centred S1002 wheelset on upright 60E1
#: moves onto the switch rail at about 34 mm top width, at 32 mm when shifted
#: 4 mm toward the switch rail (C, this model, tests/turnout/test_sections.py).
DEFAULT_SWITCH_HEIGHT_REDUCTION: Table = [
    (0.000, 0.023), (0.005, 0.014), (0.010, 0.008), (0.020, 0.0035),
    (0.030, 0.0012), (0.040, 0.0003), (0.050, 0.000)]

#: Nose height reduction [m] against nose width (distance between the two
#: running edges at 14 mm depth) [m] (U), applied on top of the natural shape
#: of the two intersecting heads (which is already about 2 mm low at 12 mm
#: width).  Chosen so that a centred S1002 wheelset moves from the wing rail
#: onto the nose at about 22 mm nose width (20 mm when shifted 4 mm toward
#: the nose; C, this model), inside the 19..42 mm ramp of the UK crossing
#: (C from the slices `uk_crossing.slcs` [CONTACT2025]: nose top 12.2 mm below
#: the top-of-rail plane at the tip, the wing raised 3.35 mm).
DEFAULT_NOSE_HEIGHT_REDUCTION: Table = [
    (0.000, 0.0060), (0.012, 0.0040), (0.020, 0.0025), (0.030, 0.0013),
    (0.042, 0.0006), (0.060, 0.0002), (0.080, 0.0000)]

#: Height reduction [m] of a movable nose against its width [m] (U: shape;
#: C: the rule behind it).  A movable nose lies against the wing rail of the
#: set route, so the wheel rolls from the wing rail onto the nose without a
#: flangeway to cross ([Swingnose-Wiki]: the gap of the fixed V-crossing is
#: eliminated and the wheels are supported on their treads the whole way; no
#: dimensions given); but the wing rail's gauge corner drops away at 1:n as
#: the wing bends off, and a nose still lowered there lets the wheel fall: at
#: 200 km/h it cannot follow and flies (measured with the fixed-nose shape of
#: the ``cn_no12_movable`` entry, the turnout of [Chen-WheelDiameter]: airborne
#: at nose tip + 0.5 m, landing at 1.4..2.5 MN).
#: The two-head shape of a narrow nose is itself 2..4 mm low, so little
#: extra lowering is needed: ``h = 1 mm`` at the 12 mm tip, decaying as
#: ``exp(-(w - 12 mm) / 15 mm)`` to 0 at 80 mm (shifted to end at 0).  The
#: 15 mm decay keeps the wheel's path over the nose, once on it, bending down
#: by at most V^2 kappa = 32 m/s^2 at 200 km/h (C, this model,
#: tests/turnout/test_edges.py), far below what its static load can follow.
DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION: Table = [(0.0, 0.001)] + [
    (w * 1e-3, round(0.001 * (math.exp(-(w - 12) / 15.0) - math.exp(-68 / 15.0))
                     / (1.0 - math.exp(-68 / 15.0)), 8)) for w in range(12, 81, 2)]

#: Extra opening of the check-rail flangeway [m] against the distance from the
#: check-rail centre [m] for the UK crossing (C, measured from its slices
#: `uk_crossing.slcs` [CONTACT2025]: 41.0 mm over |u| <= 0.6 m, 43.4 mm at
#: 1.9 m, 47.7 mm at 2.2 m, 66 mm at the ends of a 5.7 m check rail).  Scaled
#: to the check-rail length of a design.
UK_CHECK_FLARE: Table = [(0.0, 0.0), (0.6, 0.0), (1.9, 0.0024), (2.2, 0.0067), (2.85, 0.025)]
UK_CHECK_HALF_LENGTH = 2.85

#: Wing-rail raise [m] against distance from the theoretical crossing point
#: [m] of the UK crossing (C, measured from its slices
#: `uk_crossing.slcs` [CONTACT2025]: 1.6 mm from
#: u = -0.64 m, 3.35 mm between u = 0.01 and 0.62 m, level again by 2.0 m),
#: for a 1:9.25 crossing; available as ``wing_raise="uk"`` (scaled by n/9.25).
#: Kept as data: ``tables/uk_wing_raise.json``.
UK_WING_RAISE: Table = _wing_table_file("uk_wing_raise")
UK_CROSSING_RATIO = _WING_TABLE_RATIOS["uk_wing_raise"]

#: Wing-rail raise [m] of a movable nose against the distance from the theoretical
#: crossing point [m] (C, this model, for a 1:12 crossing with a 12 mm nose tip and
#: CN60 heads; available as ``wing_raise="movable"``, scaled along u by n/12).
#: A movable nose closes the flangeway beside the set route's wing rail, but that
#: wing's running edge still recedes toward the field side at about 1:n from where
#: the V is -12 mm wide, and the wheel's contact on it moves outward onto the lower
#: part of its coned tread: a centred S1002 wheelset (radius 0.43 m) fell 0.33 mm
#: before the nose carried it, and the narrow nose's own two-head top
#: (:func:`simcore.turnout.sections.nose_outline`, no height reduction) reaches the
#: running level only at about 48 mm of width, so a lower nose alone cannot remove
#: the fall (0.27 mm left with none).  The wing is raised by twice the centre's
#: fall on the wing alone (the wheelset rests on both rails), so that the centred
#: wheel stays level on the wing until the unlowered nose reaches the running level
#: (u = 0.566 m, 48 mm width, where [Chen-WheelDiameter] §5.2 reports its LMA
#: wheels moving onto the nose, V; raise 1.57 mm there); past it the raise's slope
#: runs down to zero over 0.2 m, the raise (2.10 mm) is held for 0.2 m and faded out
#: over 1.0 m (the wheel is then on the nose, the wing below it).  Derived by
#: ``benchmarks/movable_wing_raise.py``
#: (the trace principle of [Chen-WheelDiameter] §3.1 applied to design, with the
#: model's stand-in wheel, not a manufacturer's drawing: U as a real crossing's
#: heights).  Raising wing rails is the practice of fixed crossings too (the UK
#: crossing's 3.35 mm, :data:`UK_WING_RAISE`, C from its slices [CONTACT2025]).
#: Kept as data: ``tables/movable_wing_raise.json``.
MOVABLE_WING_RAISE: Table = _wing_table_file("movable_wing_raise")
MOVABLE_WING_RAISE_RATIO = _WING_TABLE_RATIOS["movable_wing_raise"]


class MeasuredSection(BaseModel):
    """A measured (e.g. worn) cross-section of one physical rail at one position.

    It replaces the nominal shape of that rail there (as the measured worn
    switch-rail profiles at seven positions of [CN60-WornTurnout]).  Between measured positions of
    the same rail the shape is interpolated feature-aligned; over
    ``blend_length`` before the first and after the last it blends into the
    nominal shape.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    rail: str = Field(..., description="Physical rail id, one of RAIL_IDS.")
    x: float = Field(..., description="Position [m]: distance along the rail's alignment from "
                     "the actual switch toe of that route.", ge=-200.0, le=500.0)
    profile: ProfileSpec = Field(..., description="The measured profile: y [m] from the rail's "
                                 "gauge line toward its field side, z [m] up from the "
                                 "top-of-rail plane (plus gauge_y).")
    gauge_y: float = Field(0.0, description="y [m] of the rail's gauge line in the profile's "
                           "frame.", ge=-0.2, le=0.2)

    @field_validator("rail")
    @classmethod
    def _rail(cls, v):
        if v not in RAIL_IDS:
            raise ValueError(f"unknown rail {v!r}; valid: {', '.join(RAIL_IDS)}")
        return v


class StiffnessZone(BaseModel):
    """A support-stiffness factor on some rails over a stretch ([Doulgerakis2013] case 3)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    rail: str | None = Field(None, description="Physical rail id or part name "
                             "(e.g. 'switch'); None: every rail.")
    x_start: float = Field(-1e4, description="Start [m], distance from the switch toe.")
    x_end: float = Field(1e4, description="End [m], distance from the switch toe.")
    factor: float = Field(..., gt=0.0, le=10.0, description="Multiplies the support "
                          "stiffness under those rails [-].")

    @model_validator(mode="after")
    def _order(self):
        if self.x_end <= self.x_start:
            raise ValueError("x_end must be larger than x_start")
        if self.rail is not None and self.rail not in RAIL_IDS + PART_NAMES:
            raise ValueError(f"unknown rail or part {self.rail!r}; valid: "
                             f"{', '.join(RAIL_IDS + PART_NAMES)}")
        return self


class TurnoutDesign(BaseModel):
    """All parameters of a parametric turnout (SI units)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field("turnout", description="Name of the design.", max_length=120)

    # -- layout ---------------------------------------------------------------
    rail: str = _f("60E1", "-", "V UIC60 in [Doulgerakis2013], CN60 in [CN60-WornTurnout]; "
                   "U otherwise",
                   "Rail head of every rail (simcore.profiles.standard.rails names).")
    gauge: float = _f(1.435, "m", "V (standard gauge, [EN13848])",
                      "Nominal track gauge, 14 mm below the top of rail.", ge=0.9, le=1.8)
    lead_radius: float = _f(..., "m", "V the studies' turnouts: 190 m [VAMPIRE-Turnout], "
                            "760 m [Doulgerakis2013], 350 m [CN60-WornTurnout], 180 m "
                            "[AALRT-Crossing]",
                            "Centreline radius R of the lead curve.", ge=20.0, le=1e5)
    crossing_ratio: float = _f(..., "-", "V the studies' turnouts: 1:9 [VAMPIRE-Turnout], "
                               "1:15 [Doulgerakis2013], 1:12 [CN60-WornTurnout]",
                               "n of the crossing angle 1:n (alpha = atan(1/n)).",
                               ge=4.0, le=80.0)
    inclination: float | str = _f(0.0, "rad or '1:n'",
                                  "V no inclination in the UIC60 turnout of "
                                  "[Doulgerakis2013]; U others",
                                  "Rail inclination of stock, switch, closure and plain rails "
                                  "(crossing parts stay upright).")
    approach_length: float = _f(30.0, "m", "V 30 m before the 1:9 R190 turnout of "
                                "[VAMPIRE-Turnout]",
                                "Plain track before the turnout start.", ge=0.0, le=1e4)
    exit_length: float = _f(30.0, "m", "U (the 120 m model of [VAMPIRE-Turnout] = 30 + 26.3 "
                            "+ 63.7)",
                            "Plain track after the crossing end.", ge=0.0, le=1e4)
    front_length: float = _f(0.0, "m", "U; C for the crossover of [AALRT-Crossing] (13.839 m "
                             "- R tan(alpha/2))",
                             "From the turnout start (stock-rail joint) to the tangent "
                             "point TP.", ge=0.0, le=50.0)
    crossing_heel_length: float = _f(3.0, "m", "U; C for [VAMPIRE-Turnout] (26.3 - 23.48) and "
                                     "[AALRT-Crossing]",
                                     "From the theoretical crossing point to the crossing "
                                     "end (heel).", ge=0.5, le=50.0)
    gauge_widening: float = _f(0.0, "m", "U (none in the designs of the published studies)",
                               "Gauge widening on the diverging route over the lead curve.",
                               ge=0.0, le=0.05)
    gauge_widening_ramp: float = _f(3.0, "m", "U",
                                    "Length of the linear run-in/out of the gauge widening, "
                                    "inside the lead curve.", ge=0.0, le=50.0)

    # -- switch ---------------------------------------------------------------
    switch_tip_width: float = _f(0.002, "m", "U",
                                 "Top width at the actual switch toe: the switch rail starts "
                                 "where the gauge lines are this far apart; before it the "
                                 "stock rail guides.", ge=1e-4, le=0.02)
    heel_spread: float = _f(0.140, "m", "U",
                            "Gauge-line offset at the switch heel (defines the heel when "
                            "switch_length is None).", ge=0.08, le=0.5)
    switch_length: float | None = _f(None, "m", "U",
                                     "Switch-rail length from the actual toe to the heel; "
                                     "None: from heel_spread.", ge=1.0, le=80.0)
    toe_opening: float = _f(0.160, "m", "U (typical 60 kg/m flexible switch)",
                            "Lateral opening of the open switch rail at the toe; it closes "
                            "to 0 at the heel as a cantilever (3u^2 - u^3)/2, but never "
                            "below open_flangeway_min of clear passage.",
                            ge=0.05, le=0.3)
    open_flangeway_min: float = _f(0.050, "m", "U; a new S1002 wheelset (1360 mm back to "
                                   "back, 32.5 mm flange) with the opposite wheel in flange "
                                   "contact needs 1435 - 1360 - 32.5 = 42.5 mm, plus margin",
                                   "Least clear distance between a stock rail's gauge face and "
                                   "the back of the open switch rail beside it (free wheel "
                                   "passage); the opening grows where the cantilever shape "
                                   "would give less.", ge=0.0, le=0.2)
    switch_height_reduction: Table = _f(DEFAULT_SWITCH_HEIGHT_REDUCTION, "m vs m",
                                        "U (shape); C: a centred S1002 wheelset moves onto "
                                        "the switch rail at ~34 mm top width, inside the "
                                        "15..50 mm rule of thumb (U)",
                                        "Height reduction of the switch rail below the stock "
                                        "rail against its top width.")
    switch_support_stiffness_factor: float = _f(1.0, "-", "U; [Doulgerakis2013] case 3 uses a "
                                                "reduced "
                                                "switch-rail stiffness",
                                                "Support stiffness factor under switch rails.",
                                                gt=0.0, le=10.0)

    # -- crossing ---------------------------------------------------------------
    crossing_type: Literal["fixed", "movable"] = _f(
        "fixed", "-", "V movable nose in [Chen-WheelDiameter]; fixed elsewhere",
        "Fixed crossing (nose, two flangeways, check rails) or movable nose "
        "(the nose closes against the wing rail of the set route: no flangeway there, "
        "no check rails).")
    nose_tip_width: float = _f(0.012, "m", "U; UK crossing 11..15 mm (C, from the UK crossing "
                               "slices `uk_crossing.slcs` [CONTACT2025], [Vollebregt2023])",
                               "Nose width (between the running edges) at the actual nose "
                               "tip.", ge=0.003, le=0.05)
    nose_height_reduction: Table | None = _f(
        None, "m vs m", "U (shape); C: fixed: a centred S1002 wheelset moves onto the nose "
        "at ~22 mm width, inside the 19..42 mm ramp of the UK crossing slices (C); movable: almost "
        "level by 30 mm width, before the wing rail's gauge corner drops away",
        "Nose lowering below the running-rail top against nose width, on top of the "
        "two-head shape; None: DEFAULT_NOSE_HEIGHT_REDUCTION for a fixed crossing, "
        "DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION for a movable nose.")
    nose_top_radius: float | None = _f(
        None, "m", "U (no nose drawing); bounded by the gauge-corner radius of the head "
        "[EN13674]", "Radius of the fillet that rounds the nose's ridge (where the two heads' "
        "gauge halves meet below the crown); None: 0.8 x the head's smallest radius (10.4 mm "
        "for a 13 mm gauge corner).  A fixed nose narrower than the knee of that fillet's "
        "lowering (27-30 mm) gets a planed crown of this radius with 6.5 mm corners "
        "(sections.nose_crown); a narrow movable nose the radius that lowers its top by "
        "the knee's tangent.",
        ge=0.001, le=0.012)
    nose_wear_blend_length: float = _f(
        1.0, "m", "U", "A worn nose (nose_extra_lowering) returns to the running level "
        "linearly over this length before the crossing end, so that it meets the leg rails "
        "without a step.", ge=0.05, le=10.0)
    nose_shift: float = _f(0.0, "m", "worn-nose case of [Doulgerakis2013] (nose profiles delayed)",
                           "Worn/displaced nose: the nose (tip and height) appears this much "
                           "later along the track.", ge=-1.0, le=2.0)
    nose_extra_lowering: float = _f(0.0, "m", "[Doulgerakis2013] (worn nose 2..3 mm lower)",
                                    "Extra lowering of the nose from its tip, blended out over "
                                    "nose_wear_blend_length before the crossing end.",
                                    ge=0.0, le=0.02)
    wing_flangeway: float = _f(0.046, "m", "U; 41..46 mm (U rule of thumb), Chinese guard-back "
                               "<= 1348 mm with check_flangeway (V)",
                               "Flangeway between nose and wing rail (14 mm depth).",
                               ge=0.030, le=0.080)
    wing_raise: Table | Literal["uk", "movable"] = _f(
        [], "m vs m", "U (none); 'uk': C from the UK crossing slices `uk_crossing.slcs` "
        "[CONTACT2025]; 'movable': C, this model (MOVABLE_WING_RAISE)",
        "Wing-rail raise against distance from the theoretical crossing point; 'movable' "
        "keeps a centred wheel level on a movable nose's receding wing rail until the "
        "nose carries it.")
    wing_end_width: float = _f(0.120, "m", "U",
                               "The wing rails end where the crossing V is this wide.",
                               ge=0.06, le=0.4)
    wing_end_flare: float = _f(0.020, "m", "U",
                               "Extra flangeway opening at the wing-rail ends (guides "
                               "flanges in trailing moves).", ge=0.0, le=0.06)
    wing_end_flare_length: float = _f(0.5, "m", "U",
                                      "Length of the wing-rail end flare.", ge=0.05, le=3.0)

    # -- check rails ------------------------------------------------------------
    check_rails: bool | None = _f(None, "-", "U; None: True for fixed, False for movable "
                                  "crossings ([AALRT-Crossing] names check rails)",
                                  "Whether there are check rails opposite the crossing.")
    check_flangeway: float = _f(0.042, "m", "U; 41.0 mm UK (V), check gauge >= 1391 mm (V "
                                "Chinese rules, [Tongji2020])",
                                "Check-rail flangeway (14 mm depth) over the middle of the "
                                "check rail.", ge=0.030, le=0.080)
    check_flare: Table = _f(UK_CHECK_FLARE, "m vs m", "C from the UK crossing slices "
                            "`uk_crossing.slcs` [CONTACT2025], scaled to the check-rail length",
                            "Extra check flangeway against distance from the check-rail "
                            "centre, for a 5.7 m check rail.")
    check_rail_length: float | None = _f(None, "m", "C from V: 5.7 m UK check rail scaled by "
                                         "n/9.25",
                                         "Check-rail length; None: 5.7 m x n / 9.25.",
                                         ge=1.0, le=30.0)
    check_rail_offset: float = _f(0.0, "m", "U (UK: centred 0.05 m before the TCP)",
                                  "Check-rail centre relative to the theoretical crossing "
                                  "point, positive toward the crossing end.", ge=-10.0,
                                  le=10.0)
    check_rail_height: float = _f(0.0, "m", "V UK ('top level with the running rail'); U "
                                  "others",
                                  "Check-rail top above the running-rail top.", ge=-0.03,
                                  le=0.08)

    # -- modifications ----------------------------------------------------------
    measured_sections: list[MeasuredSection] = _f(
        [], "-", "[CN60-WornTurnout] (measured worn switch rails)",
        "Measured rail sections that replace nominal ones.")
    measured_blend_length: float = _f(0.5, "m", "U",
                                      "Blend length between nominal and measured shape at the "
                                      "ends of a measured stretch.", ge=0.0, le=10.0)
    support_stiffness: list[StiffnessZone] = _f(
        [], "-", "[Doulgerakis2013] (reduced switch-rail stiffness)",
        "Support-stiffness factors on rails over stretches.")

    @field_validator("rail")
    @classmethod
    def _rail_name(cls, v):
        try:
            return canonical_rail_name(v)
        except ProfileError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("inclination")
    @classmethod
    def _incl(cls, v):
        try:
            return parse_inclination(v)
        except ProfileError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("switch_height_reduction", "nose_height_reduction", "check_flare")
    @classmethod
    def _table(cls, v):
        if v is None:
            return v
        return _check_table(v, nonneg=True)

    @field_validator("wing_raise")
    @classmethod
    def _wing_table(cls, v):
        if isinstance(v, str):
            return v
        return _check_table(v, nonneg=False, allow_empty=True)

    # -- derived quantities -------------------------------------------------------

    @property
    def alpha(self) -> float:
        """Crossing angle [rad]."""
        return math.atan(1.0 / self.crossing_ratio)

    @property
    def has_check_rails(self) -> bool:
        if self.check_rails is None:
            return self.crossing_type == "fixed"
        return bool(self.check_rails)

    @property
    def check_length(self) -> float:
        """Check-rail length [m] (C from the UK 5.7 m, scaled by n / 9.25)."""
        if self.check_rail_length is not None:
            return self.check_rail_length
        return 2.0 * UK_CHECK_HALF_LENGTH * self.crossing_ratio / UK_CROSSING_RATIO

    @property
    def nose_height_table(self) -> Table:
        """The nose height reduction in use (the default of the crossing type when
        ``nose_height_reduction`` is None)."""
        if self.nose_height_reduction is not None:
            return list(self.nose_height_reduction)
        if self.crossing_type == "movable":
            return list(DEFAULT_MOVABLE_NOSE_HEIGHT_REDUCTION)
        return list(DEFAULT_NOSE_HEIGHT_REDUCTION)

    def wing_raise_table(self) -> Table:
        if self.wing_raise == "uk":
            k = self.crossing_ratio / UK_CROSSING_RATIO
            return [(u * k, dz) for u, dz in UK_WING_RAISE]
        if self.wing_raise == "movable":
            k = self.crossing_ratio / MOVABLE_WING_RAISE_RATIO
            return [(u * k, dz) for u, dz in MOVABLE_WING_RAISE]
        return list(self.wing_raise)

    def with_overrides(self, **overrides) -> TurnoutDesign:
        """A copy with some parameters changed (validated; unknown names are an error)."""
        unknown = sorted(set(overrides) - set(type(self).model_fields))
        if unknown:
            raise TurnoutError(f"unknown turnout parameter(s) {', '.join(unknown)}; valid: "
                               f"{', '.join(type(self).model_fields)}")
        data = self.model_dump()
        data.update(overrides)
        return design_from_dict(data)


def design_from_dict(data: dict) -> TurnoutDesign:
    """Validate ``data`` into a :class:`TurnoutDesign`; :class:`TurnoutError` if invalid."""
    from pydantic import ValidationError

    try:
        return TurnoutDesign.model_validate(data)
    except ValidationError as exc:
        msgs = []
        for e in exc.errors():
            loc = ".".join(str(p) for p in e["loc"])
            msgs.append(f"{loc}: {e['msg']}")
        raise TurnoutError("invalid turnout design: " + "; ".join(msgs)) from None


def _check_table(v, *, nonneg: bool, allow_empty: bool = False):
    rows = [tuple(float(a) for a in r) for r in v]
    if not rows and not allow_empty:
        raise ValueError("a table needs at least one [x, value] row")
    for r in rows:
        if len(r) != 2 or not all(math.isfinite(a) for a in r):
            raise ValueError("table rows must be [x, value] pairs of finite numbers")
        if nonneg and r[1] < 0:
            raise ValueError("table values must be >= 0")
        if abs(r[1]) > 0.1:
            raise ValueError(f"table value {r[1]} m is implausibly large (> 0.1 m); "
                             "give metres, not millimetres")
    xs = [r[0] for r in rows]
    if any(b <= a for a, b in itertools.pairwise(xs)):
        raise ValueError("table x values must be strictly increasing")
    return rows


def table_function(table):
    """A piecewise-linear function of a table ``[(x, v), ...]`` (constant
    outside; zero for an empty table)."""
    if not table:
        return lambda x: np.zeros_like(np.asarray(x, dtype=float)) + 0.0
    xs = np.array([r[0] for r in table], dtype=float)
    vs = np.array([r[1] for r in table], dtype=float)
    return lambda x: np.interp(x, xs, vs)


def smooth_table_function(table):
    """A monotone C1 function through a table ``[(x, v), ...]`` (PCHIP, Fritsch and
    Carlson's monotone cubic Hermite interpolation, as ``scipy.interpolate.
    PchipInterpolator``; constant outside; zero for an empty table).

    Used for a fixed nose's height reduction against its width: the piecewise-linear
    form bends the nose top at every knot, and along a 1:n nose a slope change of
    ``dv`` [m/m] is a kink of ``dv / n`` in the path of a wheel on the nose (the
    default table's 20 and 30 mm knots: 7.5 and 6.9 mrad along the 1:9 nose, a convex
    bend a wheel at 30-50 km/h cannot follow)."""
    if not table:
        return lambda x: np.zeros_like(np.asarray(x, dtype=float)) + 0.0
    xs = np.array([r[0] for r in table], dtype=float)
    vs = np.array([r[1] for r in table], dtype=float)
    if len(xs) < 3:
        return lambda x: np.interp(x, xs, vs)
    from scipy.interpolate import PchipInterpolator

    f = PchipInterpolator(xs, vs, extrapolate=False)
    return lambda x: f(np.clip(np.asarray(x, dtype=float), xs[0], xs[-1]))


def open_switch_offset(xi, toe_opening: float):
    """Lateral opening [m] of an open switch rail.

    Parameters
    ----------
    xi : array_like [-]
        Position from the actual toe (0) to the heel (1).
    toe_opening : float [m]

    Returns
    -------
    numpy.ndarray [m]
        ``toe_opening (3 u^2 - u^3) / 2`` with ``u = 1 - xi``: the deflection
        of a cantilever fixed at the heel and loaded at the toe (U: flexible
        switch; the switch rail is assumed straight-bending, not pivoting).
    """
    u = 1.0 - np.clip(np.asarray(xi, dtype=float), 0.0, 1.0)
    return toe_opening * (3.0 * u * u - u ** 3) / 2.0


def parameter_table() -> list[dict]:
    """Every design parameter: name, unit, default, source, description."""
    out = []
    for name, f in TurnoutDesign.model_fields.items():
        extra = f.json_schema_extra or {}
        default = None if f.is_required() else f.get_default(call_default_factory=True)
        out.append({"name": name, "unit": extra.get("unit", "-"), "default": default,
                    "source": extra.get("source", ""), "description": f.description or "",
                    "required": f.is_required()})
    return out
