"""Contact tables along a route: rigid contact geometry over (s, y).

A route (plain track or a turnout route) gives a track cross-section at any
distance ``s`` (:meth:`section`).  For each section position of the route's
sampling the rigid contact geometry is tabulated over the lateral shift ``y``
(:mod:`simcore.contact.tables`), with per-candidate Hertz constants (from
the transverse curvatures averaged over the patch width,
:func:`_patch_lateral_curvature`), so that the time integration only
interpolates: at (s, y) it blends the two neighbouring sections' candidates,
matching candidates of the same rail (by name) whose wheel positions agree within
:data:`simcore.contact.tables.JUMP_TOLERANCE`; a candidate present on one
side only (a rail that begins, a contact that jumps) is taken from the
nearer section.  Identical sections (plain track before and after a
turnout) are computed once.

The layout is flat arrays for the numba kernels, stored once per distinct
section: ``sec`` (Ns,) gives each section's row, ``fields`` has shape
(2 sides, Nu rows, Ny, K, NFIELD) with the field indices below, ``part``
(2, Nu, Ny, K) holds the index of the rail name in ``part_names[side]`` (-1
for an empty slot), and ``zc``, ``roll`` (Nu, Ny) are the rigid wheelset's
height and roll.

Tables are cached on disk by an input hash (:func:`table_key`).  A build runs
its distinct sections in tasks of consecutive sections, in several processes
when there are cores for them (:func:`table_workers`), with the same result
as in one; given the tables of an earlier state of the route it rebuilds only
the sections whose rails changed (``build_track_tables(previous=...)``, for
the wear evolution).  The tables also keep each section's rail extents
(:func:`rail_extents`), so that drawings need not rebuild the sections.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

import simcore
from simcore.constants import STEEL_E, STEEL_NU
from simcore.contact.geometry import rigid_roll
from simcore.contact.hertz import hertz_constant, hertz_fast
from simcore.contact.tables import JUMP_TOLERANCE, build_contact_table
from simcore.contact.wheelset import Track, Wheelset
from simcore.errors import ContactError

# field indices of TrackContactTables.fields
# F_GAP holds the vertical gap with the wheelset centre at height 0 and roll 0:
# gap = F_GAP + z + F_LEVER * roll (side frame); for lateral (check-rail,
# flange-back) contacts the horizontal gap at roll 0: gap = F_GAP + F_LEVER * roll.
# F_OFFY: the lateral placement of the candidate's rail part in the side frame [m]
# (RailPart.offset_y, outward), the same for every candidate of that part in a
# section: between two sections a rail that moves against the route frame (a
# stock rail behind a switch tip, a wing rail's flare) moves by its difference
# (simcore.dynamics.kernels.lookup_faded, rail_frame_shift)
F_GAP, F_Y, F_Z, F_YW, F_YR, F_ZR, F_DELTA, F_R, F_LEVER, F_C, F_A1, F_B1, \
    F_KFAC, F_LAT, F_OFFY = range(15)
NFIELD = 15
FIELD_NAMES = ("gap", "Y", "Z", "y_wheel", "y_rail", "z_rail", "contact_angle",
               "rolling_radius", "lever", "hertz_C", "hertz_a1", "hertz_b1",
               "support_stiffness_factor", "lateral", "rail_offset_y")

#: Between two sections, contacts on the same rail whose wheel positions are
#: this far apart [m] are still blended (after the same-contact matches).
S_BLEND = 0.010

#: Floor of Hertz's lateral relative curvature B as a fraction of A: the
#: lateral semi-axis stays below about 3 times the longitudinal one (about
#: 10 mm at 100 kN).  Only near-conformal flange-root contacts reach it.
CONFORMAL_FLOOR = 0.2

#: Largest convex transverse curvature of a rail used for a Hertz patch
#: [1/m]: 1 / 5 mm.  The generated turnout rails have no convex radius below
#: 0.8 x the 13 mm gauge-corner radius [EN13674] on any running surface a
#: wheel reaches (simcore.turnout.edges, sections.nose_outline); imported
#: slices and measured sections may carry sharper kinks (a digitised corner,
#: an interpolation artefact), whose literal curvature would give a patch a
#: fraction of a millimetre wide and tens of GPa.  A real patch on such an
#: edge spreads over the neighbouring surface (non-Hertzian), so the
#: curvature is bounded here: a documented bound, not a model of the edge.
RAIL_CONVEX_CURVATURE_MAX = 1.0 / 5e-3

#: Storage type of the fields: float32 keeps 1e-10 m on millimetre gaps and
#: 5e-8 m on the contact coordinates, far below the 0.06 mm lateral grid,
#: and halves the memory of a turnout's tables.
FIELD_DTYPE = np.float32

#: Format version of cached tables (bump when the layout or the method changes).
#: 11: a wing raise lifts the closure rail too (no step of the raise at the knuckle);
#: 12: S1002 sections blended to meet in value and slope at their joins;
#: 13: Hertz constants from the transverse curvatures averaged over the patch width;
#: 14: the movable nose's wing rails raised (wing_raise "movable", cn_no12_movable);
#:     narrow fixed noses with a planed crown (sections.nose_crown);
#: 15: the fixed crossings' wing raise and nose height reduction derived by the trace
#:     principle (benchmarks/crossing_transfer.py) in the catalogue entries;
#: 16: sliced parts whose feature counts differ between two slices are interpolated
#:     on features paired by position (interpolate.match_features), not on their
#:     ends alone (no hollow between the UK crossing's slices).
TABLE_FORMAT = 16


@dataclass
class TrackContactTables:
    """Rigid contact geometry over (s, y) for one wheelset on one route."""

    s: np.ndarray            # (Ns,) section positions, increasing [m]
    y: np.ndarray            # (Ny,) uniform lateral shifts [m]
    sec: np.ndarray          # (Ns,) int32: row of each section in the arrays below
    fields: np.ndarray       # (2, Nu, Ny, K, NFIELD) FIELD_DTYPE, Nu distinct sections
    part: np.ndarray         # (2, Nu, Ny, K) int16
    zc: np.ndarray           # (Nu, Ny) [m]
    roll: np.ndarray         # (Nu, Ny) [rad]
    part_names: tuple        # (left names, right names)
    a0: float                # axle coordinate of the running circles [m]
    key: str = ""
    #: (M, 6) lateral extent of every rail part in every section, for drawings
    #: (:func:`rail_extents`); None in tables cached before it was stored
    rails: np.ndarray | None = None
    #: per distinct row, its sections' :func:`_section_signature`; the wheelset's
    #: :func:`wheelset_signature` and (E, nu): what an incremental rebuild
    #: (``build_track_tables(previous=...)``) checks before it reuses a row
    signatures: tuple | None = None
    wheel_signature: str | None = None
    material: tuple | None = None

    @property
    def n_slots(self) -> int:
        return self.fields.shape[3]

    def lookup(self, s: float, y: float, side: int):
        """Candidates of one wheel at (s, y): ``(fields (K, NFIELD), part (K,), zc, roll)``.

        ``y`` is the wheelset's lateral shift relative to that side's rail,
        in the track frame (+ left); ``side`` 0 left, 1 right.
        """
        K = self.n_slots
        out = np.full((2 * K, NFIELD), np.nan)
        part = np.full(2 * K, -1, np.int16)
        zc, roll, ok = _lookup(self.s, self.y[0], self.y[1] - self.y[0], self.fields, self.part,
                               self.sec, self.zc, self.roll, side, float(s), float(y),
                               JUMP_TOLERANCE, out, part)
        if not ok:
            raise ContactError(f"lateral shift {y * 1e3:.2f} mm at s = {s:.3f} m is outside the "
                               f"contact table ({self.y[0] * 1e3:.1f}..{self.y[-1] * 1e3:.1f} mm)")
        return out, part, zc, roll

    def save(self, path: Path) -> None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        # unique temporary name: two workers may build the same tables at once
        tmp = path.with_name(f"{path.stem}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp.npz")
        try:
            np.savez_compressed(tmp, s=self.s, y=self.y, sec=self.sec, fields=self.fields,
                                part=self.part,
                                zc=self.zc, roll=self.roll, a0=self.a0,
                                part_names=json.dumps([list(n) for n in self.part_names]),
                                key=self.key, format=TABLE_FORMAT,
                                **({} if self.rails is None else {"rails": self.rails}),
                                **({} if self.signatures is None else {
                                    "signatures": json.dumps(list(self.signatures)),
                                    "wheel_signature": self.wheel_signature,
                                    "material": np.asarray(self.material, float)}))
            tmp.replace(path)
        except BaseException:  # a full disk must not leave a partial file behind
            try:
                tmp.unlink()
            except OSError:
                pass
            raise

    @classmethod
    def load(cls, path: Path) -> "TrackContactTables":
        with np.load(path, allow_pickle=False) as d:
            if int(d["format"]) != TABLE_FORMAT:
                raise ContactError("cached contact table has an old format")
            names = tuple(tuple(n) for n in json.loads(str(d["part_names"])))
            return cls(d["s"], d["y"], d["sec"], d["fields"], d["part"], d["zc"], d["roll"], names,
                       float(d["a0"]), str(d["key"]),
                       np.asarray(d["rails"]) if "rails" in d.files else None,
                       *((tuple(json.loads(str(d["signatures"]))), str(d["wheel_signature"]),
                          tuple(float(v) for v in d["material"]))
                         if "signatures" in d.files else (None, None, None)))


#: Columns of :func:`rail_extents` rows.
RAIL_S, RAIL_SIDE, RAIL_NAME, RAIL_VERTICAL, RAIL_LO, RAIL_HI = range(6)


def rail_extents(sections, part_names) -> np.ndarray:
    """Lateral extent of every rail part of every section, for drawings (the
    rail map of :mod:`simcore.turnout.plots`), kept with the tables so that a
    figure need not rebuild the cross-sections.

    Parameters
    ----------
    sections : sequence of (s, Track)
        ``s`` [m] along the route.
    part_names : (left names, right names)
        The tables' rail names; column ``RAIL_NAME`` indexes them.

    Returns
    -------
    ndarray (M, 6)
        One row per part and section: ``s`` [m], side (0 left, 1 right), name
        index, 1 for a vertical-search part (0 lateral), and the first and
        last finite ``Y`` of the part's surface [m] (side frame, from the
        gauge line; as drawn by the rail map).
    """
    rows = []
    for s, track in sections:
        for side in (0, 1):
            for p in (track.left, track.right)[side].parts:
                ok = np.isfinite(p.surface.z)
                if not ok.any():
                    continue
                y = p.surface.y[ok]
                rows.append((float(s), side, part_names[side].index(p.name),
                             1.0 if p.search == "vertical" else 0.0, float(y[0]), float(y[-1])))
    return np.array(rows, float).reshape(-1, 6)


def _section_signature(track: Track) -> str:
    """Hash of a section's rails (surfaces and placements) to spot identical sections."""
    h = hashlib.blake2b(digest_size=16)
    for side in (track.left, track.right):
        for p in side.parts:
            h.update(p.name.encode())
            h.update(p.search.encode())
            h.update(np.array([p.rotation, p.offset_y, p.offset_z, p.support_stiffness_factor,
                               p.surface.y0, p.surface.dy]).tobytes())
            h.update(np.nan_to_num(p.surface.z, nan=-9.0).tobytes())
        h.update(b"|")
    return h.hexdigest()


