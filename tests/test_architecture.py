"""The layers of docs/architecture.md, checked on the import graph (parsed, not imported).

Each module may import only modules of its own layer or a lower one; the physics (wagon/,
tank/, slosh/) knows nothing of scenarios, files or the CLI; only the wagon, the coupling and
the coupled model know the layout of the wagon's state vector.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "railslosh"

#: lowest first; a module's layer is that of the longest matching prefix
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    ("integrators", "outputs", "wagon", "tank", "slosh", "train"),  # physics
    ("frame", "tank_wagon", "coupling", "model", "motion", "prescribed", "train_wagon", "train_jacobian",
     "train_exchange", "train_coupling", "train_energy", "train_liquid", "train_model", "train_workers",
     "train_dask"),  # models
    ("scenario", "input_checks", "presets"),                     # the schema and its vehicle data
    ("build", "memory", "summary", "io", "io.atomic", "io.motion_table", "io.timeseries", "io.checkpoint",
     "io.fields", "io.vtk_xml", "io.tank_surface", "io.outdir", "io.openfoam"),
    ("plots", "simulation"),
    ("io.results",),
    ("sweep", "report", "fillmap", "compare", "export_openfoam", "cli", "precompile"),
)
#: physics modules allowed to read the schema: the factory of each package, in one place
FACTORIES = {"tank.factory"}  # build_tank(TankConfig)
LAYOUT_USERS = ("wagon", "frame", "tank_wagon", "coupling", "model", "train_model", "train_wagon", "train_jacobian",
                "train_exchange", "train_coupling", "train_energy", "train_liquid")


def _name(path: Path) -> str:
    rel = path.relative_to(PKG).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


def _layer(mod: str) -> int:
    best, layer = -1, None
    for i, names in enumerate(LAYERS):
        for n in names:
            if (mod == n or mod.startswith(n + ".")) and len(n) > best:
                best, layer = len(n), i
    if layer is None:
        raise AssertionError(f"railslosh.{mod} is in no layer of docs/architecture.md")
    return layer


def _imports(path: Path) -> set[str]:
    """railslosh modules imported by a file (relative imports resolved)."""
    mod = _name(path)
    pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
    out: set[str] = set()
    tree = ast.parse(path.read_text())
    typing_only = {id(n) for b in ast.walk(tree) if isinstance(b, ast.If) and "TYPE_CHECKING" in ast.unparse(b.test)
                   for n in ast.walk(b)}
    for node in ast.walk(tree):
        if id(node) in typing_only:  # annotations only: not a dependency at run time
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("railslosh"):
                target = node.module.removeprefix("railslosh").lstrip(".")
            else:
                continue
            for a in node.names:  # "from . import coupling" names a module
                cand = f"{target}.{a.name}" if target else a.name
                out.add(cand if (PKG / cand.replace(".", "/")).with_suffix(".py").exists()
                        or (PKG / cand.replace(".", "/")).is_dir() else target)
        elif isinstance(node, ast.Import):
            out |= {a.name.removeprefix("railslosh.") for a in node.names if a.name.startswith("railslosh.")}
    out.discard("")
    return out


FILES = sorted(PKG.rglob("*.py"))


@pytest.mark.parametrize("path", FILES, ids=lambda p: _name(p) or "railslosh")
def test_imports_respect_the_layers(path: Path) -> None:
    mod = _name(path)
    if not mod:  # railslosh/__init__.py: the public API re-exports from the top
        return
    own = _layer(mod)
    for dep in _imports(path):
        if dep in ("", "__init__") or dep == mod:
            continue
        assert _layer(dep) <= own, f"railslosh.{mod} (layer {own}) imports railslosh.{dep} (layer {_layer(dep)})"
        top = mod.split(".")[0]
        if top in ("wagon", "tank", "slosh") and mod not in FACTORIES:
            assert dep.split(".")[0] != "scenario", f"physics module railslosh.{mod} imports the schema"


def test_state_vector_layout_stays_below_the_models() -> None:
    """Only the wagon, the coupling and the coupled model know the state vector's layout."""
    for path in FILES:
        mod = _name(path)
        if any(mod == u or mod.startswith(u + ".") for u in LAYOUT_USERS):
            continue
        assert "wagon.layout" not in _imports(path), f"railslosh.{mod} imports wagon.layout"


def test_functions_are_short() -> None:
    """No function over 80 lines outside Numba kernels (decorated with numba.njit / jit, or
    slosh.cfd.kernel.parallel_kernel)."""
    long = []
    for path in FILES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                kernel = any(k in ast.unparse(d) for d in node.decorator_list for k in ("jit", "parallel_kernel"))
                n = node.end_lineno - node.lineno + 1
                if n > 80 and not kernel:
                    long.append(f"{_name(path)}.{node.name}: {n} lines")
    assert not long, long
