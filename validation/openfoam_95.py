"""A near-full box tank in braking: railslosh's CFD (void, adiabatic and two-phase air) against OpenFOAM.

An independent two-phase check of the air cushion (issue #13): the same liquid and motion
solved by OpenFOAM's ``interFoam`` (incompressible water and air, density ratio 1000:1.2,
algebraic VOF with interface compression; Debian's ``openfoam`` package, v1912) and by the
railslosh CFD model with ``slosh.gas = "void"``, ``"adiabatic"`` and ``"air"`` (two-phase), and
by railslosh's mechanical analogue (the model of the fill map).

The case: a box tank 12.5 m long and 2.57 m high (the paper tank's length and diameter),
water, fill 95 % of the height, braking from 5 m/s at a(t) = 0.49 (1 - exp(-t / 1 s)) m/s^2
until the stop, then a = 0, for ``--end`` seconds. In a box the flow of a longitudinal
brake is two-dimensional (x, z), so interFoam solves one cell across (``empty`` front and
back), the tank frame with the acceleration as a time-varying gravity g_eff = g - a_frame
(``fvOptions`` ``tabulatedAccelerationSource``); railslosh solves its 3-D box, ``--width`` wide (the
flow is uniform across it; 4 cells of the coarse grid by default, the mirror half solved),
at the interFoam grids' cell sizes (``--sizes``) or at target cell counts of the full-width box
(``--cells``). Both report
the force of the liquid (and, in interFoam, the air) on the walls; it is compared as
F_x / (m_f a), m_f the liquid mass, in exchange-step means over 0.01 s (what railslosh
reports) and 0.1 s means. OpenFOAM's force is the ``forces`` function object's pressure +
viscous force on the walls, written every time step and averaged over the same windows.

Prints per solver and grid: the largest |F_x| / (m_f a) of a 0.01 s window and of a 0.1 s
window, with its time, and the RMS difference of the 0.1 s means from OpenFOAM's finest grid
over the run; ``--figure`` draws F_x(t) / (m_f a) of every run. Not a test: it needs
OpenFOAM (``apt-get install openfoam``) and several minutes.

    python validation/openfoam_95.py [--fill 0.95] [--end 20] [--foam-cells 100x20 200x40]
        [--sizes 0.1285 0.06425] [--cells] [--width 0.514] [--gas void adiabatic air air_compressible mechanical]
        [--work /tmp/of95] [--figure FILE] [--save FILE.npz] [--load FILE.npz ...]

``--load`` adds runs an earlier ``--save`` wrote (e.g. the interFoam grids, so that railslosh
runs are compared with them without rerunning OpenFOAM: ``--foam-cells`` with no grid).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from railslosh.build import build
from railslosh.scenario import scenario_from_dict
from railslosh.slosh.base import TankMotion, TankState

G, A, V0, TAU = 9.81, 0.49, 5.0, 1.0
L, H, W2D = 12.5, 2.57, 0.1  # box length and height, m; interFoam's one-cell depth, m
RHO_W, NU_W, RHO_A, NU_A = 1000.0, 1e-6, 1.2, 1.5e-5
BASHRC = os.environ.get("OPENFOAM_BASHRC", "/usr/share/openfoam/etc/bashrc")  # Debian's package


def t_stop() -> float:
    """Time of the stop: v(t) = V0 - A (t - TAU (1 - exp(-t/TAU))) = 0 (Newton)."""
    t = V0 / A + TAU
    for _ in range(50):
        v = V0 - A * (t - TAU * (1.0 - math.exp(-t / TAU)))
        t += v / (A * (1.0 - math.exp(-t / TAU)))
    return t


def decel(t: float, ts: float) -> float:
    """The tank's deceleration a(t), m/s^2 (positive in braking)."""
    return A * (1.0 - math.exp(-t / TAU)) if t < ts else 0.0


# ----------------------------------------------------------------------------- OpenFOAM

HEADER = "FoamFile {{ version 2.0; format ascii; class {cls}; object {obj}; }}\n"


def _write(path: Path, cls: str, obj: str, body: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER.format(cls=cls, obj=obj) + body)