def table_key(route_id: str, wheelset_id: str, y_max: float, n_y: int, material) -> str:
    """Cache key of a route's tables: route and wheel pair, grid, material, code version."""
    payload = json.dumps({"route": route_id, "wheelset": wheelset_id, "y_max": y_max,
                          "n_y": n_y, "E": material[0], "nu": material[1],
                          "format": TABLE_FORMAT, "simcore": simcore.__version__},
                         sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:32]


def wheelset_signature(wheelset: Wheelset) -> str:
    """Hash of what a wheelset's contact tables depend on: both wheels' surfaces
    and radii and the axle geometry (not the vehicle the wheelset belongs to)."""
    h = hashlib.blake2b(digest_size=16)
    for w in (wheelset.left, wheelset.right):
        s = w.surface
        h.update(np.array([s.y0, s.dy, w.radius]).tobytes())
        h.update(np.nan_to_num(s.z, nan=-9.0).tobytes())
    h.update(np.array([wheelset.flange_back_distance, wheelset.flange_back_offset]).tobytes())
    return h.hexdigest()


def table_workers() -> int:
    """Processes for a table build: ``$TW_TABLE_WORKERS`` if set, else the cores
    this process may run on."""
    env = os.environ.get("TW_TABLE_WORKERS")
    if env:
        try:
            return max(1, int(env))
        except ValueError:
            pass
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


