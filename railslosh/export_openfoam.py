"""``railslosh export openfoam RUN DIR``: an interFoam case (OpenFOAM v1912) of a finished
run's tank, liquid and tank motion (issue #28 item 5; docs/openfoam.md).

Reads the run directory RUN (``summary.json``, ``scenario.toml``, the tank motion from
``tank_motion.csv`` or else from ``timeseries.nc``'s ``g_eff``, ``omega``, ``alpha``; nothing
executed) and writes into DIR a case that runs as written (``./Allrun``, one core):

- ``system/blockMeshDict``: a box of cube-like cells around the tank (``--cells``: cells over
  the tank's bounding box, as ``slosh.cells``);
- ``constant/triSurface/tank.stl``: the walls (io/tank_surface.py), one solid per part (the
  shell with its heads; ``baffle<i>``: plate i of ``tank.baffles`` with its opening);
- ``system/surfaceFeatureExtractDict``, ``system/snappyHexMeshDict``: castellated and snapped
  to the shell, every baffle a zero-thickness wall (``faceZone``, ``faceType baffle``);
- ``system/setAlphaFieldDict``: alpha.water = the volume fraction below the run's level at rest
  (its liquid volume), cut cell by cell by ``setAlphaField``;
- ``constant/transportProperties`` (water: the run's liquid; air: docs/openfoam.md's gas rule),
  ``constant/g``, ``constant/turbulenceProperties`` (laminar), ``0.orig/`` and ``0/`` (U,
  p_rgh, p, alpha.water), ``constant/fvOptions`` (``tabulatedAccelerationSource`` of
  ``constant/acceleration.dat``, the run's motion in case axes), ``constant/tank_motion.csv``
  (the run's motion table in railslosh's own format, tank axes), ``system/controlDict`` (a
  ``forces`` function object on the walls about the tank origin, every time step),
  ``system/fvSchemes``, ``system/fvSolution``;
- ``Allrun``, ``README.md``, ``railslosh_case.json`` (what ``railslosh compare`` reads back).

Case axes: the tank frame turned 180° about x (x forward, y left, z up; io/openfoam.py).
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError
from .io.motion_table import motion_text
from .io.openfoam import CASE_AXES, acceleration_table, clean_surface, stl_text, vec, write_dict
from .scenario import MAX_CELLS, MIN_CELLS

#: the file railslosh writes into every case it exports (what compare and --overwrite look for)
MARKER = "railslosh_case.json"
#: gas of the run's 'void': the water/air density ratio applied to the liquid (docs/openfoam.md)
AIR_DENSITY, AIR_NU, WATER_DENSITY = 1.2, 1.5e-5, 1000.0
#: background cells beyond the tank's bounding box on each side, in cells (off the cell faces)
MARGIN = 0.75


@dataclass
class Case:
    """The plain figures of an exported case (SI units; positions in case axes)."""

    run: Path
    end: float
    gravity: float
    rho_l: float
    nu_l: float
    rho_g: float
    nu_g: float
    gas: str
    volume: float
    g_hat: np.ndarray  # unit effective gravity at t = 0, tank axes
    level: float  # the rest level along g_hat (tank frame), m
    lo: np.ndarray  # the background box, case axes
    hi: np.ndarray
    n: tuple[int, int, int]
    location: np.ndarray
    parts: list[str]
    rows: np.ndarray  # the run's motion-table rows (tank axes)
    sample: float  # the run's output interval, s
    fill: float
    meta: dict = field(default_factory=dict)

    @property
    def h(self) -> np.ndarray:
        return (self.hi - self.lo) / np.array(self.n)


# ----------------------------------------------------------------------------- the run


def _read_source(run: Path) -> tuple[dict, Any, Any, Any]:
    """(summary, Dataset, Scenario, tank) of a run directory; one-line ScenarioErrors naming RUN."""
    from .compare import _read_run
    from .scenario import load_scenario
    from .tank import build_tank

    if not ((run / "summary.json").is_file() and (run / "timeseries.nc").is_file()):
        raise ScenarioError("RUN", str(run), "no summary.json and timeseries.nc here: not a run directory "
                            "(run 'railslosh run SCENARIO.toml --out DIR' first)")
    summary, ds = _read_run(run)
    if not (run / "scenario.toml").is_file():
        raise ScenarioError("RUN", str(run), "no scenario.toml here: not a complete run directory")
    sc = load_scenario(str(run / "scenario.toml"), [])
    if sc.train.vehicles is not None:
        raise ScenarioError("RUN", str(run), "is a train's run: export one tank wagon's liquid from a single-wagon "
                            "or prescribed run (its per-wagon tank_motion_NN.csv, run.mode = 'prescribed')")
    return summary, ds, sc, build_tank(sc.tank)


def run_motion(run: Path, ds: Any, gravity: float) -> np.ndarray:
    """The run's tank motion as motion-table rows (docs/conventions.md, *Motion tables*):
    ``tank_motion.csv`` where the run wrote one, else the time series' g_eff, omega and alpha in
    that form (io/motion_table.py), parsed and checked like a file."""
    from .io.motion_table import motion_rows, motion_text, read_motion_table
    from .motion import parse_motion_table

    table = run / "tank_motion.csv"
    if table.is_file():
        return read_motion_table(str(table))
    if not all(v in ds for v in ("g_eff", "omega", "alpha")):
        raise ScenarioError("RUN", str(run), "has no tank_motion.csv and its timeseries.nc no g_eff, omega, alpha: "
                            "rerun it with --set output.motion_table=true")
    rows = motion_rows(ds["time"].values, ds["g_eff"].values, ds["omega"].values, ds["alpha"].values, gravity)
    return parse_motion_table(motion_text(rows), str(run / "timeseries.nc"))


def gas_properties(gas: str, rho_l: float, gas_density: float) -> tuple[float, float, str]:
    """(density, kinematic viscosity, in words) of interFoam's second phase for ``slosh.gas``:
    'air' and 'adiabatic' the run's air (slosh.gas_density; interFoam's is incompressible),
    'void' a gas at the water/air density ratio applied to the liquid, rho_l * 1.2 / 1000,
    with air's kinematic viscosity 1.5e-5 m^2/s."""
    if gas == "void":
        return rho_l * AIR_DENSITY / WATER_DENSITY, AIR_NU, (
            f"the run's gas is a void: interFoam's gas has the water/air density ratio applied to the liquid, "
            f"rho_g = rho_l * {AIR_DENSITY} / {WATER_DENSITY:g}, and air's kinematic viscosity")
    what = "two-phase air" if gas == "air" else "adiabatic gas cushion (here incompressible air)"
    return gas_density, AIR_NU, f"the run's {what}: rho_g = slosh.gas_density, air's kinematic viscosity"


