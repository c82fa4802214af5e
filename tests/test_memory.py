"""The CFD grid size and memory checked before allocation (railslosh/memory.py): the sizing
matches the grid the model builds, the memory estimate matches what tracemalloc sees, and a
grid over the cell cap or over the free memory is refused with one line."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from conftest import paper_scenario  # the paper's wagon (wagon.preset = "paper")

from railslosh import memory
from railslosh.build import build
from railslosh.cli import main
from railslosh.errors import ScenarioError

EXAMPLE = "examples/paper.toml"


def _sc(**slosh):
    return paper_scenario({"slosh": {"model": "cfd", **slosh}, "run": {"mode": "prescribed"},
                               "output": {"figures": False}})


@pytest.mark.parametrize("slosh, tank", [
    ({"cells": 5000, "symmetry": "mirror"}, {}),
    ({"cells": 5000, "symmetry": "none"}, {}),
    ({"cell_size": 0.31, "symmetry": "none"}, {"heads": "ellipsoidal"}),
    ({"cells": 4000, "symmetry": "mirror"}, {"shape": "box", "width": 2.0, "height": 1.5}),
])
def test_grid_size_matches_the_built_grid(slosh, tank):
    sc = paper_scenario({"slosh": {"model": "cfd", **slosh}, "tank": tank, "run": {"mode": "prescribed"}})
    g = memory.cfd_grid(sc)
    built = build(sc)[1].slosh.solver.grid
    assert g.n == tuple(built.n) and g.mirror == built.mirror_y
    assert g.box_cells == built.resolution_cells


def test_estimate_matches_traced_allocations(monkeypatch):
    """Peak of the Python-visible allocations (numpy arrays) while building a CFD model and
    advancing it one exchange step, against the estimate (after warm-up builds, so that
    numba's compiled code is not counted)."""
    import numba

    from railslosh.slosh.cfd import CFDSolver

    for many in (False, True):  # compile every kernel the traced runs use, in both forms
        with monkeypatch.context() as m:  # (slosh/cfd/kernel.py: the 43,659-cell grid's threads)
            if many:
                m.setattr(CFDSolver, "threads", lambda self: numba.get_num_threads())
            for gas in ("void", "air"):
                _, model = build(_sc(cells=2000, gas=gas))
                model.advance(0.01)
    for sym, gas in (("mirror", "void"), ("none", "void"), ("mirror", "air")):
        sc = _sc(cells=40000, symmetry=sym, gas=gas)
        est = memory.cfd_grid(sc).bytes()
        tracemalloc.start()
        try:
            _, model = build(sc)
            slosh = model.slosh
            model.advance(0.01)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        print(f"\n{sym}, {gas}: {slosh.solver.grid.cells} cells, estimate {est / 1e6:.1f} MB, "
              f"traced peak {peak / 1e6:.1f} MB")
        assert 0.85 < peak / est < 1.15


@pytest.mark.parametrize("size, words", [
    ("1e-6", "cells over the tank's bounding box"),  # 8e19 cells: 601 TiB
    ("0.01", "1250 x 258 x 257 = 8.29e+07 cells"),  # over the 2e7 cap (5.4 GB of arrays)
    ("5.0", "allowed: 1000 .. 2e7"),  # a handful of cells
    ("inf", "must be finite"),
])
def test_cell_size_outside_the_cap(tmp_path, capsys, size, words):
    out = tmp_path / "never"
    rc = main(["run", EXAMPLE, "--out", str(out), "--set", "slosh.model=cfd", "--set", f"slosh.cell_size={size}",
               "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "slosh.cell_size" in err and words in err, err
    assert not out.exists()


def test_memory_needed_against_free(tmp_path, capsys, monkeypatch):
    """A grid that fits the cap but not the machine: 'needs X, Y free', before allocation."""
    monkeypatch.setattr(memory, "available_bytes", lambda: 3.1e9)
    sc = _sc(cells=20_000_000, symmetry="none")
    need = memory.cfd_grid(sc).bytes()
    assert need == pytest.approx(370.0 * np.prod(memory.cfd_grid(sc).n))
    with pytest.raises(ScenarioError, match=r"needs 7\.5 GB of memory, 3\.1 GB free") as exc:
        memory.check_memory(sc)
    assert exc.value.key == "slosh.cells"
    # through the CLI: refused before the model is built (build() must not be reached)
    import railslosh.build

    def no_build(*a, **k):
        raise AssertionError("build_model() reached: the memory check came too late")

    monkeypatch.setattr(railslosh.build, "build_model", no_build)
    out = tmp_path / "never"
    rc = main(["run", EXAMPLE, "--out", str(out), "--set", "slosh.model=cfd", "--set", "slosh.cell_size=0.02",
               "--set", "slosh.symmetry=none", "--quiet"])  # 625 x 129 x 129 cells: 3.8 GB
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "slosh.cell_size = 0.02" in err and "needs 3.8 GB of memory, 3.1 GB free" in err, err
    assert "slosh.cell_size >=" in err and not out.exists()


def test_available_memory_is_positive():
    free = memory.available_bytes()
    assert free is None or free > 0


def test_a_train_counts_every_cfd_wagon(monkeypatch):
    """Issue #28: a 200-wagon CFD train passed the check of one grid and ended in a MemoryError;
    every CFD wagon's grid counts, the vehicles' own slosh_model included."""
    monkeypatch.setattr(memory, "available_bytes", lambda: 3.1e9)
    sc = paper_scenario({"slosh": {"model": "mechanical", "cells": 200000},
                         "train": {"vehicles": [{"kind": "tank_wagon", "count": 3},
                                                {"kind": "tank_wagon", "count": 197, "slosh_model": "cfd"}]}})
    assert memory.cfd_vehicles(sc) == 197
    one = memory.cfd_grid(sc).bytes()
    assert 197 * one > 3.1e9 > one  # one grid fits, the train's 197 do not
    with pytest.raises(ScenarioError, match=r"197 CFD wagons' grids .* need .* 3\.1 GB free.*fewer CFD wagons"):
        memory.check_memory(sc)


def test_an_address_space_limit_is_memory_not_free():
    """``ulimit -v``: the limit, less the process's own size, bounds what is free."""
    import subprocess
    import sys

    code = ("import resource; resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30)); "
            "from railslosh.memory import available_bytes; print(available_bytes())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert 0 < float(out.stdout) < 3 * 2**30