#: Fewest sections to build before a build is spread over processes (a pool
#: costs a fork and the transfer of the results, ~0.1 s).
PARALLEL_MIN_SECTIONS = 16
#: Consecutive distinct sections per build task (each task reports progress
#: and lets a cancellation through when it ends; the first section of each
#: starts from the section before it, solved again).
PARALLEL_CHUNK = 12

#: What the forked build processes read (set just before the pool starts).
_FORK_JOB: tuple | None = None


def _build_chunk(indices, warm, guess, job=None) -> list:
    """Packed sections of ``indices`` into the job's sections (a task, run in a
    forked process or in this one), each rigid solution starting from the
    previous one's roll.  The first starts from ``guess`` (a roll per shift,
    or None), or, when ``warm`` is given, from the roll of section ``warm``
    (solved first for it, not returned)."""
    wheelset, tracks, y_max, n_y, E, nu = job if job is not None else _FORK_JOB
    out, last_roll = [], guess
    if warm is not None:
        # only its roll is needed: the rigid roll alone (the table's roll bit for
        # bit, without the candidates, slots and packing; issue 12)
        last_roll = rigid_roll(wheelset, tracks[warm], np.linspace(-y_max, y_max, n_y),
                               roll_guess=guess)
    for i in indices:
        tab = build_contact_table(wheelset, tracks[i], y_max=y_max, n_y=n_y,
                                  roll_guess=last_roll)
        last_roll = tab.roll.reshape(-1)
        out.append(_pack_section(tab, tracks[i], wheelset, E, nu))
    return out


def _tasks(todo, rows, first) -> list:
    """The build's tasks ``(rows, warm section, guess)``: runs of consecutive
    rows to build, cut every :data:`PARALLEL_CHUNK` rows.  A task after a
    reused row starts from that row's roll; one after a row another task builds
    solves that row's section first (``warm``).  The tasks depend on the inputs
    only, not on how many processes run them."""
    tasks, run = [], []
    for u in todo:
        if run and (u != run[-1] + 1 or len(run) == PARALLEL_CHUNK):
            tasks.append(run)
            run = []
        run.append(u)
    if run:
        tasks.append(run)
    out = []
    for run in tasks:
        u0 = run[0]
        if u0 == 0:
            out.append((run, None, None))
        elif rows[u0 - 1] is not None:              # reused: its roll is known
            out.append((run, None, np.asarray(rows[u0 - 1][4], float).reshape(-1)))
        else:
            out.append((run, first[u0 - 1], None))
    return out


def _reusable_rows(previous, wsig: str, y_max: float, n_y: int, E: float, nu: float) -> dict:
    """Rows of ``previous`` tables by section signature, when built for the same
    wheelset, lateral grid and material (else empty)."""
    if previous is None or previous.signatures is None:
        return {}
    if (previous.wheel_signature != wsig or previous.y.size != n_y
            or not np.isclose(previous.y[-1], y_max, rtol=0, atol=1e-12)
            or previous.material != (float(E), float(nu))):
        return {}
    return {sig: u for u, sig in enumerate(previous.signatures)}


def build_track_tables(wheelset: Wheelset, sections, *, y_max: float = 0.012, n_y: int = 401,
                       E: float = STEEL_E, nu: float = STEEL_NU, on_progress=None,
                       should_stop=None, workers: int | None = None,
                       previous: "TrackContactTables | None" = None) -> TrackContactTables:
    """Tabulate the contact geometry of a route.

    Parameters
    ----------
    wheelset : Wheelset
    sections : sequence of (s, Track)
        The route's cross-sections at increasing ``s`` [m].
    y_max, n_y
        Lateral grid ``-y_max..y_max`` with ``n_y`` points.
    E, nu
        Material for the per-candidate Hertz constants.
    on_progress, should_stop
        Job hooks (fraction of sections done; cancellation).
    workers : int, optional
        Processes building the distinct sections (default :func:`table_workers`;
        1 builds in this process).  Builds of fewer than
        :data:`PARALLEL_MIN_SECTIONS` sections, and builds where no process
        can be forked, run in this process.
    previous : TrackContactTables, optional
        Tables of the same wheelset on an earlier state of the route (the wear
        evolution's previous step): every section whose rails are unchanged
        (same :func:`_section_signature`) takes its row from them instead of
        being computed again; only changed sections are built (an incremental
        rebuild).  Ignored when built for another wheelset, grid or material.

    Identical sections are computed once, in tasks of up to
    :data:`PARALLEL_CHUNK` consecutive distinct sections (:func:`_tasks`),
    each rigid solution starting from the previous section's roll (a
    continuation: near a contact jump it keeps the branch its neighbour is
    on).  A task's first section starts from the roll of the section before
    it, solved again by the task (or, in an incremental rebuild, stored in the
    reused row).  The tasks, and so the tables, are the same whether they run
    in one process or several.  Against the earlier build, whose continuation
    ran through every section, the [VAMPIRE-Turnout] pass's wear energies agree within
    5e-5 and its peak filtered forces within 0.25 % (benchmarks/compare_pass.py).
    """
    from simcore.hooks import checkpoint

    sections = list(sections)
    if not sections:
        raise ContactError("a route needs at least one cross-section")
    s = np.array([x for x, _ in sections], float)
    if np.any(np.diff(s) <= 0):
        raise ContactError("section positions must increase")
    tracks = [track for _, track in sections]
    names = part_names_of(tracks)
    sigs = [_section_signature(track) for track in tracks]
    row_of: dict[str, int] = {}
    first: list[int] = []               # first section of each distinct row
    for i, sig in enumerate(sigs):
        if sig not in row_of:
            row_of[sig] = len(first)
            first.append(i)
    sec = np.array([row_of[sig] for sig in sigs], np.int32)
    wsig = wheelset_signature(wheelset)
    old = _reusable_rows(previous, wsig, y_max, n_y, E, nu)
    # each row: (fields, part indices, the names they index per side, zc, roll)
    rows: list = [None] * len(first)
    for u, i in enumerate(first):
        r = old.get(sigs[i])
        if r is not None:
            rows[u] = (previous.fields[:, r], previous.part[:, r], previous.part_names,
                       previous.zc[r], previous.roll[r])
    todo = [u for u in range(len(first)) if rows[u] is None]
    count = [len(first) - len(todo)]     # rows ready

    def store(u, packed):
        f, pidx, z_, r_ = packed
        rows[u] = (f, pidx, local_part_names(tracks[first[u]]), z_, r_)

    def progress(n=0):
        count[0] += n
        if on_progress is not None:
            on_progress(count[0] / len(first), "contact tables")

    nproc = table_workers() if workers is None else max(1, int(workers))
    tasks = _tasks(todo, rows, first)
    job = (wheelset, tracks, y_max, n_y, E, nu)
    parallel = nproc > 1 and len(todo) >= PARALLEL_MIN_SECTIONS and len(tasks) > 1
    if parallel:
        parallel = _build_parallel(job, first, tasks, min(nproc, len(tasks)), store,
                                   should_stop, progress)
    if not parallel:
        # the same tasks in this process (all, or what a lost pool left): the
        # tables do not depend on the number of processes
        for run, warm, guess in tasks:
            if all(rows[u] is not None for u in run):
                continue
            checkpoint(should_stop)
            for u, packed in zip(run, _build_chunk([first[u] for u in run], warm, guess,
                                                   job)):
                store(u, packed)
            progress(len(run))
    fields, part, zc, roll = assemble_rows(rows, names, n_y)
    y = np.linspace(-y_max, y_max, n_y)
    return TrackContactTables(s, y, sec, fields, part, zc, roll, names, wheelset.a0,
                              rails=rail_extents(sections, names),
                              signatures=tuple(sigs[i] for i in first),
                              wheel_signature=wsig, material=(float(E), float(nu)))


