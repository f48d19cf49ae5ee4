"""The ``wear_evolution`` job kind: simulate, result building, figures.

Result (schema ``turnout-wear/wear-evolution-result/1``, docs/wear-evolution.md):

* ``summary.limit_summary``: one row per limit reached,
  ``{part, limit, reached_at_passes, reached_at_mgt, reached_on_date}``, in
  the order reached (what a planning system reads; the same rows, with the
  measured value and step, are ``summary.limit_crossings`` for the
  ``wear_evolution.limit_reached`` webhook);
* ``summary.steps``: passes, tonnes, date and the measures at every step;
* traces: ``evolution`` (measures against step / MGT / passes),
  ``wheel_profile_<wheel>`` (the profile at every step: ``y_step<k>``,
  ``z_step<k>``), ``rail_profile_<side>_<part>`` (design and worn profile at
  the part's most worn bin, every step), ``rail_wear_<side>_<part>`` (height
  loss across the part at its most worn bin, every step);
* figures: wheel profile overlays with the Sd/Sh gauges, rail profile
  overlays, wear against tonnage with the limits;
* :func:`profile_files` writes every step's profiles as MiniProf
  (``.whl``/``.ban``), SIMPACK (``.prw``/``.prr``), CSV and JSON.

A profile that becomes invalid ends the job with :class:`EvolutionFailed`
(step and part named) whose ``partial`` holds the result of the steps before.
"""

from __future__ import annotations

import io
import re

import numpy as np

from simcore.analyses.base import AnalysisKind, AnalysisResult, Trace, json_float
from simcore.evolution.loop import Evolution, EvolutionFailed, History
from simcore.evolution.quality import evolution_quality
from simcore.evolution.scenario import EXAMPLE, SCHEMA_OUT, WearEvolutionCase

__all__ = ["KIND", "build_result", "profile_files", "run_evolution", "simulate"]


def simulate(case: WearEvolutionCase, on_progress=None, should_stop=None) -> AnalysisResult:
    """Run the evolution of ``case``; see the module docstring."""
    if case.line is not None:
        from simcore.evolution.plain import line_evolution

        evo = line_evolution(case, on_progress=on_progress, should_stop=should_stop)
    else:
        evo = Evolution(case, on_progress=on_progress, should_stop=should_stop)
    return run_evolution(evo)


def run_evolution(evo: Evolution) -> AnalysisResult:
    """Run a prepared :class:`Evolution` (tests inject their pass model) into a result.

    Raises
    ------
    EvolutionFailed
        With ``partial``: the result of the steps before the failing one.
    """
    case = evo.case
    try:
        hist = evo.run()
    except EvolutionFailed as exc:
        exc.partial = build_result(case, evo, exc.history, figures=case.figures)
        raise
    return build_result(case, evo, hist, figures=case.figures)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return json_float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    return x