def foam_case(case: Path, nx: int, nz: int, fill: float, end: float) -> None:
    """Write the interFoam case: mesh, fields, properties, the acceleration table."""
    if case.exists():
        shutil.rmtree(case)
    _write(case / "system/blockMeshDict", "dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices ((0 0 0) ({L} 0 0) ({L} {W2D} 0) (0 {W2D} 0) (0 0 {H}) ({L} 0 {H}) ({L} {W2D} {H}) (0 {W2D} {H}));
blocks (hex (0 1 2 3 4 5 6 7) ({nx} 1 {nz}) simpleGrading (1 1 1));
boundary (
  walls {{ type wall; faces ((0 4 7 3) (1 2 6 5) (0 3 2 1) (4 5 6 7)); }}
  frontAndBack {{ type empty; faces ((0 1 5 4) (3 7 6 2)); }}
);
""")  # the y faces are empty: one cell across, a 2-D flow
    ts = t_stop()
    dt_tab = 0.005
    rows = []
    for k in range(int(end / dt_tab) + 2):
        t = k * dt_tab
        # the frame's acceleration: -a along x (running direction +x) while braking
        rows.append(f"({t:.6f} (({-decel(t, ts):.9g} 0 0) (0 0 0) (0 0 0)))")
    (case / "constant").mkdir(parents=True, exist_ok=True)
    (case / "constant/acceleration.dat").write_text(f"{len(rows)}\n(\n" + "\n".join(rows) + "\n)\n")
    _write(case / "constant/g", "uniformDimensionedVectorField", "g",
           f"dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 {-G});\n")
    _write(case / "constant/transportProperties", "dictionary", "transportProperties", f"""
phases (water air);
water {{ transportModel Newtonian; nu {NU_W}; rho {RHO_W}; }}
air {{ transportModel Newtonian; nu {NU_A}; rho {RHO_A}; }}
sigma 0;
""")
    _write(case / "constant/turbulenceProperties", "dictionary", "turbulenceProperties", "simulationType laminar;\n")
    _write(case / "constant/fvOptions", "dictionary", "fvOptions", """
braking { type tabulatedAccelerationSource; active yes; selectionMode all;
  timeDataFileName "<constant>/acceleration.dat"; }
""")
    _write(case / "system/controlDict", "dictionary", "controlDict", f"""
application interFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {end};
deltaT 1e-4; writeControl adjustable; writeInterval {end}; purgeWrite 0; writeFormat ascii;
writePrecision 8; writeCompression off; timeFormat general; timePrecision 8; runTimeModifiable no;
adjustTimeStep yes; maxCo 0.4; maxAlphaCo 0.4; maxDeltaT 0.005;
functions {{
  forces {{ type forces; libs ("libforces.so"); writeControl timeStep; writeInterval 1;
    patches (walls); rho rho; p p; U U; CofR (0 0 0); log false; }}
}}
""")
    _write(case / "system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { div(rhoPhi,U) Gauss linearUpwind grad(U); div(phi,alpha) Gauss vanLeer;
  div(phirb,alpha) Gauss linear; div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""")
    _write(case / "system/fvSolution", "dictionary", "fvSolution", """
solvers {
  "alpha.water.*" { nAlphaCorr 2; nAlphaSubCycles 1; cAlpha 1; MULESCorr yes; nLimiterIter 3;
    solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }
  "pcorr.*" { solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }
  p_rgh { solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0.01; }
  p_rghFinal { solver PCG; preconditioner DIC; tolerance 1e-9; relTol 0; }
  "U.*" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }
}
PIMPLE { momentumPredictor no; nOuterCorrectors 1; nCorrectors 3; nNonOrthogonalCorrectors 0;
  pRefPoint (0.01 0.05 0.01); pRefValue 1e5; }
relaxationFactors { equations { ".*" 1; } }
""")
    _write(case / "system/setFieldsDict", "dictionary", "setFieldsDict", f"""
defaultFieldValues (volScalarFieldValue alpha.water 0);
regions ( boxToCell {{ box (-1 -1 -1) ({L + 1} 1 {fill * H}); fieldValues (volScalarFieldValue alpha.water 1); }} );
""")
    walls = "walls { type %s; %s }\n  frontAndBack { type empty; }"
    _write(case / "0/U", "volVectorField", "U", "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform (0 0 0);\n"
           "boundaryField {\n  " + walls % ("noSlip", "") + "\n}\n")
    _write(case / "0/p_rgh", "volScalarField", "p_rgh", "dimensions [1 -1 -2 0 0 0 0];\ninternalField uniform 1e5;\n"
           "boundaryField {\n  " + walls % ("fixedFluxPressure", "value uniform 1e5;") + "\n}\n")
    _write(case / "0/p", "volScalarField", "p", "dimensions [1 -1 -2 0 0 0 0];\ninternalField uniform 1e5;\n"
           "boundaryField {\n  " + walls % ("calculated", "value uniform 1e5;") + "\n}\n")
    _write(case / "0/alpha.water", "volScalarField", "alpha.water", "dimensions [0 0 0 0 0 0 0];\n"
           "internalField uniform 0;\nboundaryField {\n  " + walls % ("zeroGradient", "") + "\n}\n")