# ----------------------------------------------------------------------------- geometry


def background_box(lo_t: np.ndarray, hi_t: np.ndarray, cells: int,
                   z_level: float = 0.0) -> tuple[np.ndarray, np.ndarray, tuple]:
    """The blockMesh box (lo, hi in case axes) and its cell counts: cube-like cells of the edge
    h = (bounding-box volume / cells)^(1/3) (railslosh's slosh.cells rule), the box ``MARGIN``
    cells wider than the tank's bounding box on every side so that no wall lies on a cell face;
    in z a row of cell faces at ``z_level`` (the rest level, case z: the cells away from the
    walls start wholly liquid or wholly gas), with h stretched by up to 25 % where the tank's
    top or bottom would come within 0.15 h of a face."""
    lo_c = np.minimum(CASE_AXES * lo_t, CASE_AXES * hi_t)
    hi_c = np.maximum(CASE_AXES * lo_t, CASE_AXES * hi_t)
    h0 = float(np.prod(hi_c - lo_c) / cells) ** (1.0 / 3.0)
    lo, hi = lo_c - MARGIN * h0, hi_c + MARGIN * h0
    n = [max(3, int(math.ceil((b - a) / h0 - 1e-9))) for a, b in zip(lo, hi, strict=True)]
    for j in range(20):
        h = h0 * (1.0 + 0.0125 * j)
        k = math.ceil((z_level - (lo_c[2] - MARGIN * h)) / h - 1e-9)
        z0 = z_level - k * h
        nz = max(3, math.ceil((hi_c[2] + MARGIN * h - z0) / h - 1e-9))
        frac = [((z - z0) / h) % 1.0 for z in (lo_c[2], hi_c[2])]
        if all(0.15 <= f <= 0.85 for f in frac):
            break
    lo[2], hi[2], n[2] = z0, z0 + nz * h, nz
    return lo, hi, tuple(n)