def part_names_of(tracks) -> tuple:
    """(left names, right names): every rail part name of ``tracks`` per side, in
    the order they first appear (the tables' ``part_names``)."""
    names = [[], []]
    for track in tracks:
        for side in (0, 1):
            for p in (track.left, track.right)[side].parts:
                if p.name not in names[side]:
                    names[side].append(p.name)
    return tuple(names[0]), tuple(names[1])


def local_part_names(track) -> tuple:
    """(left, right) names of ``track``'s rail parts in order, as a section's
    packed part indices count them."""
    return tuple(tuple(p.name for p in (track.left, track.right)[side].parts)
                 for side in (0, 1))


def assemble_rows(rows, names, n_y: int):
    """The tables' arrays from their distinct rows.

    Parameters
    ----------
    rows : sequence of (fields, part, where, zc, roll)
        Per distinct section: its :func:`_pack_section` fields and part indices,
        ``where`` the names those indices count in (:func:`local_part_names`), and its
        rigid height and roll per shift.
    names : (left names, right names)
        The tables' part names (:func:`part_names_of`); the part indices are
        mapped onto them.
    n_y : int
        Shifts per row.

    Returns
    -------
    fields, part, zc, roll
        As :class:`TrackContactTables` holds them (slots padded with NaN / -1).
    """
    K = max(f.shape[2] for f, *_ in rows)
    Nu = len(rows)
    # each row's slots are written once: its own, then NaN padding (not a NaN fill
    # of the whole array first; the same values)
    fields = np.empty((2, Nu, n_y, K, NFIELD), FIELD_DTYPE)
    part = np.full((2, Nu, n_y, K), -1, np.int16)
    zc = np.empty((Nu, n_y))
    roll = np.empty((Nu, n_y))
    for u, (f, pidx, where, z_, r_) in enumerate(rows):
        k = f.shape[2]
        fields[:, u, :, :k] = f
        fields[:, u, :, k:] = np.nan
        for side in (0, 1):
            glob = np.array([names[side].index(n) for n in where[side]] or [-1], np.int16)
            pi = pidx[side]
            part[side, u, :, :k] = np.where(pi >= 0, glob[np.maximum(pi, 0)], -1)
        zc[u] = z_
        roll[u] = r_
    return fields, part, zc, roll