def build_result(case: WearEvolutionCase, evo: Evolution, hist: History, *,
                 figures: bool = True) -> AnalysisResult:
    steps = hist.steps
    n_steps = max(len(steps) - 1, 0)
    cons = dict(hist.conservation)
    if cons.get("archard_wheel_m3"):
        cons["wheel_removed_over_archard"] = cons["removed_wheel_m3"] / cons["archard_wheel_m3"]
    if cons.get("archard_rail_m3"):
        cons["rail_map_over_archard"] = cons["map_rail_m3"] / cons["archard_rail_m3"]
    per_step = {k: v / max(n_steps, 1) for k, v in evo.seconds.items()}
    where = "turnout" if case.line is None else "run window of the plain line"
    limit_summary = [{k: c[k] for k in ("part", "limit", "reached_at_passes", "reached_at_mgt",
                                         "reached_on_date")} for c in hist.crossings]
    summary = {
        "schema": SCHEMA_OUT,
        "case": case.name,
        "status": hist.status,
        "partial": hist.status != "completed",
        "stop_reason": hist.stop_reason,
        "failure": hist.failure,
        "units": "mm for wear measures and limits; MGT = 1e6 gross tonnes; days",
        "traffic": [{"item": i, "name": t.name or f"traffic {i}",
                     "vehicle": t.vehicle.catalogue or "custom",
                     "load_state": t.vehicle.load_state, "speed_kmh": t.speed_kmh,
                     "route": case.item_route(i)[0],
                     "direction": case.item_route(i)[1],
                     "passes_per_day": evo.ppd[i], "fleet_size": t.fleet_size,
                     "mass_t": evo.masses[i] / 1e3} for i, t in enumerate(case.traffic)],
        "passes_per_day": float(sum(evo.ppd)),
        "mgt_per_day": evo.mgt_per_day(),
        "horizon_days": evo.horizon_days(),
        "limit_summary": limit_summary,
        "limit_crossings": hist.crossings,
        "events": hist.events,
        "steps": steps,
        "final": steps[-1] if steps else None,
        "conservation": cons,
        "timing": {"total_s": evo.seconds, "per_step_s": per_step,
                   "tables": evo.memo.stats if evo.memo is not None else None,
                   "table_updates": evo.table_updates,
                   "table_tolerance_mm": case.step.table_tolerance_mm},
        "pass_info": hist.pass_info,
        "method": {
            "loop": "fixed profiles per step, Archard/KTH depth distributions, scaled step, "
                    "smoothing, removal normal to the surface [Jendel2002], [Bosso2022]",
            "rail_max_depth_mm": case.step.rail_max_depth_mm,
            "wheel_max_depth_mm": case.step.wheel_max_depth_mm,
            "smoothing": f"moving average, {case.step.smoothing_mm:g} mm wide",
            "depth_mapping": case.step.depth_mapping,
            "rate_change_tolerance_mm": case.step.rate_change_tolerance_mm,
            "integration": case.step.integration,
            "heun_predictor_passes": evo.heun_passes,
            "rate_change_halvings": evo.rate_halvings,
            "rate_change_not_smooth_steps": evo.rate_not_smooth,
            "lateral_wander": _wander_summary(case.wander, evo.wander_passes),
            "rail_smoothing_along": (f"moving average along the route, {evo.along_route_bins()} "
                                     "rail bins wide" if evo.along_route_bins() > 1 else "none"),
            "wheel_mileage": f"only the wear made in the {where} is counted; a wheel sees "
                             "passes_per_day / fleet_size passes a day",
        },
        "quality": evolution_quality(steps, hist.crossings, evo.rate_not_smooth,
                                     hist.pass_info),
        "line": None if case.line is None else case.line.model_dump(),
        "simplifications": [
            ("rail wear is kept per physical rail part (facing side, part name) along the "
             "turnout's base (facing) coordinate, which every route and direction of the mix "
             "shares; rail sides in the results are those of a vehicle running facing")
            if case.line is None else
            ("the plain line's rails are one part each ('rail', left and right), binned along "
             "the line; with an irregularity each pass runs on its own realisation "
             "(a statistically uniform line, not a surveyed stretch)"),
            f"the wheel wear outside the {where} is not counted",
            ("rail wear is binned along the route (numerics.rail_ds_bin) and applied to the "
            "tabulated cross-sections; wear between two tabulated sections is not seen"),
            ("rail parts are updated as height fields (height loss at fixed lateral position, "
            "the first-order equivalent of removal along the normal)"),
        ],
    }
    summary = _jsonable(summary)
    traces = _traces(hist, evo)
    figs = _figures(case, hist, evo) if figures and steps else {}
    metrics = {"steps": float(n_steps), "final_mgt": float(evo.mgt),
               "limits_reached": float(len(hist.crossings))}
    if hist.crossings:
        metrics["first_limit_mgt"] = float(hist.crossings[0]["reached_at_mgt"])
    return AnalysisResult(summary=summary, traces=traces, figures=figs, metrics=metrics)