def _off_faces(p: np.ndarray, lo: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``p`` moved by a third of a cell where it lies within a tenth of a cell of a face."""
    q = p.copy()
    for d in range(3):
        frac = ((q[d] - lo[d]) / h[d]) % 1.0
        if min(frac, 1.0 - frac) < 0.1:
            q[d] += h[d] / 3.0
    return q


def location_in_mesh(tank: Any, level: float, g_hat: np.ndarray, lo: np.ndarray, h: np.ndarray) -> np.ndarray:
    """snappyHexMesh's ``locationInMesh`` (case axes): in the liquid at rest, halfway between the
    level and the deepest point, at the middle of the widest space between the heads and the
    baffles, a little off the mid-plane, and off the background cells' faces."""
    lo_t, hi_t = tank.bounds()
    ends = sorted([float(lo_t[0]), float(hi_t[0])] + [float(p.x) for p in tank.plates])
    k = int(np.argmax(np.diff(ends)))
    x = 0.5 * (ends[k] + ends[k + 1])
    deep = tank.support(g_hat)
    depth = 0.5 * (level + deep)
    p_t = np.array([x, 0.0, 0.0]) + depth * g_hat - (g_hat @ np.array([x, 0.0, 0.0])) * g_hat
    p_t[1] += 0.31 * h[1]
    return _off_faces(CASE_AXES * p_t, lo, h)


def part_names(tank: Any) -> list[str]:
    """STL solid names: 'shell', then 'baffle<i>' for plate i of tank.baffles."""
    return ["shell"] + [f"baffle{p.index}" for p in tank.plates]


def stl(tank: Any) -> str:
    """The tank's walls (io/tank_surface.py) in case axes as a multi-solid ASCII STL."""
    from .io.tank_surface import tank_surface

    pts, tris, part = clean_surface(*tank_surface(tank))
    return stl_text(CASE_AXES * pts, tris, part, part_names(tank))


# ----------------------------------------------------------------------------- the case


def plan_case(run: Path, cells: int | None = None, end: float | None = None) -> tuple[Case, Any]:
    """Read RUN and work out the case (no file written): (Case, tank)."""
    summary, ds, sc, tank = _read_source(run)
    rows = run_motion(run, ds, sc.run.gravity)
    t_end = float(summary.get("end_time_s") or rows[-1, 0])
    if end is not None:
        if not 0 < end:
            raise ScenarioError("--end", end, "a positive time, s")
        t_end = min(t_end, float(end))
    if cells is None:
        h = sc.slosh.cell_size
        lo_t, hi_t = tank.bounds()
        cells = int(round(np.prod(hi_t - lo_t) / h**3)) if h else int(sc.slosh.cells)
    if not MIN_CELLS <= cells <= MAX_CELLS:
        raise ScenarioError("--cells", cells, f"{MIN_CELLS:,} .. {MAX_CELLS:,} cells over the tank's bounding box")
    rho_l = float(sc.liquid.density)
    mass = summary.get("liquid_mass_kg")
    volume = float(mass) / rho_l if mass else float(sc.liquid.fill) * tank.volume
    g0 = np.array([0.0, 0.0, sc.run.gravity]) - rows[0, 1:4]  # g_eff at t = 0 (tank axes)
    g_hat = g0 / np.linalg.norm(g0)
    level = tank.level_for_volume(g_hat, volume)
    rho_g, nu_g, gas = gas_properties(sc.slosh.gas, rho_l, sc.slosh.gas_density)
    lo_t, hi_t = tank.bounds()
    lo, hi, n = background_box(lo_t, hi_t, cells, -level / g_hat[2])  # the level's case z on the axis
    h = (hi - lo) / np.array(n)
    case = Case(run=run, end=t_end, gravity=float(sc.run.gravity), rho_l=rho_l,
                nu_l=float(sc.liquid.viscosity) / rho_l, rho_g=rho_g, nu_g=nu_g, gas=gas, volume=volume,
                g_hat=g_hat, level=float(level), lo=lo, hi=hi, n=n,
                location=location_in_mesh(tank, level, g_hat, lo, h), parts=part_names(tank), rows=rows,
                sample=float(sc.output.interval or sc.run.exchange_step), fill=float(sc.liquid.fill))
    case.meta = {"slosh_model": sc.slosh.model, "slosh_gas": sc.slosh.gas, "mode": sc.run.mode,
                 "run_end_time_s": float(summary.get("end_time_s") or rows[-1, 0])}
    return case, tank


def block_mesh(c: Case) -> str:
    """system/blockMeshDict: one hex block, the box's faces one wall patch 'outside' (left
    without faces once snappyHexMesh keeps the inside of the tank; User Guide 5.3)."""
    (x0, y0, z0), (x1, y1, z1) = c.lo, c.hi
    pts = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
           (x0, y1, z1)]
    return ("scale 1;\n\nvertices\n(\n" + "".join(f"    {vec(p)}\n" for p in pts) + ");\n\n"
            f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({c.n[0]} {c.n[1]} {c.n[2]}) simpleGrading (1 1 1)\n);\n\n"
            "edges\n(\n);\n\nboundary\n(\n    outside\n    {\n        type wall;\n        faces\n        (\n"
            "            (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)\n        );\n    }\n);\n\n"
            "mergePatchPairs\n(\n);\n")