def _build_parallel(job, first, tasks, nproc, store, should_stop, advanced) -> bool:
    """Run ``tasks`` (:func:`_tasks`) in ``nproc`` forked processes; False when
    no process could be started or a process died (the caller then runs the
    tasks still missing in this process)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    from simcore.hooks import checkpoint

    global _FORK_JOB
    try:
        ctx = multiprocessing.get_context("fork")
    except ValueError:  # pragma: no cover - no fork (Windows)
        return False
    _FORK_JOB = job
    try:
        pool = ProcessPoolExecutor(max_workers=nproc, mp_context=ctx)
    except (OSError, AssertionError):
        _FORK_JOB = None
        return False
    try:
        try:  # the processes start at the first submit: a daemonic caller may not fork
            futures = {pool.submit(_build_chunk, [first[u] for u in run], warm, guess): run
                       for run, warm, guess in tasks}
        except (OSError, AssertionError, BrokenProcessPool):
            return False
        for fut in as_completed(futures):
            chunk = futures[fut]
            try:
                packed_rows = fut.result()
            except BrokenProcessPool:       # a process was killed (out of memory?)
                return False
            for u, packed in zip(chunk, packed_rows):
                store(u, packed)
            advanced(len(chunk))
            checkpoint(should_stop)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        _FORK_JOB = None
    return True


def _lateral_B(k_wheel, k_rail, A, valid):
    """Hertz's lateral curvature sum B [1/m] from the two transverse curvatures.

    The rail's convex curvature is bounded (:data:`RAIL_CONVEX_CURVATURE_MAX`);
    near-conformal contacts (concave flange root on a gauge corner of nearly
    the same radius) send B to 0, the patch width and the contact stiffness to
    infinity; the real patch is non-Hertzian and bounded by where the
    curvatures change, so B is floored at :data:`CONFORMAL_FLOOR` A.
    """
    B = np.where(valid, 0.5 * (k_wheel + np.minimum(k_rail, RAIL_CONVEX_CURVATURE_MAX)), 1.0)
    return np.maximum(B, CONFORMAL_FLOOR * A)


def _patch_lateral_curvature(c, track_side, wheel, A, E: float, nu: float):
    """B [1/m] of every candidate from the curvatures averaged over its patch width.

    :mod:`simcore.contact.patch_curvature`: each body's transverse curvature is
    the mean over the Hertz lateral semi-axis at
    :data:`~simcore.contact.patch_curvature.PATCH_REFERENCE_LOAD` either side of
    the contact point (wheel on its own profile axis ``S``, rail on the side
    frame's ``Y``, each the semi-axis times the cosine of that profile's slope
    angle there), iterated from the point curvatures.  On arcs of constant
    radius it is the point value; across a radius junction it changes
    continuously with the contact position.  Lateral (flange-back) candidates
    keep their point values (a plane back face).
    """
    from simcore.contact.patch_curvature import (PATCH_ITERATIONS, PATCH_REFERENCE_LOAD,
                                                 mean_curvature)
    v = c.valid
    B = _lateral_B(c.k_wheel_lat, c.k_rail_lat, A, v)
    avg = v & ~c.lateral
    if not avg.any():
        return B
    cos_w = np.cos(np.where(avg, c.wheel_angle, 0.0))
    cos_r = np.cos(np.where(avg, c.contact_angle, 0.0))
    Sw = np.where(avg, c.y_wheel, 0.0)
    Yr = np.where(avg, c.Y, 0.0)
    part = np.where(avg, c.part, -1)
    for _ in range(PATCH_ITERATIONS):
        # the semi-axis where it is used only (the compiled Hertz pass is element by
        # element: the same values as over the whole array; issue 12)
        b = np.zeros(A.shape)
        b[avg] = hertz_fast(A[avg], B[avg], np.full(int(avg.sum()), PATCH_REFERENCE_LOAD),
                            E, nu).b
        kw = mean_curvature(wheel.surface, Sw, b * cos_w, 1.0)
        k_w = np.where(avg & np.isfinite(kw), kw, c.k_wheel_lat)
        k_r = np.array(c.k_rail_lat, float)
        for ip, rail in enumerate(track_side.parts):
            sel = part == ip
            if not sel.any():
                continue
            kr = mean_curvature(rail.surface, Yr[sel], (b * cos_r)[sel], -1.0)
            k_r[sel] = np.where(np.isfinite(kr), kr, c.k_rail_lat[sel])
        B = _lateral_B(k_w, k_r, A, v)
    return B


def _pack_section(tab, track: Track, wheelset: Wheelset, E: float, nu: float):
    """One section's ContactTable as (fields (2, Ny, K, NF), part (2, Ny, K), zc, roll)."""
    ny = tab.y.size
    K = max(tab.left.valid.shape[1], tab.right.valid.shape[1])
    fields = np.full((2, ny, K, NFIELD), np.nan, FIELD_DTYPE)
    part = np.full((2, ny, K), -1, np.int16)
    for side, c in enumerate((tab.left, tab.right)):
        v = c.valid
        A = np.where(v, 0.5 * c.k_wheel_long, 1.0)
        B = _patch_lateral_curvature(c, (track.left, track.right)[side],
                                     wheelset.wheel(("left", "right")[side]), A, E, nu)
        # the tabulated path (error below 1e-10 against the exact one, hertz.py)
        Ch = hertz_constant(A, B, E, nu, fast=True)
        # the unit-load semi-axes of the valid slots only (element by element, the
        # same values as over the whole array; issue 12)
        unit_a = np.full(A.shape, np.nan)
        unit_b = np.full(A.shape, np.nan)
        unit = hertz_fast(A[v], B[v], np.ones(int(v.sum())), E, nu)
        unit_a[v] = unit.a
        unit_b[v] = unit.b
        parts = (track.left, track.right)[side].parts
        kfac = np.array([p.support_stiffness_factor for p in parts])
        offy = np.array([p.offset_y for p in parts])
        # lever: d(gap)/d(roll) in the side frame at the table configuration
        roll_s = (tab.roll if side == 0 else -tab.roll).reshape(-1)[:, None]
        Aax = wheelset.a0 + c.y_wheel
        r = c.rolling_radius
        sl = np.tan(c.contact_angle)
        cf, sf = np.cos(roll_s), np.sin(roll_s)
        lever = Aax * cf + r * sf - sl * (r * cf - Aax * sf)
        # the gap is stored for the wheelset at zero height and roll (first
        # order in roll about the table's): it then varies smoothly with the
        # shift, whereas the rigid wheelset's height and roll have kinks at
        # contact jumps; the dynamics adds its own height and roll
        zc_col = tab.zc.reshape(-1)[:, None]
        # lateral (flange-back) contacts: rolling the wheelset by roll_s moves
        # the wheel point at radius r outward by r roll_s, opening the gap to
        # a rail face on its inside; stored at zero roll as well
        lever = np.where(c.lateral, r, lever)
        H = np.where(c.lateral, c.gap - lever * roll_s, c.gap - zc_col - lever * roll_s)
        vals = {F_GAP: H, F_Y: c.Y, F_Z: c.Z, F_YW: c.y_wheel,
                F_YR: c.y_rail, F_ZR: c.z_rail, F_DELTA: c.contact_angle,
                F_R: c.rolling_radius, F_LEVER: lever, F_C: Ch, F_A1: unit_a, F_B1: unit_b,
                F_KFAC: kfac[np.maximum(c.part, 0)], F_LAT: c.lateral.astype(float),
                F_OFFY: offy[np.maximum(c.part, 0)]}
        kc = v.shape[1]
        for k, arr in vals.items():
            fields[side, :, :kc, k] = np.where(v, arr, np.nan).reshape(ny, kc)
        part[side, :, :kc] = np.where(v, c.part, -1).reshape(ny, kc)
    return fields, part, tab.zc.reshape(-1), tab.roll.reshape(-1)


