"""Exporters: how a stored output is turned into a download.

A registry keyed by ``(output kind, format)``::

    @exporter("trace", "csv", media_type="text/csv")
    def trace_csv(data: bytes, output_meta: dict, params: ExportParams) -> bytes: ...

Add a format by registering a function; the outputs route and listing pick
it up.  Parameters that do not apply raise :class:`ExportError` (422).

An exporter reads the stored file, or with ``variant=`` a file stored beside it
and named in the output's ``meta["variants"]`` (a figure's SVG, drawn from the
same matplotlib figure as its PNG: :mod:`app.figures`); outputs without that
variant do not offer the format.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Callable

import numpy as np

from app.storage import npz_to_trace, trace_to_npz


class ExportError(ValueError):
    """A request parameter the exporter cannot honour."""

    def __init__(self, field: str, reason: str):
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason


@dataclass(frozen=True)
class ExportParams:
    channels: list[str] | None = None
    start: float | None = None
    stop: float | None = None

    @property
    def selects(self) -> bool:
        return self.channels is not None or self.start is not None or self.stop is not None


@dataclass(frozen=True)
class Exporter:
    output_kind: str
    format: str
    media_type: str
    extension: str
    func: Callable[[bytes, dict, ExportParams], bytes]
    #: the stored variant it reads (``meta["variants"][variant]``), None: the file itself
    variant: str | None = None
    #: which stored outputs it applies to (their metadata -> bool); None: every one
    applies: Callable[[dict], bool] | None = None


EXPORTERS: dict[tuple[str, str], Exporter] = {}
DEFAULT_FORMAT = {"summary": "json", "trace": "json", "figure": "png"}


def exporter(output_kind: str, fmt: str, media_type: str, extension: str | None = None,
             variant: str | None = None, applies: Callable[[dict], bool] | None = None):
    def register(func):
        EXPORTERS[(output_kind, fmt)] = Exporter(output_kind, fmt, media_type,
                                                 extension or fmt, func, variant, applies)
        return func
    return register


def variant_of(meta: dict | None, variant: str) -> dict | None:
    """``{"location", "size", "sha256"}`` of a stored variant of an output, or None."""
    found = ((meta or {}).get("variants") or {}).get(variant)
    return found if isinstance(found, dict) and found.get("location") else None


def _offers(e: Exporter, meta: dict | None) -> bool:
    """Whether an output with ``meta`` exports through ``e``: the stored variant it reads
    exists, and the output is one it applies to (e.g. profile files of profile traces)."""
    return ((e.variant is None or variant_of(meta, e.variant) is not None)
            and (e.applies is None or (meta is not None and e.applies(meta))))


def formats_for(output_kind: str, meta: dict | None = None, *,
                all_variants: bool = False) -> list[str]:
    """The formats an output of ``output_kind`` (with ``meta``) exports as; with
    ``all_variants`` every registered one (whether this output has the variant or not)."""
    return sorted(fmt for (kind, fmt), e in EXPORTERS.items() if kind == output_kind and (
        all_variants or _offers(e, meta)))


def get_exporter(output_kind: str, fmt: str | None, meta: dict | None = None,
                 field: str = "query.format") -> Exporter:
    """The exporter of ``fmt`` (default: the kind's default format) for an output
    with ``meta``; :class:`ExportError` naming ``field`` if it has none."""
    fmt = fmt or DEFAULT_FORMAT.get(output_kind)
    found = EXPORTERS.get((output_kind, fmt))
    # an output it does not apply to is refused by the exporter itself, with its own reason
    if found is None or (found.variant is not None and variant_of(meta, found.variant) is None):
        extra = (" (this figure was stored without one)" if found is not None else "")
        raise ExportError(field, f"this {output_kind} output exports as "
                          f"{', '.join(formats_for(output_kind, meta))}, not {fmt!r}{extra}")
    return found


# --- helpers ------------------------------------------------------------------------


def _no_selection(params: ExportParams, what: str) -> None:
    if params.selects:
        field = "query.channels" if params.channels is not None else "query.start"
        raise ExportError(field, f"channel and range selection apply to traces, not {what}")


def select_trace(data: bytes, params: ExportParams) -> tuple[dict[str, np.ndarray], dict]:
    """The trace's channels after channel and index-range selection.  The
    index channel is always included, first."""
    channels, meta = npz_to_trace(data)
    index = meta.get("index") or next(iter(channels))
    names = list(channels)
    if params.channels is not None:
        unknown = [c for c in params.channels if c not in channels]
        if unknown:
            raise ExportError("query.channels", f"unknown channel(s) {', '.join(unknown)}; "
                              f"available: {', '.join(names)}")
        names = [index] + [c for c in params.channels if c != index]
    if params.start is not None and params.stop is not None and params.start > params.stop:
        raise ExportError("query.start", "start must not exceed stop")
    mask = np.ones(len(channels[index]), dtype=bool)
    if params.start is not None:
        mask &= channels[index] >= params.start
    if params.stop is not None:
        mask &= channels[index] <= params.stop
    selected = {name: channels[name][mask] for name in names}
    meta = dict(meta, channels=names, length=int(mask.sum()))
    meta["units"] = {k: v for k, v in meta.get("units", {}).items() if k in selected}
    meta["description"] = {k: v for k, v in meta.get("description", {}).items() if k in selected}
    return selected, meta


def _json_number(value):
    value = float(value)
    return value if np.isfinite(value) else None


# --- built-in exporters ------------------------------------------------------------


@exporter("summary", "json", "application/json")
def summary_json(data: bytes, meta: dict, params: ExportParams) -> bytes:
    _no_selection(params, "the summary")
    return data


@exporter("figure", "png", "image/png")
def figure_png(data: bytes, meta: dict, params: ExportParams) -> bytes:
    _no_selection(params, "figures")
    return data


@exporter("figure", "svg", "image/svg+xml", variant="svg")
def figure_svg(data: bytes, meta: dict, params: ExportParams) -> bytes:
    _no_selection(params, "figures")
    return data


@exporter("trace", "json", "application/json")
def trace_json(data: bytes, meta: dict, params: ExportParams) -> bytes:
    channels, meta = select_trace(data, params)
    body = {
        "index": meta.get("index"),
        "length": meta["length"],
        "units": meta.get("units", {}),
        "description": meta.get("description", {}),
        "channels": {name: [_json_number(v) for v in values.tolist()]
                     for name, values in channels.items()},
    }
    return json.dumps(body, allow_nan=False, separators=(",", ":")).encode()


#: printf formats of the CSV columns by dtype: single-precision channels carry about 7
#: significant digits (what float32 holds), double-precision ones (the index) 12.
CSV_FLOAT32 = "%.7g"
CSV_FLOAT64 = "%.12g"


def _csv_format(values: np.ndarray) -> str:
    """The printf format of one column: floats at the precision their dtype holds,
    integers and booleans as integers, anything else as text."""
    kind = np.asarray(values).dtype
    if kind.kind == "f":
        return CSV_FLOAT32 if kind.itemsize <= 4 else CSV_FLOAT64
    return "%d" if kind.kind in "iub" else "%s"


#: a NaN cell (``%g`` writes ``nan``), to be left empty
_NAN_CELL = re.compile(r"(?<![^,\n])nan(?![^,\n])")


def _csv_cell(text: str) -> str:
    return '"' + text.replace('"', '""') + '"' if any(c in text for c in ',"\r\n') else text


@exporter("trace", "csv", "text/csv")
def trace_csv(data: bytes, meta: dict, params: ExportParams) -> bytes:
    """The trace as CSV: a row of channel names, a row of their units (``m``, ``N``,
    ``-``; empty where the trace names none), then one row per sample.  Single-precision
    channels are written with 7 significant digits, double-precision ones with 12,
    missing values (NaN) as empty cells.  Read it with
    ``pandas.read_csv(f, header=[0, 1])`` or ``skiprows=[1]``."""
    channels, meta = select_trace(data, params)
    names = list(channels)
    units = meta.get("units", {})
    lines = [",".join(_csv_cell(n) for n in names),
             ",".join(_csv_cell(str(units.get(n, ""))) for n in names)]
    row = ",".join(_csv_format(channels[n]) for n in names)
    columns = [[_csv_cell(str(v)) for v in channels[n].tolist()]
               if _csv_format(channels[n]) == "%s" else channels[n].tolist() for n in names]
    body = "\n".join(row % values for values in zip(*columns, strict=True))
    if body:
        lines.append(_NAN_CELL.sub("", body))
    return ("\n".join(lines) + "\n").encode()


@exporter("trace", "npz", "application/octet-stream")
def trace_npz(data: bytes, meta: dict, params: ExportParams) -> bytes:
    if not params.selects:
        return data
    channels, meta = select_trace(data, params)
    return trace_to_npz(channels, meta)


# profile files (MiniProf, SIMPACK, CSV, JSON) of the profile traces (wear_evolution)
from app.exporters import profiles as _profiles  # noqa: E402,F401

#: Every registered format, once each, in registration order: what the download
#: routes (``/v1/jobs/{id}/outputs/{name}``, ``POST /v1/signed-urls``, the signed
#: file route) accept as ``format``; which of them an output offers is
#: :func:`formats_for`'s answer.
EXPORT_FORMATS: tuple[str, ...] = tuple(dict.fromkeys(fmt for _, fmt in EXPORTERS))