def feature_dict() -> str:
    """system/surfaceFeatureExtractDict: the sharp edges of tank.stl (flat heads, the box's
    corners) for snappyHexMesh's explicit feature snapping (annotated surfaceFeatureExtractDict)."""
    return ("tank.stl\n{\n    extractionMethod    extractFromSurface;\n    includedAngle       150;\n"
            "    subsetFeatures\n    {\n        nonManifoldEdges    no;\n        openEdges           yes;\n    }\n"
            "    writeObj            no;\n}\n")


#: snappyHexMeshDict's snapping, (no) layers and mesh quality controls (v1912's caseDicts/meshQualityDict)
SNAPPY_CONTROLS = """snapControls
{
    nSmoothPatch 3;
    tolerance 2.0;
    nSolveIter 50;
    nRelaxIter 5;
    nFeatureSnapIter 10;
    implicitFeatureSnap false;
    explicitFeatureSnap true;
    multiRegionFeatureSnap false;
}

addLayersControls
{
    relativeSizes true;
    layers
    {
    }
    expansionRatio 1.0;
    finalLayerThickness 0.3;
    minThickness 0.1;
    nGrow 0;
    featureAngle 60;
    nRelaxIter 3;
    nSmoothSurfaceNormals 1;
    nSmoothNormals 3;
    nSmoothThickness 10;
    maxFaceThicknessRatio 0.5;
    maxThicknessToMedialRatio 0.3;
    minMedialAxisAngle 90;
    nBufferCellsNoExtrude 0;
    nLayerIter 50;
}

meshQualityControls
{
    maxNonOrtho 65;
    maxBoundarySkewness 20;
    maxInternalSkewness 4;
    maxConcave 80;
    minVol 1e-13;
    minTetQuality 1e-15;
    minArea -1;
    minTwist 0.02;
    minDeterminant 0.001;
    minFaceWeight 0.05;
    minVolRatio 0.3;
    minTriangleTwist -1;
    nSmoothScale 4;
    errorReduction 0.75;
    relaxed
    {
        maxNonOrtho 75;
    }
}

"""