@njit(cache=True)
def _row_candidates(fields, part, zc_tab, roll_tab, side, i, j, fy, out, outpart, tol):
    """Candidates of table row i between lateral rows j and j+1; returns (zc, roll).

    A slot holding the same contact on both rows is interpolated; otherwise
    the nearer row's candidate is taken (an empty slot's NaN fields too).
    """
    return _row_candidates_into(fields, part, zc_tab, roll_tab, side, i, j, fy, out,
                                outpart, tol, True)


@njit(cache=True, inline="always")
def row_candidates_sparse(fields, part, zc_tab, roll_tab, side, i, j, fy, out, outpart, tol):
    """:func:`_row_candidates` for a caller that reads a candidate's fields only where
    ``outpart`` is a rail (>= 0): the fields of an empty slot (``outpart`` -1) are
    left as they were instead of copied from the table (NaN there).  Every other
    value is the same as :func:`_row_candidates`' (the same operations).  Most slots
    of a row are empty (the [VAMPIRE-Turnout] pass's table has 9, of which 2.8 are
    filled on average and 5-8 never), so most of the copying was of empty slots
    (:func:`simcore.dynamics.kernels.lookup_faded_with`)."""
    return _row_candidates_into(fields, part, zc_tab, roll_tab, side, i, j, fy, out,
                                outpart, tol, False)


@njit(cache=True, inline="always")
def _row_candidates_into(fields, part, zc_tab, roll_tab, side, i, j, fy, out, outpart, tol,
                         copy_empty):
    """The one body of :func:`_row_candidates` (``copy_empty``: an empty slot's fields
    are copied too) and :func:`row_candidates_sparse` (they are not)."""
    K = fields.shape[3]
    zc = zc_tab[i, j] + fy * (zc_tab[i, j + 1] - zc_tab[i, j])
    roll = roll_tab[i, j] + fy * (roll_tab[i, j + 1] - roll_tab[i, j])
    for k in range(K):
        p0 = part[side, i, j, k]
        p1 = part[side, i, j + 1, k]
        same = (p0 >= 0) and (p1 == p0) and \
            abs(fields[side, i, j, k, F_YW] - fields[side, i, j + 1, k, F_YW]) <= tol
        if same:
            for f in range(NFIELD):
                a = fields[side, i, j, k, f]
                b = fields[side, i, j + 1, k, f]
                out[k, f] = a + fy * (b - a)
            outpart[k] = p0
        else:
            jj = j if fy < 0.5 else j + 1
            pp = part[side, i, jj, k]
            outpart[k] = pp
            if copy_empty or pp >= 0:
                for f in range(NFIELD):
                    out[k, f] = fields[side, i, jj, k, f]
    return zc, roll


@njit(cache=True, inline="always")
def match_candidates(a, pa, b, pb, only_part, tol):
    """Pair the candidates of two sections' rows: ``match[k]`` is the index in
    ``b`` of candidate ``k`` of ``a`` (-1: none).  Same rail part, nearest
    wheel coordinate ``F_YW``: first within ``tol`` (the same contact), then
    within ``S_BLEND`` (the same rail: a contact whose point moves along the
    profile between two sections, flange flank -> flange root as a switch rail
    rises, slides there instead of jumping at the midpoint); each ``b`` used
    once (``used_b[m]``).  ``only_part`` >= 0 pairs only that part's
    candidates.  Returns ``(match, used_b)``."""
    K = a.shape[0]
    used_b = np.zeros(K, np.bool_)
    match = np.full(K, -1, np.int64)
    match_candidates_into(a, pa, b, pb, only_part, tol, match, used_b)
    return match, used_b


@njit(cache=True, inline="always")
def match_candidates_into(a, pa, b, pb, only_part, tol, match, used_b):
    """:func:`match_candidates` into the caller's ``match`` (K,) int64 and
    ``used_b`` (K,) bool, which must hold -1 and False on entry (the time step's
    look-up reuses them instead of allocating two arrays per call)."""
    K = a.shape[0]
    for sweep in range(2):
        lim = tol if sweep == 0 else S_BLEND
        for k in range(K):
            if pa[k] < 0 or match[k] >= 0 or (only_part >= 0 and pa[k] != only_part):
                continue
            best = -1
            bestd = lim
            for m in range(K):
                if used_b[m] or pb[m] != pa[k]:
                    continue
                d = abs(a[k, F_YW] - b[m, F_YW])
                if d <= bestd:
                    bestd = d
                    best = m
            if best >= 0:
                used_b[best] = True
                match[k] = best


@njit(cache=True)
def _lookup(s_grid, y0, dy, fields, part, sec, zc_tab, roll_tab, side, s, y, tol, out, outpart):
    """Blend the candidates of the sections around s at lateral shift y.

    Fills ``out`` (2K, NFIELD) and ``outpart`` (2K,): matched candidates in the
    first K rows, unmatched ones of the nearer section after them.  Returns
    ``(zc, roll, inside)``: the rigid wheelset height and roll there.
    """
    Ns = s_grid.size
    Ny = fields.shape[2]
    K = fields.shape[3]
    t = (y - y0) / dy
    if not (t >= 0.0 and t <= Ny - 1):
        return np.nan, np.nan, False
    j = int(t)
    if j > Ny - 2:
        j = Ny - 2
    fy = t - j
    if Ns == 1 or s <= s_grid[0]:
        i = 0
        fs = 0.0
    elif s >= s_grid[Ns - 1]:
        i = Ns - 2
        fs = 1.0
    else:
        i = np.searchsorted(s_grid, s) - 1
        fs = (s - s_grid[i]) / (s_grid[i + 1] - s_grid[i])
    for r in range(out.shape[0]):
        outpart[r] = -1
    if Ns == 1:
        zc, roll = _row_candidates(fields, part, zc_tab, roll_tab, side, sec[0], j, fy, out,
                                   outpart, tol)
        return zc, roll, True
    a = np.empty((K, NFIELD))
    b = np.empty((K, NFIELD))
    pa = np.empty(K, np.int16)
    pb = np.empty(K, np.int16)
    za, ra = _row_candidates(fields, part, zc_tab, roll_tab, side, sec[i], j, fy, a, pa, tol)
    zb, rb = _row_candidates(fields, part, zc_tab, roll_tab, side, sec[i + 1], j, fy, b, pb,
                             tol)
    zc = za + fs * (zb - za)
    roll = ra + fs * (rb - ra)
    match, used_b = match_candidates(a, pa, b, pb, -1, tol)
    n = 0
    extra = K
    for k in range(K):
        if pa[k] < 0:
            continue
        best = match[k]
        if best >= 0:
            for f in range(NFIELD):
                out[n, f] = a[k, f] + fs * (b[best, f] - a[k, f])
            outpart[n] = pa[k]
            n += 1
        elif fs < 0.5:
            for f in range(NFIELD):
                out[extra, f] = a[k, f]
            outpart[extra] = pa[k]
            extra += 1
    if fs >= 0.5:
        for m in range(K):
            if pb[m] >= 0 and not used_b[m]:
                for f in range(NFIELD):
                    out[extra, f] = b[m, f]
                outpart[extra] = pb[m]
                extra += 1
    return zc, roll, True


