"""The wing-raise tables kept as data files (simcore/turnout/tables) hold the values the
design module held as literals before they moved there."""

from __future__ import annotations

import hashlib
import json

import pytest

from simcore.errors import TurnoutDataError
from simcore.turnout import design

#: sha256 of repr([(u, raise), ...]) of the literal tables in simcore/turnout/design.py
#: before they moved to data files (computed from that version's module).
BEFORE = {
    "UK_WING_RAISE": ("6fd2a9f3d483170f77535094bd9517d383a5b980fd80bbde20412ebed0a1477b", 6),
    "MOVABLE_WING_RAISE": ("7b4686f1cd52f14eda45996431f317ccec666b7bb66527471b3bc31df8583a1a",
                           104),
}


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_wing_tables_are_bit_identical_to_the_literals(name):
    table = getattr(design, name)
    digest, n = BEFORE[name]
    assert len(table) == n
    assert all(type(u) is float and type(v) is float for u, v in table)
    assert hashlib.sha256(repr([(u, v) for u, v in table]).encode()).hexdigest() == digest


def test_wing_table_ratios():
    assert design.UK_CROSSING_RATIO == 9.25
    assert design.MOVABLE_WING_RAISE_RATIO == 12.0


def test_malformed_wing_table_names_the_file(tmp_path, monkeypatch):
    doc = json.loads((design.TABLES_DIR / "uk_wing_raise.json").read_text())
    doc["rows"] = [[0.0, 0.001], [0.0, 0.002]]
    (tmp_path / "uk_wing_raise.json").write_text(json.dumps(doc))
    monkeypatch.setattr(design, "TABLES_DIR", tmp_path)
    with pytest.raises(TurnoutDataError, match="uk_wing_raise.json.*rows"):
        design._wing_table_file("uk_wing_raise")
