"""app/storage.py, app/jsonutil.py, app/exporters."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
from hypothesis import given, strategies as st

from app import exporters
from app.exporters import ExportError, ExportParams, select_trace
from app.jsonutil import canonical_json, input_hash, to_jsonable
from app.storage import (ChecksumMismatch, npz_to_trace, read_verified, trace_to_npz,
                         write_atomic)


def test_atomic_write_and_verified_read(tmp_path):
    stored = write_atomic(tmp_path, "job/a1/x.bin", b"hello")
    assert stored.size == 5 and stored.sha256 == hashlib.sha256(b"hello").hexdigest()
    assert read_verified(tmp_path, stored.location, stored.sha256) == b"hello"
    write_atomic(tmp_path, "job/a1/x.bin", b"world")  # replaces in one step
    with pytest.raises(ChecksumMismatch):
        read_verified(tmp_path, stored.location, stored.sha256)
    assert [p.name for p in (tmp_path / "job" / "a1").iterdir()] == ["x.bin"]  # no temp left


@given(st.lists(st.floats(allow_nan=False, width=64), min_size=1, max_size=50))
def test_npz_round_trip(values):
    channels = {"s": np.arange(len(values), dtype=float), "v": np.array(values)}
    back, meta = npz_to_trace(trace_to_npz(channels, {"index": "s", "channels": ["s", "v"]}))
    assert list(back) == ["s", "v"] and meta["index"] == "s"
    np.testing.assert_array_equal(back["v"], channels["v"])


def test_reserved_channel_name():
    with pytest.raises(ValueError):
        trace_to_npz({"__meta__": np.zeros(2)}, {})


def test_to_jsonable_and_hash():
    value = {"a": np.float64(1.5), "b": (1, 2), "c": np.arange(3), "d": float("nan"),
             "e": np.int32(4), "f": {"g": np.bool_(True)}}
    assert to_jsonable(value) == {"a": 1.5, "b": [1, 2], "c": [0, 1, 2], "d": None, "e": 4,
                                  "f": {"g": True}}
    assert canonical_json({"b": 1, "a": 2}) == '{"a":2,"b":1}'
    assert input_hash("k", {"x": 1, "y": 2}) == input_hash("k", {"y": 2, "x": 1})
    assert input_hash("k", {"x": 1}) != input_hash("j", {"x": 1})
    with pytest.raises(TypeError):
        to_jsonable(object())


def _trace():
    s = np.linspace(0, 1, 11)
    return trace_to_npz({"s": s, "a": s ** 2, "b": -s},
                        {"index": "s", "channels": ["s", "a", "b"],
                         "units": {"s": "m", "a": "m2", "b": "m"}})


def test_selection_keeps_the_index_and_applies_the_range():
    channels, meta = select_trace(_trace(), ExportParams(channels=["b"], start=0.25, stop=0.55))
    assert list(channels) == ["s", "b"] and meta["units"] == {"s": "m", "b": "m"}
    np.testing.assert_allclose(channels["s"], [0.3, 0.4, 0.5])
    with pytest.raises(ExportError):
        select_trace(_trace(), ExportParams(channels=["zz"]))


def test_registry_lists_and_rejects_formats():
    assert exporters.formats_for("trace") == ["csv", "json", "npz"]
    assert exporters.get_exporter("trace", None).format == "json"
    with pytest.raises(ExportError) as exc:
        exporters.get_exporter("figure", "json")
    assert exc.value.field == "query.format"


def test_csv_and_json_exports_agree():
    data = _trace()
    csv_rows = exporters.trace_csv(data, {}, ExportParams()).decode().splitlines()
    body = json.loads(exporters.trace_json(data, {}, ExportParams()))
    assert csv_rows[:2] == ["s,a,b", "m,m2,m"] and len(csv_rows) == 2 + 11
    assert [float(v) for v in csv_rows[5].split(",")] == pytest.approx(
        [body["channels"][c][3] for c in ("s", "a", "b")], rel=1e-12)


def test_csv_has_a_units_row_and_the_precision_of_each_channel():
    """Single-precision channels with 7 significant digits (no float32->float64 noise
    such as 0.30000001192092896), the double index with 12, NaN as an empty cell,
    integers as integers, a channel without a unit as an empty unit cell."""
    s = np.array([0.0, 0.1, 1.0 / 3.0, 2.0])
    f = np.array([0.3, np.nan, 1.23456789e-9, 98765.4321], dtype=np.float32)
    n = np.array([1, 2, 3, 4], dtype=np.int64)
    data = trace_to_npz({"s": s, "f": f, "n": n},
                        {"index": "s", "channels": ["s", "f", "n"], "units": {"s": "m", "f": "N"}})
    rows = exporters.trace_csv(data, {}, ExportParams()).decode().splitlines()
    assert rows[0] == "s,f,n" and rows[1] == "m,N,"
    assert rows[2:] == ["0,0.3,1", "0.1,,2", "0.333333333333,1.234568e-09,3", "2,98765.43,4"]
    back = np.array([float(r.split(",")[1] or "nan") for r in rows[2:]], dtype=np.float32)
    np.testing.assert_allclose(back, f, rtol=5e-7)  # float32 values within their precision
    # a range with no samples: the two header rows only
    empty = exporters.trace_csv(data, {}, ExportParams(start=5.0)).decode()
    assert empty == "s,f,n\nm,N,\n"


def test_trace_file_holds_the_channels_and_their_metadata():
    from simcore.analyses.base import Trace

    from app.storage import trace_file

    tr = Trace({"s": np.array([0.0, 1.0]), "y": np.array([2.0, 3.0])}, {"s": "m", "y": "N"},
               "s", {"y": "a force"})
    data, meta = trace_file(tr)
    channels, back = npz_to_trace(data)
    assert meta == back == {"index": "s", "channels": ["s", "y"], "units": {"s": "m", "y": "N"},
                            "description": {"y": "a force"}, "length": 2}
    np.testing.assert_array_equal(channels["y"], [2.0, 3.0])


def _literal_values(tp) -> set:
    """The values of every ``Literal`` inside a (possibly Annotated / Optional) type."""
    from typing import Literal, get_args, get_origin

    if get_origin(tp) is Literal:
        return set(get_args(tp))
    found = set()
    for arg in get_args(tp):
        found |= _literal_values(arg)
    return found


def test_download_routes_accept_every_registered_format():
    """The outputs route, the signed-URL request and the signed file route take the
    formats the exporter registry has, no more and no fewer (profile formats included)."""
    from typing import get_type_hints

    from app.api.routes.outputs import download_output
    from app.web.routes import SignedUrlRequest, signed_job_output

    registered = {fmt for _, fmt in exporters.EXPORTERS}
    assert {"profile_csv", "whl", "svg", "npz"} <= registered
    accepted = {
        "outputs route": get_type_hints(download_output, include_extras=True)["format"],
        "signed-URL request": SignedUrlRequest.model_fields["format"].annotation,
        "signed file route": get_type_hints(signed_job_output, include_extras=True)["format"],
    }
    for where, tp in accepted.items():
        assert _literal_values(tp) == registered, where
    assert len(exporters.EXPORT_FORMATS) == len(registered)
