"""One route through a turnout, as the contact search and the dynamics see it.

:class:`RouteGeometry` is the query interface of the turnout layer:

* ``section(s) -> simcore.contact.wheelset.Track``: the rails of both sides at
  route coordinate ``s``, in the side frames of :mod:`simcore.contact.wheelset`
  (``Y`` outward from the route centreline, ``Z`` up from the top-of-rail
  plane, the route's gauge line at ``Y = gauge/2``), cached by ``s``;
* ``curvature(s)``, ``gauge(s)``, ``key_points``, ``length``,
  ``suggested_positions()``.

Hand and direction
    Every geometry is computed for the *base* case, a right-hand turnout run
    facing.  A left-hand turnout is the mirror image (plan ``y -> -y``): in
    side frames (always outward) mirroring only swaps the two sides, and
    flips the sign of the curvature.  Running trailing is the route run
    backwards: ``s_base = length - s``, the vehicle's left is the base right
    (sides swapped) and the signed curvature flips.  So a section is the base
    section at ``s_base`` with the sides swapped when exactly one of
    "left-hand" and "trailing" holds; the rails (and their profiles) are the
    same objects.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Literal

import numpy as np

from simcore.contact.wheelset import RailPart, Track, TrackSide
from simcore.turnout.errors import TurnoutError

Hand = Literal["right", "left"]
Direction = Literal["facing", "trailing"]

#: Sections are cached by ``s`` rounded to this [m].
SECTION_KEY_RESOLUTION = 1e-6
#: Largest number of cached base sections per geometry.
SECTION_CACHE_SIZE = 4096
#: The section refinement (:meth:`RouteGeometry.suggested_positions`) checks
#: the route from this far [m] before its first key point (other than the
#: model's ends) to this far past its last: the rails are plain beyond.
REFINE_MARGIN = 2.0


class BaseSections:
    """Base-case (right-hand, facing) geometry of one route: override
    :meth:`_build_section` and provide ``length``, ``gauge_nominal``,
    :meth:`base_curvature`, :meth:`base_gauge`, :meth:`base_key_points`."""

    length: float
    gauge_nominal: float

    def __init__(self):
        self._cache: OrderedDict = OrderedDict()

    def base_section(self, s: float) -> tuple[tuple[RailPart, ...], tuple[RailPart, ...]]:
        key = round(float(s) / SECTION_KEY_RESOLUTION)
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        left, right = self._build_section(key * SECTION_KEY_RESOLUTION)
        if not left or not right:
            raise TurnoutError(f"internal error: empty section side at s = {s:.4f} m")
        val = (tuple(left), tuple(right))
        self._cache[key] = val
        if len(self._cache) > SECTION_CACHE_SIZE:
            self._cache.popitem(last=False)
        return val

    def _build_section(self, s: float):  # pragma: no cover - abstract
        raise NotImplementedError

    def base_curvature(self, s):  # pragma: no cover - abstract
        raise NotImplementedError

    def base_gauge(self, s):  # pragma: no cover - abstract
        raise NotImplementedError

    def base_key_points(self) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def base_suggested_positions(self, max_step: float) -> np.ndarray:
        n = max(2, int(np.ceil(self.length / max_step)) + 1)
        return np.linspace(0.0, self.length, n)

    def base_plan(self, s):
        """Plan ``(x, y)`` [m] of the route centreline (base case)."""
        s = np.asarray(s, dtype=float)
        return s.copy(), np.zeros_like(s)


class RouteGeometry:
    """A route of a turnout in one hand and direction of travel.

    Parameters
    ----------
    base : BaseSections
        The right-hand, facing geometry of the route.
    name : str
        Turnout name.
    route : str
        ``"through"``, ``"diverging"`` (or ``"crossover"``).
    hand : {"right", "left"}
        Right-hand: the diverging route curves to the right in the facing
        direction.
    direction : {"facing", "trailing"}
        Facing: from the switch toward the crossing.
    description : dict, optional
        Metadata (design parameters, simplifications) for result records.
    """

    def __init__(self, base: BaseSections, *, name: str, route: str, hand: Hand = "right",
                 direction: Direction = "facing", description: dict | None = None):
        if hand not in ("right", "left"):
            raise TurnoutError(f"hand must be 'right' or 'left', not {hand!r}")
        if direction not in ("facing", "trailing"):
            raise TurnoutError(f"direction must be 'facing' or 'trailing', not {direction!r}")
        self.base = base
        self.name = name
        self.route = route
        self.hand = hand
        self.direction = direction
        self.description = dict(description or {})

    # -- coordinates ----------------------------------------------------------------

    @property
    def length(self) -> float:
        """Model length along this route [m]."""
        return float(self.base.length)

    @property
    def gauge_nominal(self) -> float:
        return float(self.base.gauge_nominal)

    @property
    def swapped(self) -> bool:
        """True when the vehicle's left side is the base right side."""
        return (self.hand == "left") != (self.direction == "trailing")

    def to_base(self, s):
        """Base (facing) coordinate of route coordinate ``s`` [m]."""
        s = np.asarray(s, dtype=float)
        return self.length - s if self.direction == "trailing" else s

    def _check_s(self, s: float) -> float:
        s = float(s)
        if not np.isfinite(s):
            raise TurnoutError(f"route position must be a finite number, not {s!r}")
        tol = 1e-6
        if s < -tol or s > self.length + tol:
            raise TurnoutError(f"route position s = {s:.4f} m is outside the model "
                               f"0 .. {self.length:.3f} m")
        return min(max(s, 0.0), self.length)

    # -- queries -------------------------------------------------------------------

    def section(self, s: float) -> Track:
        """The rails of both sides at ``s`` [m], in the side frames.

        Returns
        -------
        simcore.contact.wheelset.Track
            ``left`` and ``right`` :class:`~simcore.contact.wheelset.TrackSide`
            with the parts ordered from the track centre outward; ``gauge``
            the design gauge at ``s``.

        Raises
        ------
        TurnoutError
            For ``s`` outside ``0 .. length``.
        """
        s = self._check_s(s)
        sb = float(self.to_base(s))
        left, right = self.base.base_section(sb)
        if self.swapped:
            left, right = right, left
        return Track(TrackSide(left), TrackSide(right), float(self.base.base_gauge(sb)))

    def curvature(self, s) -> np.ndarray:
        """Signed curvature of the route centreline [1/m] at ``s``: positive
        when the route turns left in the direction of travel."""
        k = np.asarray(self.base.base_curvature(self.to_base(s)), dtype=float)
        sign = (-1.0 if self.hand == "left" else 1.0) * (-1.0 if self.direction == "trailing"
                                                         else 1.0)
        return sign * k

    def gauge(self, s) -> np.ndarray:
        """Design track gauge [m] at ``s`` (14 mm below the top of rail)."""
        return np.asarray(self.base.base_gauge(self.to_base(s)), dtype=float)

    @property
    def key_points(self) -> dict[str, float]:
        """Named positions [m] in this route's coordinate, ordered by ``s``."""
        kp = self.base.base_key_points()
        if self.direction == "trailing":
            kp = {k: self.length - v for k, v in kp.items()}
        return dict(sorted(kp.items(), key=lambda kv: kv[1]))

    def suggested_positions(self, max_step: float = 1.0, refine: bool = False) -> np.ndarray:
        """Positions [m] at which to tabulate contact: at most ``max_step`` apart,
        dense where the design says the rails change quickly (switch toe to full
        switch width, knuckle to nose); increasing, within ``0..length``.

        With ``refine``, also refined from the geometry
        (:func:`simcore.turnout.placement.refine_positions`) until the linear
        interpolation between neighbouring sections is within 0.05 mm of the rails
        or the interval is 0.02 m short, in either direction of travel (a rail that
        begins or ends, such as a switch-rail tip, is faded over the interval its
        neighbours' geometry leaves); computed once per base geometry and
        ``max_step``.  Not the default: it removes the table artefact at a trailing
        switch toe but makes the facing two-point contact's filtered peaks
        step-sensitive (docs/turnout-pass.md, "Where the table sections are")."""
        if not refine:
            return self.design_positions(max_step)
        sb = self.refined_base_positions(max_step)
        s = self.to_base(sb)
        return np.unique(np.clip(s, 0.0, self.length))

    def design_positions(self, max_step: float = 1.0) -> np.ndarray:
        """:meth:`suggested_positions` without the refinement from the geometry: the
        design's own rule, cheap (no section is built); the refinement adds about
        a few (1:9 R190 diverging 279 -> 286 sections, 1:15 diverging 356 -> 359, seed-004
        crossover 563 -> 573; docs/turnout-pass.md)."""
        sb = np.asarray(self.base.base_suggested_positions(max_step), dtype=float)
        return np.unique(np.clip(self.to_base(sb), 0.0, self.length))

    def refined_base_positions(self, max_step: float) -> np.ndarray:
        """The refined :meth:`suggested_positions` in base (facing) coordinates [m]."""
        from simcore.turnout.placement import refine_positions

        memo = self.base.__dict__.setdefault("_refined_positions", {})
        key = round(float(max_step), 9)
        if key not in memo:
            sb = np.asarray(self.base.base_suggested_positions(max_step), dtype=float)
            kp = [v for k, v in self.base.base_key_points().items()
                  if k not in ("model_start", "model_end")]
            lo = min(kp) - REFINE_MARGIN if kp else None
            hi = max(kp) + REFINE_MARGIN if kp else None

            def base_track(x: float) -> Track:
                left, right = self.base.base_section(x)
                return Track(TrackSide(left), TrackSide(right), float(self.base.base_gauge(x)))

            memo[key] = refine_positions(base_track, sb, 0.5 * self.gauge_nominal, lo=lo, hi=hi)
        return memo[key].copy()

    def plan(self, s):
        """Plan position ``(x, y)`` [m] of the route centreline at ``s`` in the
        turnout's plan frame of this hand (for drawings)."""
        x, y = self.base.base_plan(self.to_base(s))
        if self.hand == "left":
            y = -np.asarray(y)
        return x, y

    def __repr__(self):
        return (f"RouteGeometry({self.name!r}, route={self.route!r}, hand={self.hand!r}, "
                f"direction={self.direction!r}, length={self.length:.3f} m)")
