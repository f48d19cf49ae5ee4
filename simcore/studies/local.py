"""Run a study on this machine: its points in parallel processes, then its results.

:func:`run_study` expands the study, runs every point's ``simulate`` in a
pool of ``workers`` processes (contact tables are shared through the table
cache, which builds each geometry's tables once even when several points ask
at the same time: :func:`simcore.contact.track_tables.cached_tables`), and
writes into ``out``::

    study.json          the definition, every point's state, error and wall time
    table.csv           the flat table (simcore.studies.tables)
    table.json          the same with column metadata (units)
    figures/<name>.png  the comparison figures
    comparison.json     named studies: published numbers beside ours
    points/NNN/         each point: scenario.json, summary.json, its traces (NPZ)

A point that fails (e.g. a derailment) is recorded with its reason; the
others still count.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from simcore.studies.axes import expand, point_scenario
from simcore.studies.definition import DEFAULT_MAX_POINTS, StudyDefinition
from simcore.studies.figures import figure_specs
from simcore.studies.results import TABLE_TRACES, PointData, build_figures, build_table


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def _dump(obj) -> str:
    def clean(x):
        if isinstance(x, float) and not np.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        return x
    return json.dumps(clean(obj), indent=1, default=_json_default, allow_nan=False)


def _save_npz(path: Path, arrays: dict) -> None:
    """``np.savez_compressed`` at zlib level 1: the same NPZ (``np.load`` reads the
    same arrays); the default level 6 took 0.19 s CPU for a seed-000 point's traces
    against 0.14 s, for files 2 % smaller (2.33 against 2.38 MB)."""
    import zipfile

    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
        for name, value in arrays.items():
            with zf.open(f"{name}.npy", "w", force_zip64=True) as fid:
                np.lib.format.write_array(fid, np.asanyarray(value), allow_pickle=False)


def point_cost(kind_name: str, scenario: dict) -> float:
    """A rough relative cost of a point, to start the longest first.

    A turnout pass costs about its simulated time: run length over speed (the
    time step being the same for every point); other kinds count alike.  The
    pool then ends close to (total cost / workers) instead of waiting on a long
    point started last (longest-processing-time-first scheduling, Graham 1969).
    """
    if kind_name == "turnout_pass":
        try:
            a = float(scenario.get("run_from") or 0.0)
            b = scenario.get("run_to")
            length = (float(b) - a) if b is not None else 120.0
            return max(length, 1.0) / max(float(scenario["speed_kmh"]), 1e-3)
        except (KeyError, TypeError, ValueError):
            return 1.0
    return 1.0


def run_point(kind_name: str, scenario: dict, folder: str, base_dir: str | None,
              cache_dir: str | None) -> dict:
    """Run one point in this process and store its outputs in ``folder``.

    Returns ``{"status", "error", "seconds", "cpu_seconds"}``; never raises for a simulation
    error (a SimcoreError ends the point failed with its message).
    """
    import inspect

    from simcore.analyses import get_kind
    from simcore.errors import SimcoreError

    t0, c0 = time.perf_counter(), time.process_time()
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.json").write_text(_dump(scenario))
    kind = get_kind(kind_name)
    try:
        case = kind.scenario_model.model_validate(scenario, context={"allow_files": True})
        params = inspect.signature(kind.simulate).parameters
        kwargs = {}
        if "base_dir" in params and base_dir is not None:
            kwargs["base_dir"] = base_dir
        if "cache_dir" in params and cache_dir is not None:
            kwargs["cache_dir"] = cache_dir
        result = kind.simulate(case, **kwargs)
    except SimcoreError as exc:
        (out / "error.txt").write_text(f"{type(exc).__name__}: {exc}\n")
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}",
                "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0}
    except Exception as exc:  # a bug: keep the traceback with the point
        (out / "error.txt").write_text(traceback.format_exc())
        return {"status": "failed", "error": f"internal error: {type(exc).__name__}: {exc}",
                "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0}
    (out / "summary.json").write_text(_dump(result.summary))
    for name, trace in result.traces.items():
        _save_npz(out / f"{name}.npz", {k: np.asarray(v) for k, v in trace.channels.items()})
    for name, png in result.figures.items():
        (out / f"{name}.png").write_bytes(png)
    return {"status": "succeeded", "error": None, "seconds": time.perf_counter() - t0,
            "cpu_seconds": time.process_time() - c0}


def load_point(folder: Path, index: int, values: dict, status: str, error: str | None,
               job_id: str | None = None) -> PointData:
    """A stored point (as :func:`run_point` left it) as :class:`PointData`."""
    summary, traces = None, {}
    if status == "succeeded":
        summary = json.loads((folder / "summary.json").read_text())
        for name in TABLE_TRACES:
            f = folder / f"{name}.npz"
            if f.is_file():
                with np.load(f, allow_pickle=False) as d:
                    traces[name] = {k: d[k] for k in d.files}
    return PointData(index, values, status, job_id or folder.name, error, summary, traces)


@dataclass
class StudyRun:
    """What :func:`run_study` did."""

    study: StudyDefinition
    out: Path
    points: list[dict] = field(default_factory=list)
    wall_time: float = 0.0
    figures: list[str] = field(default_factory=list)

    @property
    def counts(self) -> dict:
        c: dict = {}
        for p in self.points:
            c[p["status"]] = c.get(p["status"], 0) + 1
        return c

    @property
    def status(self) -> str:
        c = self.counts
        if c.get("succeeded", 0) == len(self.points):
            return "succeeded"
        if not c.get("succeeded"):
            return "failed"
        return "completed_with_failures"


def run_study(study: StudyDefinition, out: str | Path, *, workers: int = 2,
              cache_dir: str | Path | None = None, base_dir: str | Path | None = None,
              max_points: int = DEFAULT_MAX_POINTS, notes: list[str] | None = None,
              on_point=None, write_results: bool = True, named=None) -> StudyRun:
    """Run every point of ``study`` and write its results into ``out``.

    Parameters
    ----------
    workers : int
        Processes running points at the same time (1: in this process).
    cache_dir : path, optional
        Contact-table cache (default the kind's, ``$TW_TABLE_CACHE_DIR``).
    base_dir : path, optional
        Folder of relative profile and slice files of the scenarios.
    on_point : callable(index, dict), optional
        Called as each point ends, with its ``{"status", "error", "seconds"}``.
    write_results : bool
        Also write the table, figures and study.json (default).
    named : NamedStudy, optional
        The catalogue entry, for comparison.json.

    Raises
    ------
    StudyError
        When the study cannot be expanded (nothing is run then).
    """
    from simcore.analyses import get_kind

    out = Path(out)
    t0 = time.perf_counter()
    kind = get_kind(study.kind)
    points = expand(study, kind.scenario_model, max_points=max_points,
                    context={"allow_files": True})
    out.mkdir(parents=True, exist_ok=True)
    run = StudyRun(study, out)
    # points run without their own figures unless the study asks for them
    args = [(study.kind, point_scenario(study, p.scenario),
             str(out / "points" / f"{p.index:03d}"),
             None if base_dir is None else str(base_dir),
             None if cache_dir is None else str(cache_dir)) for p in points]
    results: dict[int, dict] = {}
    # the longest points first (they end the study otherwise)
    order = sorted(range(len(points)), key=lambda i: -point_cost(study.kind, points[i].scenario))
    points_run = [points[i] for i in order]
    args = [args[i] for i in order]
    if workers <= 1:
        for p, a in zip(points_run, args):
            results[p.index] = run_point(*a)
            if on_point:
                on_point(p.index, results[p.index])
        run.points = [{"index": p.index, "values": p.values, **results[p.index]}
                      for p in points]
        run.wall_time = time.perf_counter() - t0
        if write_results:
            write_study_results(run, notes=notes, named=named)
        return run
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(points)),
                                 mp_context=_pool_context()) as pool:
            pending = {pool.submit(run_point, *a): p.index for p, a in zip(points_run, args)}
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = pending.pop(fut)
                    try:
                        results[i] = fut.result()
                    except Exception as exc:  # the process died
                        results[i] = {"status": "failed", "seconds": None,
                                      "error": f"worker lost: {type(exc).__name__}: {exc}"}
                    if on_point:
                        on_point(i, results[i])
            run.points = [{"index": p.index, "values": p.values, **results[p.index]}
                          for p in points]
            run.wall_time = time.perf_counter() - t0
            if write_results:
                # the comparison figures (matplotlib, about a second each) are drawn
                # by the pool's processes while this one writes the table
                names = [spec.name for spec in figure_specs(study)]
                n = min(workers, len(names))
                drawn = []
                for part in (names[k::n] for k in range(n)):
                    try:
                        drawn.append((part, pool.submit(draw_figures, run.study, run.out,
                                                        run.points, part)))
                    except RuntimeError:  # a broken pool: drawn here instead
                        drawn.append((part, None))
                write_study_results(run, notes=notes, named=named, figures=drawn)
    return run


def _pool_context():
    """``fork`` where it is safe (POSIX, this process has no other thread), else
    ``spawn``.  A forked process starts with this one's imports, kernels and
    loaded tables: a 3-point seed-000 study took 8.7-9.1 s CPU in its two pool
    processes forked against 17.9 s spawned (load 16-17), with the same table.csv.
    Forking a process with threads can deadlock, so then the slower spawn."""
    import threading

    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _load_points(out: Path, points: list[dict]) -> list[PointData]:
    return [load_point(out / "points" / f"{p['index']:03d}", p["index"], p["values"],
                       p["status"], p.get("error")) for p in points]


def draw_figures(study: StudyDefinition, out: Path, points: list[dict],
                 names: list[str]) -> list[str]:
    """Draw the comparison figures ``names`` of the stored points into
    ``out/figures`` (in a pool process); returns the names drawn."""
    figs = build_figures(study, _load_points(out, points), names=names)
    (out / "figures").mkdir(exist_ok=True)
    for name, png in figs.items():
        (out / "figures" / f"{name}.png").write_bytes(png)
    return list(figs)


def write_study_results(run: StudyRun, notes: list[str] | None = None, named=None,
                        figures=None) -> None:
    """table.csv/json, figures/*.png, study.json (and comparison.json for a named study).

    ``figures``: ``(names, future)`` of :func:`draw_figures` already drawing
    those figures in another process (a future that fails or is None: drawn
    here); None: all drawn here.
    """
    out = run.out
    data = _load_points(out, run.points)
    table = build_table(run.study, data)
    (out / "table.csv").write_text(table.to_csv())
    (out / "table.json").write_text(_dump(table.to_json()))
    if figures is None:
        names = draw_figures(run.study, out, run.points, None)
    else:
        names = []
        for part, future in figures:
            try:
                names += future.result() if future is not None else []
            except Exception:  # the process died: draw them here
                future = None
            if future is None:
                names += draw_figures(run.study, out, run.points, part)
    run.figures = sorted(names)
    record = {"schema": "turnout-wear/study-run/1",
              "definition": run.study.model_dump(mode="json", by_alias=True),
              "status": run.status, "counts": run.counts, "wall_time_s": run.wall_time,
              "workers_cpu_count": os.cpu_count(), "notes": list(notes or []),
              "points": run.points, "figures": run.figures}
    if named is not None:
        from simcore.studies.compare import comparison_rows
        from simcore.studies.results import comparison_points

        comp = comparison_rows(named, comparison_points(run.study, data))
        (out / "comparison.json").write_text(_dump({"study": named.id, "source": named.source,
                                                    "rows": comp,
                                                    "differences": named.differences}))
        record["named_study"] = named.id
    (out / "study.json").write_text(_dump(record))