def foam_run(case: Path) -> tuple[np.ndarray, float]:
    """blockMesh, setFields, interFoam; (rows t, F_x, F_z of the walls per unit depth, wall s)."""
    t0 = time.perf_counter()
    for app in ("blockMesh", "setFields", "interFoam"):
        with open(case / f"log.{app}", "w") as log:  # OpenFOAM needs its environment
            r = subprocess.run(["bash", "-c", f". {BASHRC} >/dev/null 2>&1; {app} -case '{case}'"],
                               stdout=log, stderr=subprocess.STDOUT)
        if r.returncode:
            raise SystemExit(f"{app} failed (exit {r.returncode}); see {case / f'log.{app}'}")
    wall = time.perf_counter() - t0
    files = sorted((case / "postProcessing/forces").rglob("force*.dat"))
    if not files:
        raise SystemExit(f"no forces output under {case / 'postProcessing'}")
    rows = []
    for line in files[0].read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in re.sub(r"[()]", " ", line).split()]
        rows.append((v[0], v[1] / W2D, v[3] / W2D))  # total force, per metre of depth
    return np.array(rows), wall


def window_means(t: np.ndarray, f: np.ndarray, width: float, end: float) -> tuple[np.ndarray, np.ndarray]:
    """Means of a step-wise signal (f over (t_{k-1}, t_k]) over windows of ``width``."""
    edges = np.arange(0.0, end + 0.5 * width, width)
    tt = np.concatenate([[0.0], t])
    cum = np.concatenate([[0.0], np.cumsum(f * np.diff(tt))])  # integral of f up to t_k
    integral = np.interp(edges, tt, cum)
    return edges[1:], np.diff(integral) / width


# ----------------------------------------------------------------------------- railslosh