#: Tables kept in this process when the disk cache cannot be written, by key
#: (a few: each is a few MB).
_MEMORY_CACHE: dict[str, TrackContactTables] = {}
_MEMORY_CACHE_SIZE = 4
#: Directories whose cache could not be written (logged once each), with the reason.
_UNWRITABLE: dict[str, str] = {}


def cache_unwritable() -> dict[str, str]:
    """Table-cache folders this process could not write, with the reason (an
    errno name, no path): for readiness reports.  Empty while all is well."""
    return dict(_UNWRITABLE)


def _note_unwritable(cache_dir, exc: OSError) -> None:
    import errno as _errno
    import logging

    where = str(cache_dir)
    reason = _errno.errorcode.get(exc.errno or -1, type(exc).__name__)
    if where not in _UNWRITABLE:
        logging.getLogger(__name__).warning(
            "contact-table cache %s cannot be written (%s): tables are kept in memory "
            "only, and rebuilt by each new process", where, reason)
    _UNWRITABLE[where] = reason


def _remember(key: str, t: TrackContactTables) -> None:
    _MEMORY_CACHE.pop(key, None)
    _MEMORY_CACHE[key] = t
    while len(_MEMORY_CACHE) > _MEMORY_CACHE_SIZE:
        _MEMORY_CACHE.pop(next(iter(_MEMORY_CACHE)))


def cached_tables(cache_dir, key: str, build) -> tuple[TrackContactTables, bool]:
    """Load tables for ``key`` from ``cache_dir`` or build and store them.

    Returns ``(tables, was_cached)``.  A corrupt cache file is rebuilt.  Tables
    are built once per key even when several processes (Celery workers, pool
    processes, study points) ask at the same time: the builder holds an
    exclusive lock on ``contact-tables-<key>.lock`` beside the cache file, the
    others wait on it and then load what it stored (:class:`_build_lock`).

    A cache that cannot be written (read-only, full, not a folder) never fails
    the call nor builds twice: the reason is logged once per folder
    (:func:`cache_unwritable` reports it) and the tables are kept in this
    process's memory (the last few keys), where later calls find them.
    """
    if cache_dir is None:
        t = build()
        t.key = key
        return t, False
    path = Path(cache_dir) / f"contact-tables-{key}.npz"
    t = _load_cached(path, key)
    if t is not None:
        return t, True
    if key in _MEMORY_CACHE:
        return _MEMORY_CACHE[key], True
    lock = _build_lock(path.with_suffix(".lock"))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        lock.__enter__()
    except OSError as exc:  # cannot even take the lock: build unserialised, in memory
        _note_unwritable(cache_dir, exc)
        t = build()
        t.key = key
        _remember(key, t)
        return t, False
    try:
        t = _load_cached(path, key)     # built by another process while we waited
        if t is not None:
            return t, True
        t = build()
        t.key = key
        try:
            t.save(path)
        except OSError as exc:
            _note_unwritable(cache_dir, exc)
            _remember(key, t)
        else:
            _UNWRITABLE.pop(str(cache_dir), None)
    finally:
        lock.__exit__(None, None, None)
    return t, False


#: Tables loaded from the disk cache in this process, by file, with the file's
#: (mtime, size) when loaded: the next job of a worker (a study's next point) reuses
#: them instead of decompressing the file again (nothing writes to a table's arrays;
#: read-only flags would give numba kernels another signature to compile).
_LOADED: dict[str, tuple[tuple, TrackContactTables]] = {}
_LOADED_SIZE = 2


def _load_cached(path: Path, key: str) -> TrackContactTables | None:
    try:
        st = path.stat()
    except OSError:
        return None
    if not path.is_file():
        return None
    stamp = (st.st_mtime_ns, st.st_size)
    seen = _LOADED.get(str(path))
    if seen is not None and seen[0] == stamp and seen[1].key == key:
        return seen[1]
    try:
        t = TrackContactTables.load(path)
    except Exception:  # unreadable cache: rebuild it
        return None
    if t.key != key:
        return None
    _LOADED.pop(str(path), None)
    _LOADED[str(path)] = (stamp, t)
    while len(_LOADED) > _LOADED_SIZE:
        _LOADED.pop(next(iter(_LOADED)))
    return t


