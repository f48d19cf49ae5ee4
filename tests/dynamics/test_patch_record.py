"""The per-patch record layout (simcore.dynamics.patch_record): one definition
that the kernels, wear and indices share, with a unit for every column."""

from __future__ import annotations

import numpy as np
import pytest

from simcore.dynamics import patch_record as pr


def test_every_column_has_one_index_a_name_and_a_unit():
    names = [name for name, _, _ in pr.PATCH_FIELDS]
    assert len(names) == len(set(names)) == pr.NPR
    # PR_<name> is the column of field <name>, in order
    assert [getattr(pr, f"PR_{name}") for name in names] == list(range(pr.NPR))
    assert all(unit and meaning for _, unit, meaning in pr.PATCH_FIELDS)
    assert pr.PATCH_UNITS["N"] == "N" and pr.PATCH_UNITS["DELTA"] == "rad"
    # every column is documented in the module's table
    for name in names:
        assert f"PR_{name} " in pr.__doc__, name


def test_the_kernels_and_the_wear_code_use_this_layout():
    from simcore.dynamics import kernels
    from simcore.wear import pass_inputs, pass_stats

    for name, _, _ in pr.PATCH_FIELDS:
        assert getattr(kernels, f"PR_{name}") == getattr(pr, f"PR_{name}")
    assert kernels.NPR == pass_inputs.NPR == pr.NPR
    assert pass_stats.PR_FX == pr.PR_FX


def test_structured_view_names_the_columns():
    patch = np.arange(2 * 3 * (pr.NPR + 2), dtype=float).reshape(2, 3, pr.NPR + 2)
    rec = pr.as_records(patch)
    assert rec.shape == (2, 3) and rec.dtype == pr.PATCH_DTYPE
    np.testing.assert_array_equal(rec["N"], patch[..., pr.PR_N])
    np.testing.assert_array_equal(rec["X"], patch[..., pr.PR_X])
    np.testing.assert_array_equal(rec["PART"], patch[..., pr.PR_PART])


def test_too_few_columns_is_refused():
    with pytest.raises(ValueError, match="at least 19 columns"):
        pr.as_records(np.zeros((4, pr.NPR - 1)))


def test_readers_take_the_columns_from_patch_record():
    """Outside the kernels (which write the record) nothing reads the PR_* columns
    through ``simcore.dynamics.kernels``: they come from their owner."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    here = Path(__file__).resolve()
    offenders = []
    for top in ("simcore", "tests", "benchmarks", "app"):
        for path in (root / top).rglob("*.py"):
            if path.resolve() == here or path.name == "kernels.py":
                continue
            tree = ast.parse(path.read_text(encoding="utf-8"))
            aliases = {"simcore.dynamics.kernels"}
            for node in ast.walk(tree):
                if isinstance(node, ast.ImportFrom) and node.module == "simcore.dynamics":
                    aliases |= {a.asname or a.name for a in node.names if a.name == "kernels"}
                if isinstance(node, ast.ImportFrom) and node.module == "simcore.dynamics.kernels":
                    if any(a.name.startswith("PR_") or a.name == "NPR" for a in node.names):
                        offenders.append(f"{path.relative_to(root)}:{node.lineno}")
            for node in ast.walk(tree):
                if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                        and node.value.id in aliases
                        and (node.attr.startswith("PR_") or node.attr == "NPR")):
                    offenders.append(f"{path.relative_to(root)}:{node.lineno}")
    assert offenders == []