def snappy(c: Case) -> str:
    """system/snappyHexMeshDict: castellated at the background cells (level 0) and snapped to
    the shell; each baffle region a faceZone made into a zero-thickness wall baffle (annotated
    snappyHexMeshDict, 'refinementSurfaces': faceZone, faceType baffle)."""
    regions = "".join(
        f"                {p}\n                {{\n                    level (0 0);\n"
        f"                    faceZone {p};\n                    faceType baffle;\n"
        f"                    patchInfo {{ type wall; }}\n                }}\n" for p in c.parts[1:])
    regions = ("            regions\n            {\n" + "                shell\n                {\n"
               "                    level (0 0);\n                    patchInfo { type wall; }\n"
               "                }\n" + regions + "            }\n")
    return f"""castellatedMesh true;
snap            true;
addLayers       false;

geometry
{{
    tank.stl
    {{
        type triSurfaceMesh;
        name tank;
    }}
}}

castellatedMeshControls
{{
    maxLocalCells 2000000;
    maxGlobalCells 20000000;
    minRefinementCells 0;
    maxLoadUnbalance 0.1;
    nCellsBetweenLevels 1;
    features
    (
        {{ file "tank.eMesh"; level 0; }}
    );
    refinementSurfaces
    {{
        tank
        {{
            level (0 0);
            patchInfo {{ type wall; }}
{regions}        }}
    }}
    resolveFeatureAngle 30;
    refinementRegions
    {{
    }}
    locationInMesh {vec(c.location)};
    allowFreeStandingZoneFaces true;
}}

{SNAPPY_CONTROLS}mergeTolerance 1e-6;
"""


def set_alpha(c: Case) -> str:
    """system/setAlphaFieldDict: ``setAlphaField`` (OpenFOAM v1912's utility) sets alpha.water to
    the volume fraction of every cell below the rest plane (normal to g_eff at t = 0, at the
    level that holds the run's liquid volume in the tank): cells cut by the plane get the exact
    fraction of their volume below it (an iso-surface cut), so the liquid is the run's, up to
    the snapped walls' departure from the tank. The plane's normal points out of the liquid."""
    g = CASE_AXES * c.g_hat  # unit effective gravity, case axes (down)
    return (f"field           alpha.water;\ntype            plane;\norigin          {vec(c.level * g)};\n"
            f"direction       {vec(-g)};\n")


def transport(c: Case) -> str:
    """constant/transportProperties: two incompressible Newtonian phases, no surface tension
    (interFoam, OpenFOAM tutorial multiphase/interFoam/laminar/damBreak)."""
    return (f"phases (water air);\n\nwater\n{{\n    transportModel Newtonian;\n    nu {c.nu_l:.12g};\n"
            f"    rho {c.rho_l:.12g};\n}}\n\nair\n{{\n    transportModel Newtonian;\n    nu {c.nu_g:.12g};\n"
            f"    rho {c.rho_g:.12g};\n}}\n\nsigma 0;\n")


def fv_options() -> str:
    """constant/fvOptions: ``tabulatedAccelerationSource`` of constant/acceleration.dat (the
    frame's acceleration a, angular velocity and angular acceleration, interpolated in time;
    g - a replaces g, and the Coriolis, centrifugal and Euler terms are added about the origin)."""
    return ("tankMotion\n{\n    type            tabulatedAccelerationSource;\n    active          yes;\n"
            "    selectionMode   all;\n    timeDataFileName \"<constant>/acceleration.dat\";\n}\n")


def control(c: Case) -> str:
    """system/controlDict: interFoam to the run's end time, adjustable time step (maxCo 0.5,
    maxAlphaCo 0.5, at most the run's output interval), the ``forces`` function object on the
    walls (the tank's patches 'tank*') about the tank origin, written every time step."""
    return f"""application     interFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {c.end:.12g};
deltaT          {min(1e-3, c.sample):.6g};
writeControl    adjustable;
writeInterval   {c.end:.12g};
purgeWrite      0;
writeFormat     ascii;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable no;
adjustTimeStep  yes;
maxCo           0.5;
maxAlphaCo      0.5;
maxDeltaT       {c.sample:.12g};

functions
{{
    forces
    {{
        type            forces;
        libs            ("libforces.so");
        writeControl    timeStep;
        writeInterval   1;
        patches         ("tank.*");
        rho             rho;
        p               p;
        U               U;
        CofR            (0 0 0);
        log             false;
    }}
}}
"""


