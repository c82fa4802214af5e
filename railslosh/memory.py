"""The CFD model's grid size and memory, checked before the model is built.

``slosh.cells`` is capped at 2e7 cells by the schema; ``slosh.cell_size`` sets the cell edge
instead, and the count it gives is only known with the tank: :func:`cfd_grid` sizes it with
the grid's own ``slosh.cfd.grid.grid_size`` (``box_grid``: ``round(extent / edge)`` cells per
direction; ``tank_grid``: ``ceil(extent / edge)`` over ``tank.bounds()``; the mirror half of
an even ``ny``) without allocating anything, and :func:`check_memory` refuses a grid outside
1000 .. 2e7 cells over the bounding box or one whose arrays would not fit in the memory the
machine has free ("needs 5.4 GB, 3.1 GB free").

The estimate counts the arrays the CFD model holds per cell of the solved grid (float64 = 8 B,
uint8 = 1 B; face arrays have about one entry per cell):

- grid (``grid.py``): the open fractions vol, ax, ay, az -- 4 x 8 = 32 B;
- solver state and scratch (``solver.py``): velocities, predicted velocities and fluxes (3 x 3
  faces), f, p, alpha, b, df, the 3-vector normal -- (9 + 5 + 3) x 8 = 136 B; the liquid mask, masks and
  the two face-classification sets -- 10 x 1 B;
- pressure solver (``multigrid.py``, ``projection.py``): per level cx, cy, cz, dd, diag, x, b,
  r (8 x 8 B, the coarse levels adding 1/8 + 1/64 + ... = 1/7), and on level 0 the interface
  distances tx, ty, tz, the CG vectors p, q, z, r and the last solve's pressure for the warm
  start (8 x 8 B) -- 64 x 8/7 + 64 = 137 B;
- the wall cells (``loads.py``: the cells with a wall, their indices and their cut-cell wall
  patch's geometry, 16 + 80 B each): a surface term, 19 % of the solved cells on the paper's
  grid (72,912 cells) and 27 % at 22,869 on the default tank, 18-26 B per cell -- counted as 22 B;

337 B per cell held in all. Building the solver and its first step add temporaries of about
30 B per cell more (measured with ``tracemalloc`` on the default tank, 23,000 to 84,000 cells,
both symmetries: peaks of 320 to 343 B per cell after warm-up, before the warm start's 8 B
and the wall cells' patch geometry; 389 B at 22,869 cells and 376 B at 43,659 with both),
so the estimate is 370 B per cell of the solved grid. The whole bounding box's fractions,
which a mirror grid is cut from, are freed before the solver allocates (80 B per solved cell
at most). ``tests/test_memory.py``
holds the estimate to within 15 % of the allocations ``tracemalloc`` sees.

The two-phase air (``slosh.gas = "air"``) holds more: each phase's stencil velocities and the
gas's predicted velocities (3 x 3 faces), the face densities (3 faces), the gas fraction and
the gas's compressibility, its regions' labels and their flood fill's stack -- 16 x 8 B; each
phase's fluid faces and the last liquid mask -- 7 x 1 B: 135 B per cell,
``AIR_BYTES_PER_CELL`` (the compressibility's four arrays, 25 B, are allocated only with
``slosh.gas_compressible``; the estimate counts them always).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import ScenarioError
from .scenario import MAX_CELLS, MIN_CELLS  # the schema's slosh.cells range

#: bytes per cell of the solved grid held by the CFD model (see the module docstring)
HELD_BYTES_PER_CELL = 32 + 136 + 10 + 64 * 8 / 7 + 64 + 22
#: with the temporaries of building it and of a step: the estimate's peak per cell
BYTES_PER_CELL = 370.0
#: what slosh.gas = "air" adds per cell (see the module docstring)
AIR_BYTES_PER_CELL = 16 * 8 + 7


@dataclass(frozen=True)
class CFDGrid:
    """The size of a CFD grid: ``n`` cells per direction of the solved grid (the half with
    ``mirror``), ``box_cells`` over the whole bounding box, its ``extent`` (m)."""

    n: tuple[int, int, int]
    box_cells: int
    extent: tuple[float, float, float]
    mirror: bool
    gas: str = "void"

    @property
    def cells(self) -> int:
        return self.n[0] * self.n[1] * self.n[2]

    def bytes(self) -> float:
        """Estimated peak memory of the CFD model, bytes."""
        return (BYTES_PER_CELL + (AIR_BYTES_PER_CELL if self.gas == "air" else 0.0)) * self.cells


def cfd_grid(scenario: Any, tank: Any = None, mirror: bool | None = None) -> CFDGrid:
    """The grid ``CFDModel.from_scenario`` would build, sized without allocating it by the
    grid's own sizing (``slosh.cfd.grid.grid_size``; ``mirror``: the build step's symmetry
    decision; None: made here as ``build.plan`` does)."""
    from .slosh.cfd.grid import grid_size

    tc, sc = scenario.tank, scenario.slosh
    box = tc.shape == "box" and not tc.baffles
    if box:
        extent = (tc.length, tc.width, tc.height)
    else:
        if tank is None:
            from .tank import build_tank

            tank = build_tank(tc)
        lo, hi = tank.bounds()
        extent = tuple(float(h - lo_) for lo_, h in zip(lo, hi, strict=True))
    if mirror is None:
        from .build import mirror_symmetry

        mirror = mirror_symmetry(scenario, tank)
    n = list(grid_size(extent, sc.cells, sc.cell_size, box, mirror)[1])
    box_cells = n[0] * n[1] * n[2]
    if mirror:
        n[1] //= 2
    return CFDGrid((n[0], n[1], n[2]), box_cells, extent, mirror, str(sc.gas))  # type: ignore[arg-type]


def available_bytes() -> float | None:
    """Memory this process may still use, bytes: the kernel's MemAvailable, or less where a
    cgroup (container) limit leaves less; None where neither can be read."""
    free = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                free = float(line.split()[1]) * 1024.0
    except OSError:
        pass
    if free is None:
        try:
            free = float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            free = None
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        used = float(Path("/sys/fs/cgroup/memory.current").read_text().strip())
        if limit != "max":
            room = float(limit) - used
            free = room if free is None else min(free, room)
    except (OSError, ValueError):
        pass
    try:  # an address-space limit (ulimit -v): what is left of it beyond this process's own size
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            size = float(Path("/proc/self/statm").read_text().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            room = float(soft) - size
            free = room if free is None else min(free, room)
    except (ImportError, OSError, ValueError, IndexError):
        pass
    return free


def cfd_vehicles(scenario: Any) -> int:
    """How many CFD liquids a scenario holds: 1 for a single CFD wagon, in a train every tank
    wagon whose slosh model (its own ``slosh_model``, else ``slosh.model``) is 'cfd'."""
    if scenario.train.vehicles is None:
        return int(scenario.slosh.model == "cfd")
    return sum(1 for _, v in scenario.train.expanded()
               if v.kind == "tank_wagon" and (v.slosh_model or scenario.slosh.model) == "cfd")


def _gb(b: float) -> str:
    return f"{b / 1e9:.1f} GB" if b >= 1e8 else f"{b / 1e6:.0f} MB"


def check_memory(scenario: Any, tank: Any = None, mirror: bool | None = None) -> CFDGrid | None:
    """For a CFD scenario: a ScenarioError naming slosh.cell_size when the grid it gives has
    fewer than 1000 or more than 2e7 cells over the bounding box (slosh.cells' range), or naming
    slosh.cell_size / slosh.cells when the grid needs more memory than is free; the grid's size
    otherwise. Other models: None. A train needs one grid per CFD wagon (``cfd_vehicles``)."""
    count = cfd_vehicles(scenario)
    if count == 0:
        return None
    g = cfd_grid(scenario, tank, mirror)
    sc = scenario.slosh
    key, value = ("slosh.cell_size", sc.cell_size) if sc.cell_size is not None else ("slosh.cells", sc.cells)
    vol = math.prod(g.extent)
    if sc.cell_size is not None and not MIN_CELLS <= g.box_cells <= MAX_CELLS:  # slosh.cells: the schema's
        nx, ny, nz = g.n[0], g.n[1] * (2 if g.mirror else 1), g.n[2]
        lo, hi = (vol / MAX_CELLS) ** (1 / 3), (vol / MIN_CELLS) ** (1 / 3)
        raise ScenarioError(key, value, f"gives {nx} x {ny} x {nz} = {g.box_cells:.3g} cells over the tank's "
                            f"bounding box ({' x '.join(f'{e:.3g}' for e in g.extent)} m); allowed: 1000 .. 2e7 "
                            f"cells, a cell size of about {lo:.3g} .. {hi:.3g} m")
    need, free = count * g.bytes(), available_bytes()
    if free is not None and need > free:
        edge = (vol / g.box_cells) ** (1 / 3) * (need / free) ** (1 / 3)
        grids = f"{count} CFD wagons' grids of {g.cells:.3g} cells each need" if count > 1 else \
            f"the CFD grid of {g.cells:.3g} cells needs"
        raise ScenarioError(key, value, f"{grids} {_gb(need)} of memory, {_gb(free)} free; allowed: grids "
                            f"that fit, e.g. slosh.cell_size >= {edge:.3g} m" + (" or fewer CFD wagons" if count > 1
                                                                                   else ""))
    return g