def _wander_summary(wander, passes: int) -> dict | None:
    """The summary's ``method.lateral_wander``: the spread of the passes' initial lateral
    position (sd [mm], quadrature offsets [mm] and weights) and the passes it ran, or None."""
    if wander is None:
        return None
    offsets, weights = wander.nodes()
    return {"sd_mm": wander.sd_mm, "points": wander.points,
            "offsets_mm": [1e3 * y for y in offsets], "weights": weights, "passes": passes}


def _safe(label: str) -> str:
    """An output name part from a part label: the platform takes letters, digits, ``_`` and
    ``-`` (a route mix names the plain rails ``rail(through)``, ``rail(diverging)``)."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", label).strip("_")


def _traces(hist: History, evo: Evolution) -> dict[str, Trace]:
    out = {}
    steps = hist.steps
    if not steps:
        return out
    ch = {"step": np.array([s["step"] for s in steps], float),
          "mgt": np.array([s["mgt"] for s in steps], float),
          "passes": np.array([s["passes"] for s in steps], float),
          "days": np.array([s["days"] for s in steps], float)}
    units = {"step": "-", "mgt": "MGT", "passes": "-", "days": "d"}
    for label in steps[0]["wheels"]:
        for m in ("Sd", "Sh", "qR"):
            ch[f"{_safe(label)}_{m}"] = np.array([s["wheels"][label][m] for s in steps], float)
            units[f"{_safe(label)}_{m}"] = "mm"
    parts = sorted({p for s in steps for p in s["rails"]})
    for p in parts:
        for m in ("vertical_mm", "lateral_mm"):
            name = f"{_safe(p)}_{m.replace('_mm', '')}"
            ch[name] = np.array([s["rails"].get(p, {}).get(m, 0.0) for s in steps], float)
            units[name] = "mm"
    out["evolution"] = Trace(ch, units, "step")
    for label, profs in hist.wheel_profiles.items():
        n = profs[0].n_points
        if any(p.n_points != n for p in profs):
            continue
        c = {"point": np.arange(n, dtype=float)}
        u = {"point": "-"}
        for k, p in enumerate(profs):
            c[f"y_step{k}"], c[f"z_step{k}"] = p.y, p.z
            u[f"y_step{k}"] = u[f"z_step{k}"] = "m"
        out[f"wheel_profile_{_safe(label)}"] = Trace(c, u, "point", {
            "point": f"wheel {label}, profile points in the wheel's own frame (EN 13715 S, "
                     "z = -F) at every step"})
    for part, rows in hist.rail_profiles.items():
        # one trace per part: design and worn profile at every step, both resampled at
        # the same RAIL_PROFILE_POINTS fractions of the design's length (the design
        # section may differ from step to step: its most worn bin moves)
        c = {"point": np.arange(RAIL_PROFILE_POINTS, dtype=float)}
        u = {"point": "-"}
        where = []
        for step, s, design, worn in rows:
            (yd, zd), (yw, zw) = _pair_resample(design, worn, RAIL_PROFILE_POINTS)
            c[f"y_design_step{step}"], c[f"z_design_step{step}"] = yd, zd
            c[f"y_step{step}"], c[f"z_step{step}"] = yw, zw
            for k in ("y_design", "z_design", "y", "z"):
                u[f"{k}_step{step}"] = "m"
            where.append(f"step {step}: s = {s:.2f} m")
        out[f"rail_profile_{_safe(part)}"] = Trace(c, u, "point", {
            "point": f"rail {part}, design and worn profile (own frame, + field side, z up) "
                     f"at its most worn bin: {'; '.join(where)}"})
    y = evo.worn.rail.y
    for part, rows in hist.rail_rows.items():
        c = {"y": y}
        u = {"y": "m"}
        d = {"y": "lateral position on the rail profile (own frame, + field side)"}
        for step, s, row in rows:
            c[f"depth_step{step}"] = row
            u[f"depth_step{step}"] = "m"
            d[f"depth_step{step}"] = f"height loss at s = {s:.2f} m (most worn bin) after " \
                                     f"step {step}"
        out[f"rail_wear_{_safe(part)}"] = Trace(c, u, "y", d)
    return out


#: Points of each rail profile in the rail_profile traces.
RAIL_PROFILE_POINTS = 600


def _pair_resample(design, worn, n: int):
    """Both profiles (same point count, point i of ``worn`` = point i of ``design``
    worn) at ``n`` points evenly spaced along the design's length."""
    seg = np.hypot(np.diff(design.y), np.diff(design.z))
    t = np.concatenate([[0.0], np.cumsum(seg)])
    keep = np.concatenate([[True], seg > 0])
    tq = np.linspace(0.0, t[-1], n)
    return ((np.interp(tq, t[keep], design.y[keep]), np.interp(tq, t[keep], design.z[keep])),
            (np.interp(tq, t[keep], worn.y[keep]), np.interp(tq, t[keep], worn.z[keep])))