FV_SCHEMES = """ddtSchemes
{
    default         Euler;
}

gradSchemes
{
    default         Gauss linear;
}

divSchemes
{
    div(rhoPhi,U)   Gauss linearUpwind grad(U);
    div(phi,alpha)  Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}

laplacianSchemes
{
    default         Gauss linear limited corrected 0.5;
}

interpolationSchemes
{
    default         linear;
}

snGradSchemes
{
    default         limited corrected 0.5;
}
"""

FV_SOLUTION = """solvers
{
    "alpha.water.*"
    {
        nAlphaCorr      2;
        nAlphaSubCycles 1;
        cAlpha          1;
        MULESCorr       yes;
        nLimiterIter    3;
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }
    "pcorr.*"
    {
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-8;
        relTol          0;
    }
    p_rgh
    {
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-8;
        relTol          0.01;
    }
    p_rghFinal
    {
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-9;
        relTol          0;
    }
    "U.*"
    {
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }
}

PIMPLE
{
    momentumPredictor no;
    nOuterCorrectors 1;
    nCorrectors     3;
    nNonOrthogonalCorrectors 1;
    pRefCell        0;
    pRefValue       1e5;
}

relaxationFactors
{
    equations
    {
        ".*" 1;
    }
}
"""


def fields() -> dict[str, tuple[str, str]]:
    """The initial fields (name -> (class, body)): at rest, every patch a no-slip wall
    (``".*"``: the shell, the baffles' two sides and the box's patch that has no faces left)."""
    def field_(dims: str, internal: str, bc: str) -> str:
        return (f"dimensions      {dims};\n\ninternalField   {internal};\n\nboundaryField\n{{\n"
                f"    \".*\"\n    {{\n{bc}    }}\n}}\n")

    return {
        "U": ("volVectorField", field_("[0 1 -1 0 0 0 0]", "uniform (0 0 0)", "        type noSlip;\n")),
        "p_rgh": ("volScalarField", field_("[1 -1 -2 0 0 0 0]", "uniform 1e5",
                                           "        type fixedFluxPressure;\n        value uniform 1e5;\n")),
        "p": ("volScalarField", field_("[1 -1 -2 0 0 0 0]", "uniform 1e5",
                                       "        type calculated;\n        value uniform 1e5;\n")),
        "alpha.water": ("volScalarField", field_("[0 0 0 0 0 0 0]", "uniform 0", "        type zeroGradient;\n")),
    }


ALLRUN = """#!/bin/sh
# The interFoam case railslosh export openfoam wrote: mesh, fill, solve, on one core.
# Needs OpenFOAM v1912's environment (e.g. . /usr/share/openfoam/etc/bashrc). Logs: log.<application>.
cd "$(dirname "$0")" || exit 1
command -v interFoam >/dev/null 2>&1 || {
    echo "Allrun: interFoam not found: source OpenFOAM's etc/bashrc first" >&2
    exit 1
}
step() {
    echo "Allrun: $1"
    "$@" > "log.$1" 2>&1 || { echo "Allrun: $1 failed (see log.$1)" >&2; exit 1; }
}
rm -rf 0 && cp -r 0.orig 0
step blockMesh
step surfaceFeatureExtract
step snappyHexMesh -overwrite
checkMesh > log.checkMesh 2>&1 || echo "Allrun: checkMesh reports problems (see log.checkMesh)"
step setAlphaField
step interFoam
echo "Allrun: done; forces in postProcessing/forces/0/force.dat (compare: railslosh compare RUN .)"
"""