def rail_run(cells: int | None, fill: float, end: float, gas: str, width: float = H,
             cell_size: float | None = None) -> tuple[np.ndarray, float, float, dict]:
    """railslosh CFD on the box (``width`` across; ``cells`` target cells or ``cell_size`` m):
    (rows t, reported F_x; m_f; wall s; diagnostics)."""
    grid = {"cells": cells} if cell_size is None else {"cell_size": cell_size}
    slosh = {"model": "mechanical"} if gas == "mechanical" else {"model": "cfd", "gas": gas, **grid}
    if gas == "air_compressible":  # the two-phase air with its compressibility (slosh.gas_compressible)
        slosh.update(gas="air", gas_compressible=True)
    sc = scenario_from_dict({
        "tank": {"shape": "box", "length": L, "width": width, "height": H, "heads": "flat"},
        "liquid": {"fill": fill, "density": RHO_W, "viscosity": RHO_W * NU_W},
        "slosh": slosh,
        "run": {"mode": "prescribed", "end_time": end, "exchange_step": 0.01, "gravity": G},
        "motion": {"kind": "braking", "initial_speed": V0, "deceleration": A, "ramp_time": TAU},
    })
    model = build(sc)[1].slosh
    ts, dt, rows = t_stop(), 0.01, []

    def state(t: float) -> TankState:
        return TankState(np.array([decel(t, ts), 0.0, G]), np.zeros(3), np.zeros(3))

    t0 = time.perf_counter()
    model.initialize(state(0.0))
    for i in range(int(round(end / dt))):
        ld = model.advance(TankMotion(i * dt, dt, state(i * dt), state((i + 1) * dt)))
        rows.append(((i + 1) * dt, ld.force[0]))
    return np.array(rows), model.mass, time.perf_counter() - t0, {"cells": 0, **model.diagnostics()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fill", type=float, default=0.95)
    ap.add_argument("--end", type=float, default=20.0)
    ap.add_argument("--foam-cells", nargs="*", default=["100x20", "200x40"], help="interFoam grids nx x nz")
    ap.add_argument("--cells", type=int, nargs="*", default=[], help="railslosh target cells (box --width wide)")
    ap.add_argument("--sizes", type=float, nargs="*", default=[0.1285, 0.06425],
                    help="railslosh cell sizes, m (the interFoam grids' cell heights: 2.57 m / 20, / 40)")
    ap.add_argument("--width", type=float, default=4 * 0.1285,
                    help="railslosh box width, m (the flow is uniform across it; narrow keeps the cells few)")
    ap.add_argument("--gas", nargs="*", default=["void", "adiabatic", "air", "mechanical"],
                    help="slosh.gas of the railslosh CFD runs; 'air_compressible': 'air' with gas_compressible = "
                         "true; 'mechanical': the mechanical analogue instead")
    ap.add_argument("--work", default="/tmp/of95")
    ap.add_argument("--figure", default=None)
    ap.add_argument("--save", default=None, help="write every run's F_x / (m_f a) history to this .npz")
    ap.add_argument("--load", nargs="*", default=[], help="add the runs saved (--save) in these .npz files")
    a = ap.parse_args()
    if a.foam_cells and shutil.which("interFoam") is None:
        raise SystemExit("interFoam not found: apt-get install openfoam (or pass --foam-cells with no grids)")
    m_per_depth = RHO_W * L * a.fill * H  # liquid mass per metre of depth (the 2-D case)
    runs: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for path in a.load:
        with np.load(path) as saved:
            for k in saved.files:
                key = k.replace("_", " ")
                runs[key] = (saved[k][0], saved[k][1])
                report(key, "(loaded)", runs[key], a.end, float("nan"))
    print(f"box {L} x {H} m, fill {a.fill:.0%}, braking from {V0} m/s at {A} (1 - exp(-t/{TAU})) m/s^2, "
          f"stop at {t_stop():.2f} s, {a.end} s; largest |F_x| / (m_f a)")
    print("solver                       grid          0.01 s mean  at t s   0.1 s mean  at t s   wall s")
    for spec in a.foam_cells:
        nx, nz = (int(q) for q in spec.lower().split("x"))
        case = Path(a.work) / f"foam_{nx}x{nz}"
        foam_case(case, nx, nz, a.fill, a.end)
        h, wall = foam_run(case)
        key = f"interFoam {spec}"
        runs[key] = (h[:, 0], h[:, 1] / (m_per_depth * A))
        report(key, f"{nx}x1x{nz}", runs[key], a.end, wall)
    for gas in a.gas:
        grids = [(None, None)] if gas == "mechanical" else [(c, None) for c in a.cells] + [(None, z) for z in a.sizes]
        for cells, size in grids:
            h, m_f, wall, d = rail_run(cells, a.fill, a.end, gas, a.width, size)
            key = f"railslosh {gas} " + ("" if gas == "mechanical" else f"{cells}" if size is None else f"h {size:g} m")
            runs[key] = (h[:, 0], h[:, 1] / (m_f * A))
            report(key, f"{d['cells']:.0f} cells", runs[key], a.end, wall)
    ref = [k for k in runs if k.startswith("interFoam")]
    if ref:
        tr, fr = window_means(*runs[ref[-1]], 0.1, a.end)
        for k, (t, f) in runs.items():
            if k == ref[-1]:
                continue
            _, fm = window_means(t, f, 0.1, a.end)
            n = min(len(fm), len(fr))
            print(f"  {k}: RMS of the 0.1 s means' difference from {ref[-1]}: "
                  f"{np.sqrt(np.mean((fm[:n] - fr[:n]) ** 2)):.3f} m_f a")
    if a.save:
        np.savez(a.save, **{k.replace(" ", "_"): np.stack(v) for k, v in runs.items()})
    if a.figure:
        figure(runs, a.figure, a.fill)


def report(key: str, grid: str, run: tuple[np.ndarray, np.ndarray], end: float, wall: float) -> None:
    """One line: the largest |F_x| / (m_f a) of 0.01 s and 0.1 s window means."""
    out = []
    for width in (0.01, 0.1):
        tw, fw = window_means(*run, width, end)
        k = int(np.argmax(np.abs(fw)))
        out.append(f"{abs(fw[k]):8.3f}    {tw[k]:6.2f}")
    print(f"{key:28s} {grid:13s} {out[0]}   {out[1]}   {wall:7.0f}", flush=True)


def figure(runs: dict, path: str, fill: float) -> None:
    """F_x / (m_f a) against t, 0.01 s means: interFoam in every panel, one panel per railslosh
    gas model (the mechanical analogue with the void)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def panel(k: str) -> str:
        kind = k.split()[1]
        return "void" if kind == "mechanical" else kind

    kinds = list(dict.fromkeys(panel(k) for k in runs if not k.startswith("interFoam"))) or ["void"]
    fig, axes = plt.subplots(len(kinds), 1, figsize=(9, 3.2 * len(kinds)), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for k, (t, f) in runs.items():
        tw, fw = window_means(t, f, 0.01, float(t[-1]))
        where = range(len(kinds)) if k.startswith("interFoam") else [kinds.index(panel(k))]
        for j in where:
            axes[j].plot(tw, fw, lw=1.2 if k.startswith("interFoam") else 0.7, label=k)
    for ax, kind in zip(axes, kinds, strict=True):
        ax.axhline(2.0, color="k", ls=":", lw=0.8)
        ax.set_ylabel("F_x / (m_f a), 0.01 s means")
        what = "void and mechanical analogue" if kind == "void" else f"gas = {kind!r}"
        ax.set_title(f"box tank 12.5 x 2.57 m, {fill:.0%} fill, braking 0.49 m/s^2 from 5 m/s: interFoam and {what}",
                     fontsize=9)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel("t, s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
