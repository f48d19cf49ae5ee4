"""Compile the numba kernels before the first job needs them.

Every kernel is ``@njit(cache=True)``: compiled once per machine (about 55 s
of CPU for all of them, 15 s of it the contact kernels) and loaded from
numba's on-disk cache afterwards (about 1.5 s per process).
:func:`warm_kernels` runs small cases that reach every kernel a job can
reach, with the argument types of a real run, so later jobs find them
compiled:

* group ``"contact"`` (the kernels of :mod:`simcore.profiles` and
  :mod:`simcore.contact`: profile sampling, contact search, Hertz, Kalker's
  coefficients, Polach, FASTSIM, the non-Hertzian patches): the contact
  analysis example (FASTSIM, the demo's job) and one position with each other
  creep law and with Kik-Piotrowski's normal contact (:data:`CONTACT_CASES`);
* group ``"dynamics"`` (:mod:`simcore.dynamics` and the contact tables'
  kernels): one two-axle wagon over 2 m of plain track ahead of a catalogue
  turnout, coarse contact tables in a temporary folder, no figures
  (:data:`WARMUP_CASE`), once with the fixed and once with the adaptive step.

Call it at install or image build (``turnout-wear warmup``; ``scripts/_env.sh``
and the Dockerfile do) to fill the disk cache, and in each worker process
before it takes its first job.  :func:`jitted_functions` lists every numba
function of simcore and :func:`uncovered` those the warm-up leaves
uncompiled (a test keeps it empty, with the exceptions of
:data:`NOT_REACHED_BY_JOBS`).

:func:`is_warm` says whether this process has already done so;
a job that starts in a cold process reports the stage :data:`COMPILING_STAGE`
while the compilation runs.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import pkgutil
import tempfile
import threading
import time
from pathlib import Path

COMPILING_STAGE = "compiling numerical kernels (first job of this worker)"

#: The warm-up groups, in the order :func:`warm_kernels` runs them.
GROUPS = ("contact", "dynamics")

#: The smallest case that reaches every kernel of a turnout pass.
WARMUP_CASE = {
    "name": "kernel warm-up",
    "turnout": {"catalogue": "uic60_760_1_15", "route": "diverging", "hand": "right",
                "direction": "facing"},
    "vehicle": {"catalogue": "timber_wagon_2axle", "load_state": "laden"},
    "speed_kmh": 40.0,
    "friction": 0.3,
    "run_from": 4.0,
    "run_to": 6.0,
    "numerics": {"section_spacing": 5.0, "table_points": 41},
    "output": {"figures": False},
}

_ONE_POSITION = {"sweep": {"start": 0.0, "stop": 0.0, "step": 0.001}}

#: Contact analyses that reach every contact kernel: the kind's example (the
#: README demo's job: FASTSIM, a sweep into flange contact) and one centred
#: position with each other creep law, with non-Hertzian normal contact and
#: with the exact tangential solver.
#: Each entry updates :data:`simcore.analyses.contact_analysis.EXAMPLE`.
CONTACT_CASES = (
    {},
    {"creep_law": {"law": "polach"}, **_ONE_POSITION},
    {"creep_law": {"law": "linear"}, **_ONE_POSITION},
    {"creep_law": {"law": "shen_hedrick_elkins"}, **_ONE_POSITION},
    {"normal_model": "kik_piotrowski", **_ONE_POSITION},
    # the exact tangential solver's kernels (types, not the grid, decide what
    # numba compiles: a coarse grid keeps this case cheap)
    {"creep_law": {"law": "fastsim", "options": {"tangential": "exact", "nx": 6, "ny": 6}},
     "normal_model": "hertz", **_ONE_POSITION},
)

#: numba functions of simcore that no job reaches, and why (the others must be
#: compiled by the warm-up, or be called by one that is).
NOT_REACHED_BY_JOBS = {
    "simcore.dynamics.kernels._curve_force": "not called (its inverse _curve_velocity is)",
    "simcore.dynamics.kernels.point_pose": "the uncached form of _point_pose_cached, "
                                           "which element_forces uses",
    "simcore.contact.geometry._min_gap_no_yaw": "the full form of _min_gap_pruned, which "
                                                "min_vertical_gap uses; kept for the tests "
                                                "of its bits",
    "simcore.dynamics.kernels.lookup_faded": "the allocating form of lookup_faded_with "
                                             "(which the time step and the job code call), "
                                             "for tests and benchmarks",
    "simcore.contact.track_tables._lookup": "TrackContactTable.lookup, for tests and "
                                            "diagnostics only; the time loop uses "
                                            "dynamics.kernels.lookup_faded_with",
}

_lock = threading.Lock()
_done: dict[str, float] = {}


def is_warm(groups=GROUPS) -> bool:
    """True once :func:`warm_kernels` has completed ``groups`` in this process."""
    if isinstance(groups, str):
        groups = (groups,)
    return all(g in _done for g in groups)


def warm_seconds() -> float | None:
    """Wall time [s] the warm-up took in this process, None before it ran."""
    return sum(_done.values()) if _done else None


def _warm_contact() -> None:
    from simcore.analyses.contact_analysis import EXAMPLE, ContactCase, simulate

    for update in CONTACT_CASES:
        simulate(ContactCase.model_validate({**EXAMPLE, **update}), figures=False)


def _warm_dynamics() -> None:
    from simcore.analyses.turnout_pass import TurnoutPassCase, simulate

    case = TurnoutPassCase.model_validate(WARMUP_CASE)
    # the same pass again with the adaptive step (numerics.step_control), whose driver
    # (simcore.dynamics.step_control) is a kernel of its own; its tables are the first's
    adaptive = TurnoutPassCase.model_validate(
        {**WARMUP_CASE, "numerics": {**WARMUP_CASE["numerics"], "step_control": "adaptive"}})
    with tempfile.TemporaryDirectory(prefix="tw-warmup-") as cache:
        simulate(case, cache_dir=cache)
        simulate(adaptive, cache_dir=cache)
    _warm_crossing_table()


def _warm_crossing_table() -> None:
    """One coarse contact table at the warm-up turnout's nose: the pass's 2 m lie ahead
    of the switch, and the check rail's lateral search
    (:func:`simcore.contact.geometry.lateral_gaps` and the minima of its fields) runs
    only where a check rail is, in the tables of every pass over the crossing."""
    from simcore.contact.tables import build_contact_table
    from simcore.contact.wheelset import Wheelset, make_wheel
    from simcore.profiles.catalogue import get_profile
    from simcore.turnout.catalogue import TurnoutChoice

    t = WARMUP_CASE["turnout"]
    route = TurnoutChoice(catalogue=t["catalogue"], route=t["route"], hand=t["hand"]).build()
    wheel = make_wheel(get_profile("S1002"), 0.46)
    track = route.section(route.key_points["nose_tip"])
    if not any(p.search == "lateral" for side in (track.left, track.right) for p in side.parts):
        raise RuntimeError("the warm-up turnout has no check rail at its nose")
    build_contact_table(Wheelset(wheel, wheel), track, y_max=0.004, n_y=5)


_RUN = {"contact": _warm_contact, "dynamics": _warm_dynamics}


def warm_kernels(on_progress=None, groups=GROUPS) -> float:
    """Compile (or load from numba's cache) the kernels of ``groups``.

    Idempotent and thread-safe: a group already warmed in this process is
    skipped, so a second call returns at once.  Returns the wall time [s] the
    warm-up of ``groups`` took in this process.  ``on_progress(fraction,
    stage)`` is called with the stage :data:`COMPILING_STAGE` before any
    group is compiled.
    """
    if isinstance(groups, str):
        groups = (groups,)
    unknown = set(groups) - set(GROUPS)
    if unknown:
        raise ValueError(f"unknown warm-up group(s) {sorted(unknown)}; known: {GROUPS}")
    with _lock:
        todo = [g for g in GROUPS if g in groups and g not in _done]
        if todo:
            clear_stale_cache()
        if todo and on_progress is not None:
            on_progress(0.0, COMPILING_STAGE)
        for group in todo:
            t0 = time.perf_counter()
            _RUN[group]()
            _done[group] = time.perf_counter() - t0
        return sum(_done[g] for g in groups)


#: Modules whose kernels each group compiles (by prefix; the rest is "dynamics").
_CONTACT_MODULES = ("simcore.profiles.", "simcore.contact.")
#: Contact modules whose kernels only the turnout pass reaches (its contact tables).
_TABLE_MODULES = ("simcore.contact.tables", "simcore.contact.track_tables")


def _group_of(name: str) -> str:
    if name.startswith(_CONTACT_MODULES) and not name.startswith(_TABLE_MODULES):
        return "contact"
    return "dynamics"


def on_disk(groups=GROUPS) -> bool:
    """True when numba's disk cache already holds, for this machine and the
    current sources, every kernel of ``groups`` (so a job loads them in well
    under a second as it goes, and running the warm-up cases would only cost
    it time).  Reads numba's cache index files (an internal numba API: any
    error answers False, and the caller then runs the warm-up)."""
    if isinstance(groups, str):
        groups = (groups,)
    if not cache_is_current():
        return False
    try:
        modules = [m for m in KERNEL_MODULES if _group_of(m + ".") in groups]
        functions = jitted_functions(modules)
        for name, d in functions.items():
            if (_group_of(name) not in groups or name in NOT_REACHED_BY_JOBS
                    or d.targetoptions.get("inline", "never") == "always"):
                continue
            magic = d.targetctx.codegen().magic_tuple()
            index = d._cache._cache_file._load_index()
            if not any(isinstance(key, tuple) and len(key) > 1 and key[1] == magic
                       for key in index):
                return False
        return True
    except Exception:  # noqa: BLE001 - unknown numba internals: warm up to be sure
        return False


#: The modules of simcore that define numba functions (a test checks the list
#: against every simcore module).
KERNEL_MODULES = (
    "simcore.profiles.surface", "simcore.contact.geometry", "simcore.contact.hertz",
    "simcore.contact.kalker", "simcore.contact.polach", "simcore.contact.fastsim",
    "simcore.contact.non_hertz", "simcore.contact.exact_tangential", "simcore.contact.tables",
    "simcore.contact.track_tables",
    "simcore.dynamics.creep_kernels", "simcore.dynamics.kernels",
    "simcore.dynamics.step_control",
    "simcore.wear.archard_kth", "simcore.wear.pass_archard",
)


def jitted_functions(modules=KERNEL_MODULES) -> dict:
    """The numba dispatchers defined in ``modules`` (default
    :data:`KERNEL_MODULES`; None: every simcore module, all imported), by
    ``module.name``."""
    import simcore
    from numba.core.registry import CPUDispatcher

    if modules is None:
        modules = [info.name for info in pkgutil.walk_packages(simcore.__path__, "simcore.")]
    out = {}
    for module_name in modules:
        module = importlib.import_module(module_name)
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == module.__name__:
                out[f"{module.__name__}.{name}"] = value
    return out


def uncovered() -> list[str]:
    """The numba functions of simcore that this process has not compiled (or
    loaded) and that no compiled one calls, less :data:`NOT_REACHED_BY_JOBS`.

    A function inlined into its callers (``inline="always"``), or called from a
    kernel loaded from numba's disk cache, gets no compiled version of its
    own: it counts as covered when a covered function names it.  Run after
    :func:`warm_kernels` in a fresh process, this is what a job could still
    have to compile.
    """
    from numba.core.registry import CPUDispatcher

    functions = jitted_functions()
    by_object = {id(d): name for name, d in functions.items()}
    covered = {name for name, d in functions.items() if d.signatures}
    todo = list(covered)
    while todo:
        d = functions[todo.pop()]
        for global_name in d.py_func.__code__.co_names:
            callee = d.py_func.__globals__.get(global_name)
            if isinstance(callee, CPUDispatcher) and id(callee) in by_object:
                name = by_object[id(callee)]
                if name not in covered:
                    covered.add(name)
                    todo.append(name)
    return sorted(set(functions) - covered - set(NOT_REACHED_BY_JOBS))


#: Written into each numba cache folder of simcore: the digest of the simcore
#: sources its compiled kernels were built from.
SOURCES_STAMP = "turnout-wear-sources.sha256"


@functools.lru_cache(maxsize=1)
def sources_digest() -> str:
    """SHA-256 of every ``.py`` file of the installed simcore package (path and
    bytes), computed once per process (the sources a process runs are those it
    imported)."""
    import simcore

    root = Path(simcore.__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()


def kernel_cache_dirs() -> list[Path]:
    """The folders numba's disk cache uses for simcore's kernels (``__pycache__``
    beside the sources, or under ``NUMBA_CACHE_DIR``).  Reads a numba internal
    (the dispatcher's cache locator); empty when that fails."""
    try:
        paths = (getattr(d._cache, "_cache_path", None) for d in jitted_functions().values())
        return sorted({Path(p) for p in paths if p})  # uncached (inlined) ones have none
    except Exception:  # noqa: BLE001 - unknown numba internals: no guard, as before
        return []


def cache_is_current(dirs=None, digest: str | None = None) -> bool:
    """True when every simcore cache folder's stamp names the current sources
    (see :func:`clear_stale_cache`)."""
    digest = digest or sources_digest()
    dirs = kernel_cache_dirs() if dirs is None else [Path(d) for d in dirs]
    return all(_stamped(folder, digest) for folder in dirs)


def _stamped(folder: Path, digest: str) -> bool:
    """True when ``folder``'s :data:`SOURCES_STAMP` names ``digest``."""
    try:
        return (folder / SOURCES_STAMP).read_text().strip() == digest
    except OSError:
        return False


def clear_stale_cache(dirs=None, digest: str | None = None) -> list[Path]:
    """Delete numba cache files of simcore that were compiled from other sources.

    Numba invalidates a cached kernel only when the file that defines it
    changes, not when a kernel it calls (and inlines) in another file does
    (numba documentation, "Notes on Caching", Caching limitations: "Cache
    invalidation fails to recognize changes in symbols defined in a different
    file").  After an upgrade or an edit of ``simcore.contact.track_tables``,
    a kernel of ``simcore.dynamics.kernels`` would otherwise run with the old
    table look-up compiled into it.  So each cache folder carries the digest of
    the simcore sources (:data:`SOURCES_STAMP`); when it differs from
    ``digest`` (default :func:`sources_digest`), the folder's ``.nbi``/``.nbc``
    files are deleted (numba recompiles them; it tolerates files that vanish
    while another process loads them) and the stamp is rewritten.  Folders that
    cannot be written are left alone.  Returns the files deleted.
    """
    digest = digest or sources_digest()
    dirs = kernel_cache_dirs() if dirs is None else [Path(d) for d in dirs]
    removed = []
    for folder in dirs:
        if _stamped(folder, digest):
            continue
        stamp = folder / SOURCES_STAMP
        try:
            for path in list(folder.glob("*.nbi")) + list(folder.glob("*.nbc")):
                path.unlink(missing_ok=True)
                removed.append(path)
            folder.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest + "\n")
        except OSError:
            continue  # a read-only install: numba cannot write there either
    return removed