def readme(c: Case) -> str:
    """README.md of the case: what it is, its axes and gas, how to run it."""
    return f"""# interFoam case of the railslosh run `{c.run}`

Written by `railslosh export openfoam` for OpenFOAM v1912 (docs/openfoam.md in railslosh).
Run it on one core: `. /usr/share/openfoam/etc/bashrc && ./Allrun` (blockMesh,
surfaceFeatureExtract, snappyHexMesh -overwrite, checkMesh, setAlphaField, interFoam; logs in
`log.*`), then compare with the run: `railslosh compare {c.run} .`

- Axes: the tank frame turned 180 degrees about x: **x forward, y left, z up**, origin at the
  tank origin O (the middle of the shell's axis). A tank-frame vector (x, y, z) is (x, -y, -z)
  here; so are the angular velocity, the angular acceleration, the forces and moments.
- Motion: `constant/acceleration.dat` (`tabulatedAccelerationSource`, `constant/fvOptions`): per
  row of the run's motion table (`constant/tank_motion.csv`, tank axes) the acceleration
  (ax, -ay, -az), the angular velocity (wx, -wy, -wz) and the angular acceleration
  (alphax, -alphay, -alphaz); g = (0 0 -{c.gravity:g}). OpenFOAM uses g - a as gravity, so
  the liquid sees the run's g_eff; the rotational terms act about the origin O. The last row
  is held one second beyond the run's end (OpenFOAM refuses times outside its table).
- Liquid: rho = {c.rho_l:g} kg/m3, nu = {c.nu_l:.6g} m2/s; volume {c.volume:.6g} m3 (the run's
  liquid mass over its density), below the rest level {c.level:.6g} m along g_eff(0)
  (tank frame): `setAlphaField` gives every cell its volume fraction below that plane
  (`system/setAlphaFieldDict`).
- Gas: rho = {c.rho_g:.6g} kg/m3, nu = {c.nu_g:g} m2/s: {c.gas}.
- Mesh: a {c.n[0]} x {c.n[1]} x {c.n[2]} background box of {float(np.mean(c.h)):.4g} m cells,
  castellated and snapped to `constant/triSurface/tank.stl` (solids: {', '.join(c.parts)});
  every baffle a zero-thickness wall (a faceZone made a baffle). `minVolRatio 0.3` keeps
  snappyHexMesh from leaving small wall cells beside large ones: with v1912's default (0.01)
  interFoam diverged at rest in such cells on several of these meshes.
- Forces: the `forces` function object, the pressure and viscous force of the fluid on the
  walls (patches `tank*`: `tank` or `tank_shell`, and `tank_baffle<i>` with both sides) and
  its moment about O, every time step, in these case axes; `railslosh compare` turns them
  into tank axes.
- End time {c.end:g} s.
"""


# ----------------------------------------------------------------------------- writing


def check_dir(out: Path, overwrite: bool, remove: bool = False) -> Path:
    """DIR as a folder the case may go to: not a run's or sweep's folder nor inside one, empty or
    new unless ``overwrite`` and it holds a case railslosh exported (removed when ``remove``)."""
    from .io.outdir import check_path, refuse_results

    res = check_path(out, "DIR")
    for anc in [res, *res.parents]:
        refuse_results(anc, "DIR", "an OpenFOAM case")
    if res.is_dir() and any(res.iterdir()):
        if not overwrite:
            raise ScenarioError("DIR", str(out), "exists and is not empty; pass --overwrite to replace a case "
                                "railslosh exported there, or choose a new folder")
        if not (res / MARKER).is_file():
            raise ScenarioError("DIR", str(out), f"holds no {MARKER}: not a case railslosh exported, so --overwrite "
                                "does not remove it; choose a new folder")
        if remove:
            shutil.rmtree(res)
    return res


