"""Imports only point down.

* Inside simcore: a module of one layer imports only layers below it, in the
  order that ``simcore/__init__.py`` states (:data:`simcore.LAYERS`), and the
  base modules (:data:`simcore.BASE_MODULES`); peers do not import each other.
* simcore imports nothing of the service (``app``, ``worker``) nor of HTTP,
  Celery or SQL libraries.
* The service has no import circle between ``app`` and ``worker`` modules
  (the dispatcher and the Celery application once imported each other).

Every ``import`` statement counts, also those inside functions (a deferred
import is still a dependency).  The checks read the source with :mod:`ast`
and import nothing.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import simcore

ROOT = Path(__file__).resolve().parents[1]
SIMCORE = ROOT / "simcore"

#: Third-party packages of the service side that simcore must not use.
SERVICE_LIBRARIES = {"fastapi", "starlette", "celery", "kombu", "redis", "sqlalchemy",
                     "alembic", "psycopg", "psycopg2", "httpx", "uvicorn", "app", "worker"}


def _rank() -> dict[str, int]:
    return {name: level for level, peers in enumerate(simcore.LAYERS) for name in peers}


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = ".".join(path.relative_to(ROOT).with_suffix("").parts[:-1])
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            found.append((node.lineno, name))
            # "from simcore import wear" imports the layer wear
            if name == "simcore":
                found += [(node.lineno, f"simcore.{a.name}") for a in node.names]
    return found


def _layer_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "simcore" else None


def _simcore_files() -> list[Path]:
    return sorted(p for p in SIMCORE.rglob("*.py") if "__pycache__" not in p.parts)


def layering_violations() -> list[str]:
    """Every import inside simcore that points up, sideways, or out to the service."""
    rank = _rank()
    bad = []
    for path in _simcore_files():
        rel = path.relative_to(ROOT).as_posix()
        own = path.relative_to(SIMCORE).parts[0].removesuffix(".py")
        for line, module in _imports(path):
            top = module.split(".")[0]
            if top in SERVICE_LIBRARIES:
                bad.append(f"{rel}:{line}: simcore imports {module} (service side)")
                continue
            target = _layer_of(module)
            if target is None or target == own or target in simcore.BASE_MODULES:
                continue
            if own == "__init__":
                continue
            if own in simcore.BASE_MODULES:
                if target != "errors":
                    bad.append(f"{rel}:{line}: base module {own} imports {module}")
                continue
            if own not in rank:
                bad.append(f"{rel}: {own} is not a layer of simcore.LAYERS")
                continue
            if target not in rank:
                bad.append(f"{rel}:{line}: imports {module}, not in simcore.LAYERS")
            elif rank[target] >= rank[own]:
                way = "sideways (peer)" if rank[target] == rank[own] else "up"
                bad.append(f"{rel}:{line}: {own} imports {module}: points {way}")
    return bad


def test_every_simcore_package_is_a_layer_or_a_base_module():
    rank = _rank()
    packages = {p.name for p in SIMCORE.iterdir() if (p / "__init__.py").exists()}
    modules = {p.stem for p in SIMCORE.glob("*.py")} - {"__init__"}
    assert packages <= set(rank), sorted(packages - set(rank))
    assert modules <= set(simcore.BASE_MODULES), sorted(modules - set(simcore.BASE_MODULES))


def test_the_docstring_states_the_layers_in_order():
    doc = simcore.__doc__
    positions = [doc.index(f"\n    {name} ") for peers in simcore.LAYERS for name in peers]
    assert positions == sorted(positions)


def test_simcore_imports_only_point_down():
    assert layering_violations() == []


@pytest.mark.parametrize("source, expected", [
    ("from simcore.analyses.base import AnalysisResult\n", "points up"),
    ("def f():\n    from simcore.dynamics import kernels\n", "points up"),
    ("from simcore.vehicle.model import Body\n", "sideways"),
    ("import sqlalchemy\n", "service side"),
])
def test_the_check_catches_an_upward_import(tmp_path, monkeypatch, source, expected):
    """A module of the turnout layer that imports upward is reported (the
    check runs on a copy of the tree with one extra module)."""
    import shutil

    tree = tmp_path / "simcore"
    shutil.copytree(SIMCORE, tree, ignore=shutil.ignore_patterns("__pycache__", "*.json"))
    (tree / "turnout" / "zz_bad.py").write_text(source, encoding="utf-8")
    globals_ = globals()
    monkeypatch.setitem(globals_, "ROOT", tmp_path)
    monkeypatch.setitem(globals_, "SIMCORE", tree)
    found = layering_violations()
    assert len(found) == 1 and "zz_bad.py" in found[0] and expected in found[0], found


# --------------------------------------------------------------------------
# The service: no import circle between app and worker modules
# --------------------------------------------------------------------------

def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _service_graph() -> dict[str, set[str]]:
    files = [p for top in ("app", "worker") for p in (ROOT / top).rglob("*.py")
             if "__pycache__" not in p.parts]
    names = {_module_name(p) for p in files}
    graph = {}
    for path in files:
        deps = set()
        for _, module in _imports(path):
            # the longest known module that the import names
            parts = module.split(".")
            for n in range(len(parts), 0, -1):
                if ".".join(parts[:n]) in names:
                    deps.add(".".join(parts[:n]))
                    break
        graph[_module_name(path)] = deps - {_module_name(path)}
    return graph


def _reaches(graph, start, goal) -> bool:
    seen, todo = set(), [start]
    while todo:
        node = todo.pop()
        if node == goal:
            return True
        if node not in seen:
            seen.add(node)
            todo += [d for d in graph.get(node, ()) if not d.endswith("__init__")]
    return False


def test_dispatcher_and_celery_app_do_not_import_each_other():
    graph = _service_graph()
    assert "app.services.dispatch" in graph and "worker.celery_app" in graph
    assert "worker.celery_app" not in graph["app.services.dispatch"]
    assert not _reaches(graph, "app.services.dispatch", "worker.celery_app")


def test_app_never_imports_the_celery_application():
    graph = _service_graph()
    offenders = sorted(m for m, deps in graph.items()
                       if m.startswith("app.") and "worker.celery_app" in deps
                       and m != "app.cli.worker_cmd")
    assert offenders == []


# --------------------------------------------------------------------------
# One public-API convention (simcore/__init__.py): every package lists its
# public names in ``__all__``
# --------------------------------------------------------------------------

@pytest.mark.parametrize("package", sorted(
    p.name for p in SIMCORE.iterdir() if (p / "__init__.py").exists()))
def test_every_package_documents_itself_and_has_all(package):
    import importlib

    mod = importlib.import_module(f"simcore.{package}")
    assert mod.__doc__ and len(mod.__doc__.strip()) > 40, package
    assert isinstance(getattr(mod, "__all__", None), list), f"simcore.{package} has no __all__"
    missing = [n for n in mod.__all__ if not hasattr(mod, n)]
    assert not missing, f"simcore.{package}.__all__ names what it does not define: {missing}"
    # a package that re-exports nothing names its modules in its docstring
    if not mod.__all__:
        modules = {p.stem for p in (SIMCORE / package).glob("*.py")} - {"__init__"}
        modules |= {p.name for p in (SIMCORE / package).iterdir()
                    if (p / "__init__.py").exists()}
        unnamed = sorted(m for m in modules if f"simcore.{package}.{m}`" not in mod.__doc__)
        assert not unnamed, f"simcore.{package} docstring does not name {unnamed}"


@pytest.mark.parametrize("module", simcore.BASE_MODULES)
def test_every_base_module_has_all(module):
    """The base modules follow the same convention: ``__all__`` lists their public
    names, and every public class or function they define is listed."""
    import importlib
    import inspect

    mod = importlib.import_module(f"simcore.{module}")
    assert isinstance(getattr(mod, "__all__", None), list), f"simcore.{module} has no __all__"
    assert all(hasattr(mod, n) for n in mod.__all__), module
    defined = {n for n, v in vars(mod).items() if not n.startswith("_")
               and (inspect.isclass(v) or inspect.isfunction(v)) and v.__module__ == mod.__name__}
    assert defined <= set(mod.__all__), sorted(defined - set(mod.__all__))