def _chosen_steps(case, n: int) -> list[int]:
    if case.output_steps:
        return sorted({k for k in case.output_steps if 0 <= k < n})
    return sorted({0, n // 2, n - 1})


def _figures(case, hist: History, evo: Evolution) -> dict[str, bytes]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs = {}
    steps = hist.steps
    chosen = _chosen_steps(case, len(steps))
    lim = case.limits
    # wheel overlays: the first wheel of each item's leading wheelset, both sides
    for label, profs in list(hist.wheel_profiles.items())[:4]:
        fig, ax = plt.subplots(figsize=(7, 4))
        for k in chosen:
            if k < len(profs):
                p = profs[k]
                ax.plot(1e3 * p.y, 1e3 * p.z, lw=1, label=f"step {k}, "
                        f"{steps[k]['mgt']:.3g} MGT")
        p0 = profs[0]
        back = 1e3 * float(p0.y.min())
        ax.axvline(back + lim.wheel.sd_min_mm, color="r", ls="--", lw=0.8,
                   label=f"Sd limit {lim.wheel.sd_min_mm:g} mm (from the flange back)")
        ax.axhline(-lim.wheel.sh_max_mm + 1e3 * float(np.interp(0.0, p0.y, p0.z)), color="m",
                   ls=":", lw=0.8, label=f"Sh limit {lim.wheel.sh_max_mm:g} mm")
        ax.set_xlabel("S [mm]")
        ax.set_ylabel("z = -F [mm]")
        ax.set_title(f"wheel {label}")
        ax.legend(fontsize=7)
        figs[f"wheel_profiles_{_safe(label)}"] = _png(fig, plt)
    # rail wear overlays
    for part, rows in list(hist.rail_rows.items())[:6]:
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for step, s, row in rows:
            if step in chosen or step == rows[-1][0]:
                ax.plot(1e3 * evo.worn.rail.y, 1e3 * row, lw=1, label=f"step {step}, "
                        f"s = {s:.1f} m")
        ax.set_xlabel("y on the rail profile [mm]")
        ax.set_ylabel("height loss [mm]")
        ax.set_title(f"rail {part}: wear across the head at its most worn bin")
        ax.legend(fontsize=7)
        figs[f"rail_wear_overlay_{_safe(part)}"] = _png(fig, plt)
    # depth against tonnage
    mgt = np.array([s["mgt"] for s in steps])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for part in sorted({p for s in steps for p in s["rails"]}):
        v = [s["rails"].get(part, {}).get("vertical_mm", 0.0) for s in steps]
        lat = [s["rails"].get(part, {}).get("lateral_mm", 0.0) for s in steps]
        if max(v + lat) > 0:
            axes[0].plot(mgt, v, label=f"{part} vertical")
            axes[0].plot(mgt, lat, ls="--", label=f"{part} lateral")
    for name, rl in lim.rail.items():
        if any(p.endswith("." + name) for s in steps for p in s["rails"]):
            axes[0].axhline(rl.vertical_mm, color="grey", lw=0.6, ls=":")
            axes[0].axhline(rl.lateral_mm, color="grey", lw=0.6, ls="--")
            axes[0].annotate(f"{name} limits: vertical {rl.vertical_mm:g} (:), lateral "
                             f"{rl.lateral_mm:g} mm (--)", (0.01, rl.lateral_mm),
                             xycoords=("axes fraction", "data"), fontsize=6)
    axes[0].set_xlabel("MGT")
    axes[0].set_ylabel("rail wear [mm]")
    axes[0].legend(fontsize=6)
    for label in list(steps[0]["wheels"])[:8]:
        axes[1].plot(mgt, [s["wheels"][label]["Sd"] for s in steps], label=f"{label} Sd")
    axes[1].axhline(lim.wheel.sd_min_mm, color="r", ls="--", lw=0.8, label="Sd limit")
    axes[1].set_xlabel("MGT")
    axes[1].set_ylabel("Sd [mm]")
    axes[1].legend(fontsize=6)
    figs["wear_vs_tonnage"] = _png(fig, plt)
    return figs


def _png(fig, plt) -> bytes:
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return buf.getvalue()


def profile_files(result: AnalysisResult, steps: list[int] | None = None) -> dict[str, str]:
    """Every (or the chosen) step's wheel profiles and rail wear as files.

    Wheels: ``<wheel>_step<k>.whl`` (MiniProf), ``.prw`` (SIMPACK), ``.csv``,
    ``.json``.  Rails: ``<side>_<part>_step<k>.ban`` / ``.prr`` / ``.csv`` /
    ``.json``, the worn profile at the part's most worn bin of that step, and
    the height-loss rows (``rail_wear_<part>.csv``).

    Returns
    -------
    dict
        File name -> text.
    """
    from simcore.profiles.formats import profile_to_text
    from simcore.profiles.profile import Profile

    out = {}
    for name, tr in result.traces.items():
        if name.startswith("wheel_profile_"):
            label = name[len("wheel_profile_"):]
            ks = sorted(int(c[len("y_step"):]) for c in tr.channels if c.startswith("y_step"))
            for k in ks if steps is None else [k for k in ks if k in steps]:
                p = Profile("wheel", tr.channels[f"y_step{k}"], tr.channels[f"z_step{k}"],
                            name=f"{label} step {k}")
                for ext, fmt in ((".whl", "miniprof"), (".prw", "simpack"), (".csv", "csv"),
                                 (".json", "json")):
                    out[f"{label}_step{k}{ext}"] = profile_to_text(p, fmt)
        elif name.startswith("rail_profile_"):
            label = name[len("rail_profile_"):]
            ks = sorted(int(c[len("y_step"):]) for c in tr.channels if c.startswith("y_step"))
            for k in ks if steps is None else [k for k in ks if k in steps]:
                p = Profile("rail", tr.channels[f"y_step{k}"], tr.channels[f"z_step{k}"],
                            name=f"{label} step {k}")
                for ext, fmt in ((".ban", "miniprof"), (".prr", "simpack"), (".csv", "csv"),
                                 (".json", "json")):
                    out[f"{label}_step{k}{ext}"] = profile_to_text(p, fmt)
        elif name.startswith("rail_wear_"):
            cols = list(tr.channels)
            lines = [",".join(cols)]
            arr = np.column_stack([tr.channels[c] for c in cols])
            lines += [",".join(f"{v:.9g}" for v in row) for row in arr]
            out[f"{name}.csv"] = "\n".join(lines) + "\n"
    return out


KIND = AnalysisKind(
    name="wear_evolution",
    scenario_model=WearEvolutionCase,
    simulate=simulate,
    description="Wheel and rail profiles wear pass by pass (Archard/KTH, scaled steps, "
                "smoothing, removal normal to the surface) until their maintenance limits "
                "(EN 15313 Sd/Sh/qR, rail head wear per part): limit dates, profiles per "
                "step, wear against tonnage.",
    example=EXAMPLE,
)