def _write_case(c: Case, tank: Any, o: Path) -> list[Path]:
    from . import __version__
    from .io.atomic import atomic_text

    hold = np.vstack([c.rows, c.rows[-1:]])
    hold[-1, 0] = max(c.rows[-1, 0], c.end) + 1.0
    w = [atomic_text(_mk(o / "constant/triSurface/tank.stl"), stl(tank)),
         write_dict(o, "system/blockMeshDict", block_mesh(c)),
         write_dict(o, "system/surfaceFeatureExtractDict", feature_dict()),
         write_dict(o, "system/snappyHexMeshDict", snappy(c)),
         write_dict(o, "system/setAlphaFieldDict", set_alpha(c)),
         write_dict(o, "system/controlDict", control(c)),
         write_dict(o, "system/fvSchemes", FV_SCHEMES),
         write_dict(o, "system/fvSolution", FV_SOLUTION),
         write_dict(o, "constant/transportProperties", transport(c)),
         write_dict(o, "constant/turbulenceProperties", "simulationType laminar;\n"),
         write_dict(o, "constant/g", f"dimensions      [0 1 -2 0 0 0 0];\nvalue           (0 0 {-c.gravity:.12g});\n",
                    "uniformDimensionedVectorField"),
         write_dict(o, "constant/fvOptions", fv_options()),
         atomic_text(o / "constant/acceleration.dat", acceleration_table(hold)),
         atomic_text(o / "constant/tank_motion.csv", motion_text(c.rows))]
    for d in ("0.orig", "0"):
        for name, (cls, body) in fields().items():
            w.append(write_dict(o, f"{d}/{name}", body, cls))
    allrun = atomic_text(o / "Allrun", ALLRUN)
    allrun.chmod(0o755)
    meta = {"format": "railslosh-openfoam-case", "version": 1, "railslosh_version": __version__,
            "run": str(c.run.resolve()), "end_time_s": c.end, "sample_interval_s": c.sample, "fill": c.fill,
            "liquid_volume_m3": c.volume, "liquid_density": c.rho_l, "liquid_mass_kg": c.rho_l * c.volume,
            "gas_density": c.rho_g, "gravity": c.gravity, "background_cells": list(c.n),
            "cell_size_m": [float(x) for x in c.h], "rest_level_m": c.level,
            "case_axes": "x forward, y left, z up (tank frame turned 180 deg about x)", **c.meta}
    w += [allrun, atomic_text(o / "README.md", readme(c)), atomic_text(o / MARKER, json.dumps(meta, indent=2) + "\n")]
    return w


def _mk(p: Path) -> Path:
    p.parent.mkdir(parents=True, exist_ok=True)
    return p


def export_openfoam(run: str | Path, out: str | Path, cells: int | None = None, end: float | None = None,
                    overwrite: bool = False) -> list[Path]:
    """Write the interFoam case of run directory ``run`` into ``out``; the paths written.
    Bad input: a one-line ScenarioError (RUN, DIR, --cells, --end), nothing written."""
    run = Path(run)
    o = Path(out)
    check_dir(o, overwrite)  # refused before anything is read or removed
    c, tank = plan_case(run, cells, end)
    o = check_dir(o, overwrite, remove=True)
    o.mkdir(parents=True, exist_ok=True)
    return _write_case(c, tank, o)


def cmd_export_openfoam(args: Any) -> int:
    """``railslosh export openfoam RUN DIR``: write the case; say what was written."""
    paths = export_openfoam(args.run, args.dir, cells=args.cells, end=args.end, overwrite=args.overwrite)
    if not args.quiet:
        meta = json.loads((Path(args.dir) / MARKER).read_text())
        n = meta["background_cells"]
        print(f"railslosh export openfoam: {len(paths)} files in {args.dir}/ (background {n[0]} x {n[1]} x {n[2]} "
              f"cells, end {meta['end_time_s']:g} s); run it: cd {args.dir} && ./Allrun (OpenFOAM v1912, one core)")
    return 0


def add_parser(sub: Any) -> None:
    """Add ``railslosh export openfoam`` to the CLI's subparsers."""
    p = sub.add_parser("export", help="write a run's tank and motion for another solver")
    fmt = p.add_subparsers(dest="format", metavar="FORMAT", required=True, parser_class=type(p))
    o = fmt.add_parser("openfoam", help="an interFoam case (OpenFOAM v1912) of a run's tank, liquid and motion")
    o.add_argument("run", metavar="RUN", help="run directory (written by 'railslosh run')")
    o.add_argument("dir", metavar="DIR", help="the case directory to write (new or empty)")
    o.add_argument("--cells", type=int, default=None, metavar="N",
                   help="cells over the tank's bounding box of the background mesh (default: the run's slosh.cells)")
    o.add_argument("--end", type=float, default=None, metavar="T",
                   help="end time, s (default and at most: the run's end time)")
    o.add_argument("--overwrite", action="store_true", help="replace a case railslosh exported into DIR before")
    o.add_argument("--quiet", action="store_true", help="print nothing")
    o.set_defaults(func=cmd_export_openfoam)