class _build_lock:
    """Exclusive ``flock`` on ``lock_path`` for the duration of one table build.

    The kernel releases the lock when its holder exits or is killed, so a
    crashed builder leaves no stale claim; the lock file itself stays (an
    empty file).  Where ``fcntl`` is missing (Windows) builds are not
    serialised: each process builds, and the atomic rename in
    :meth:`TrackContactTables.save` keeps the cache consistent.
    """

    def __init__(self, lock_path: Path):
        self.lock_path = lock_path
        self._fh = None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            return self
        self._fh = open(self.lock_path, "a+b")
        try:
            fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX)
        except BaseException:
            self._fh.close()
            raise
        return self

    def __exit__(self, *exc):
        if self._fh is not None:
            import fcntl

            fcntl.flock(self._fh.fileno(), fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None
        return False


# ---------------------------------------------------------------------------
# Lateral range of the tables from the geometry
# ---------------------------------------------------------------------------

#: Tabulated beyond the farthest flange-climb shift of any section [m]: the
#: contact just past the climb is in the table, so the dynamics sees the wheel
#: ride up its flange (and judges it) before it can leave the table.
REACH_MARGIN = 1.5e-3
#: Bounds of the lateral half-width from the geometry [m].
HALF_WIDTH_MIN = 0.008
HALF_WIDTH_MAX = 0.030
#: Search range and step of the flange-climb shift [m].
_REACH_SEARCH = 0.032
_REACH_STEP = 0.25e-3
#: Shifts below this are not searched (every section reaches them) [m].
_REACH_FROM = 0.004


def lateral_reach(wheelset: Wheelset, track: Track) -> tuple[float, float, float]:
    """Lateral shifts [m] at which a centred, unyawed rigid wheelset on ``track``
    first rides on a flange tip or presses a flange back into a rail face, to the
    right (< 0) and to the left (> 0), and the largest shift [m] (searched
    symmetrically, in 1 mm steps) at which both wheels still touch a rail.

    The wheelset is limited by whatever its flanges meet: the running rails'
    gauge faces (flangeways), the backs of check rails, wing rails and open
    switch rails against the flange backs (which, touching, hold the wheelset
    and so make the other wheel's flange contact the limit).  A wheel rides on
    its flange tip where its contact lies beyond the flange's
    :data:`~simcore.contact.geometry.FLANGE_CLIMB_ANGLE` point.  Where no limit
    is found, the shift at which the wheels leave the rails is returned.
    """
    from simcore.contact.geometry import side_geometry, solve_rigid

    geo = (side_geometry(wheelset, track, "left"), side_geometry(wheelset, track, "right"))
    lim = _REACH_SEARCH
    while True:
        ys = np.arange(-lim, lim + 0.5 * _REACH_STEP, _REACH_STEP)
        ys = ys[np.abs(ys) >= _REACH_FROM - 1e-12]
        try:
            sol = solve_rigid(wheelset, track, ys, geometry=geo, check_clearance=False)
            break
        except ContactError:
            lim -= 1e-3
            if lim < _REACH_FROM + 1e-3:
                return -_REACH_FROM, _REACH_FROM, _REACH_FROM
    climbed = np.zeros(ys.size, dtype=bool)
    for side, g in zip(("left", "right"), geo):
        c = sol.side(side)
        touching = c.valid & ~c.lateral & (c.gap < 1e-7)
        climbed |= (touching & (c.y_wheel < g.circles.S_limit - 1e-9)).any(axis=1)
        # a flange back pressed into a check rail, wing rail or open switch rail: the
        # wheelset is held there (the rigid solution ignores these faces)
        climbed |= (c.valid & c.lateral & (c.gap < 0.0)).any(axis=1)
    up = ys[(ys > 0) & climbed]
    dn = ys[(ys < 0) & climbed]
    return (float(dn.max()) if dn.size else -lim, float(up.min()) if up.size else lim,
            float(lim))


def geometric_half_width(wheelset: Wheelset, sections, check_sections=None) -> dict:
    """Half-width [m] of the lateral table range from the route's geometry.

    The largest flange-climb shift (:func:`lateral_reach`) over ``sections``
    (``(s, Track)`` pairs), plus :data:`REACH_MARGIN`, rounded up to 0.5 mm and
    kept within :data:`HALF_WIDTH_MIN` .. :data:`HALF_WIDTH_MAX`.  A table this
    wide contains every lateral position the wheelset can reach without a
    wheel riding on its flange tip; leaving it means the flange has climbed
    (or the geometry has no flange contact in reach: an open flangeway).  It
    is never wider than the shift at which, in some section (of
    ``sections``, and of ``check_sections`` when given: every section the
    table will hold), a wheel no longer touches any rail (the table could not
    be built there; e.g. a wheel over the flangeway just before the nose tip).

    Returns
    -------
    dict
        ``half_width`` [m], ``reach`` [m] (largest), ``s_at_reach`` [m] and
        ``sections`` (how many were searched).
    """
    best, s_best = 0.0, None
    on_rail = HALF_WIDTH_MAX
    n = 0
    seen = set()
    for s, track in sections:
        sig = _section_signature(track)
        if sig in seen:
            continue
        seen.add(sig)
        lo, hi, lim = lateral_reach(wheelset, track)
        n += 1
        on_rail = min(on_rail, lim)
        r = max(-lo, hi)
        if r > best:
            best, s_best = r, float(s)
    half = np.ceil((best + REACH_MARGIN) / 5e-4) * 5e-4
    # the table is built where the wheels still touch the rails in every section
    half = float(min(max(half, HALF_WIDTH_MIN), HALF_WIDTH_MAX, on_rail))
    s_on_rail = None
    if check_sections is not None:
        from simcore.contact.geometry import solve_rigid

        for s, track in check_sections:
            while half > HALF_WIDTH_MIN:
                try:
                    solve_rigid(wheelset, track, [-half, half], check_clearance=False)
                    break
                except ContactError:
                    half = round(half - 5e-4, 6)
                    s_on_rail = float(s)
    return {"half_width": half, "reach": best, "s_at_reach": s_best, "sections": n,
            "on_rail": on_rail, "s_on_rail_limit": s_on_rail}


def reach_positions(positions: np.ndarray, spacing: float = 0.5) -> np.ndarray:
    """A subset of the table positions ``positions`` [m] at least ``spacing`` [m]
    apart (the flange-climb reach varies over metres, not centimetres)."""
    out = []
    for p in np.sort(np.asarray(positions, float)):
        if not out or p - out[-1] >= spacing:
            out.append(float(p))
    return np.array(out)


def cached_half_width(cache_dir, key: str, compute) -> dict:
    """:func:`geometric_half_width` result for ``key``, from ``cache_dir`` (a small
    JSON file beside the tables) or computed and stored."""
    path = None if cache_dir is None else Path(cache_dir) / f"half-width-{key}.json"
    if path is not None and path.is_file():
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError):
            pass
    info = compute()
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f"{path.stem}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
            tmp.write_text(json.dumps(info))
            tmp.replace(path)
        except OSError:
            pass
    return info
